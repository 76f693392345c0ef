"""The MkDocs site builds strictly, its generated tables cover their sources, every config key is
documented, and the README and docs stand on their own."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from pydantic import BaseModel

from experiments.config import experiment as config_module

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))

# pydantic model of experiments.config -> the dotted prefix of its keys in docs/configs.md
CONFIG_PREFIXES = {
    "ExperimentConfig": "",
    "BabblingConfig": "babbling.",
    "TrainingConfig": "training.",
    "TrackingConfig": "tracking.",
    "PlantConfig": "plant.",
    "ConditionConfig": "conditions.",
    "ReferenceConfig": "reference.",
    "RefinementConfig": "refinement.",
    "CouplingConfig": "coupling.",
}


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
         "-d", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return out


@pytest.mark.slow
def test_site_builds_strictly_with_a_page_per_nav_entry(site):
    nav = re.findall(r"^  - [^:]+: (\S+)\.md$", (ROOT / "mkdocs.yml").read_text(), re.M)
    assert {p.stem for p in PAGES} == set(nav)
    for stem in nav:
        page = site / ("index.html" if stem == "index" else f"{stem}/index.html")
        assert page.is_file(), stem
        assert "<!-- table:" not in page.read_text(encoding="utf-8")


@pytest.mark.slow
def test_plant_page_lists_every_parameter_of_the_packaged_file(site):
    page = (site / "plant" / "index.html").read_text(encoding="utf-8")
    data = tomllib.loads((ROOT / "models" / "params" / "paper_biped.toml").read_text())
    keys = list(_leaf_keys(data))
    assert len(keys) > 40
    for key in keys:
        assert f"<code>{key}</code>" in page, key


def _leaf_keys(table: dict, prefix: str = ""):
    """Dotted keys of the ``{value, unit, source}`` leaves of a parameter file."""
    for key, value in table.items():
        if isinstance(value, dict) and "value" not in value:
            yield from _leaf_keys(value, f"{prefix}{key}.")
        else:
            yield prefix + key


@pytest.mark.slow
def test_config_page_lists_every_plant_key_and_dataclass_field(site):
    from dataclasses import fields

    from controllers import NaiveConfig, NaturalConfig, TrainingOptions, TrajectorySpec
    from models import BipedPlant

    page = (site / "configs" / "index.html").read_text(encoding="utf-8")
    names = [v.name for v in BipedPlant("plant").parameters()
             if v.name not in ("hip_height", "backend")]  # set by each condition; plant.backend
    for cls in (NaiveConfig, NaturalConfig, TrainingOptions, TrajectorySpec):
        names += [f.name for f in fields(cls)]
    for name in names:
        assert f"<code>{name}</code>" in page, name
    assert "<code>plant.backend</code>" in page


def _config_keys() -> set[str]:
    """Dotted keys of every field of every pydantic model of the experiment config."""
    models = {
        name: cls for name, cls in vars(config_module).items()
        if isinstance(cls, type) and issubclass(cls, BaseModel)
        and cls.__module__ == config_module.__name__ and not name.startswith("_")
    }
    unmapped = set(models) - set(CONFIG_PREFIXES)
    assert not unmapped, f"map each config model to its dotted prefix: {sorted(unmapped)}"
    return {CONFIG_PREFIXES[name] + field for name, cls in models.items()
            for field in cls.model_fields}


def test_every_field_of_every_config_model_is_documented():
    page = (DOCS / "configs.md").read_text(encoding="utf-8")
    for key in sorted(_config_keys()):
        assert f"`{key}`" in page, key


def test_every_key_the_config_page_documents_exists():
    page = (DOCS / "configs.md").read_text(encoding="utf-8")
    documented = re.findall(r"^\| `([a-z_.]+)` \|", page, re.M)
    assert len(documented) > 30
    assert set(documented) <= _config_keys()


def test_readme_starts_with_exactly_two_commands_venv_and_tests():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    first = re.search(r"```bash\n(.*?)```", readme, re.S).group(1).strip().splitlines()
    assert len(first) == 2
    assert first[0].startswith("python3 -m venv .venv && . .venv/bin/activate && pip install -e")
    assert first[0].endswith("tendon-cosim run experiments/configs/paper.toml")
    assert first[1] == "python -m pytest tests"
    assert "## Exit codes" in readme


@pytest.mark.parametrize("path", [ROOT / "README.md", *PAGES], ids=lambda p: p.name)
def test_docs_point_nowhere_outside_the_repository(path):
    text = path.read_text(encoding="utf-8")
    for outside in ("../shared", "DESIGN.md", "STYLE.md", "EXUDYN_NOTES", "/work/", "issue "):
        assert outside not in text, outside
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text)  # no dated logs


@pytest.mark.parametrize("path", [ROOT / "README.md", *PAGES], ids=lambda p: p.name)
def test_relative_links_and_images_of_the_docs_exist(path):
    for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", path.read_text(encoding="utf-8")):
        assert (path.parent / target).exists(), target


def test_toml_examples_in_the_docs_parse():
    blocks = [b for p in PAGES for b in re.findall(r"```toml\n(.*?)```", p.read_text(), re.S)]
    assert blocks
    for block in blocks:
        tomllib.loads(block)
