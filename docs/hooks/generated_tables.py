"""MkDocs hook: tables generated from the project's own files when the site is built, so the
docs cannot drift from them.

A page line ``<!-- table: NAME [ARG] -->`` is replaced by the table NAME:

- ``parameter-file``: every leaf of the packaged biped parameter file (value, unit, source);
- ``plant-keys``: the plant unit's parameters, i.e. the keys an experiment's ``[plant]`` takes;
- ``dataclass MODULE:CLASS``: the fields of a controllers dataclass (type and default), for the
  config tables whose keys are that dataclass's fields.
"""

from __future__ import annotations

import dataclasses
import importlib
import re
import sys
import tomllib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

MARKER = re.compile(r"^<!-- table: ([a-z-]+)(?: (\S+))? -->$", re.M)
PARAMETER_FILE = ROOT / "models" / "params" / "paper_biped.toml"
PROTOCOL_KEYS = ("hip_height", "backend")
"""Plant parameters an experiment sets itself (each condition's hip height; [plant] backend)."""


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Replace every table marker of the page by its generated table."""
    return MARKER.sub(lambda m: _table(m.group(1), m.group(2), page.file.src_path), markdown)


def _table(name: str, arg: str | None, where: str) -> str:
    if name == "parameter-file":
        return parameter_file_table(PARAMETER_FILE)
    if name == "plant-keys":
        return plant_keys_table()
    if name == "dataclass" and arg:
        return dataclass_table(arg)
    raise ValueError(f"{where}: unknown table marker '{name} {arg or ''}'")


def parameter_file_table(path: Path) -> str:
    """One row per leaf ``{value, unit, source}`` of a parameter file, by its dotted key."""
    rows = []
    for key, leaf in _leaves(tomllib.loads(path.read_text(encoding="utf-8"))):
        value = leaf["value"]
        rows.append([f"`{key}`", f"`{value}`", leaf.get("unit", ""), leaf.get("source", "")])
    return _markdown(["key", "value", "unit", "source"], rows)


def plant_keys_table() -> str:
    """The plant unit's parameters that a ``[plant]`` table may override, with default and unit."""
    from models import BipedPlant

    plant = BipedPlant("plant")
    rows = [
        [f"`{v.name}`", f"`{v.start}`", v.unit, v.description]
        for v in plant.parameters()
        if v.name not in PROTOCOL_KEYS
    ]
    return _markdown(["key", "default", "unit", "what"], rows)


def dataclass_table(target: str) -> str:
    """Fields of the dataclass ``MODULE:CLASS`` with their type and default."""
    module, attr = target.split(":")
    cls = getattr(importlib.import_module(module), attr)
    rows = []
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            default = f"`{f.default!r}`"
        elif f.default_factory is not dataclasses.MISSING:
            default = f"`{f.default_factory()!r}`"
        else:
            default = "required"
        rows.append([f"`{f.name}`", f"`{_type_name(f.type)}`".replace(" | ", "` or `"), default])
    return _markdown(["key", "type", "default"], rows)


def _leaves(table: dict[str, Any], prefix: str = ""):
    for key, value in table.items():
        if isinstance(value, dict) and "value" in value:
            yield prefix + key, value
        elif isinstance(value, dict):
            yield from _leaves(value, f"{prefix}{key}.")


def _plain(cell: str) -> str:
    """A cell as literal text: Markdown's emphasis and escape characters escaped (code cells,
    in backticks, are literal already)."""
    if cell.startswith("`"):
        return cell
    return re.sub(r"([\\*_\[\]])", r"\\\1", cell).replace("<", "&lt;")


def _type_name(annotation: Any) -> str:
    if isinstance(annotation, str):
        return annotation
    return getattr(annotation, "__name__", str(annotation))


def _markdown(head: list[str], rows: list[list[str]]) -> str:
    def line(cells: list[str]) -> str:
        text = (_plain(str(c)).replace("|", "\\|").replace("\n", " ") for c in cells)
        return "| " + " | ".join(text) + " |"

    return "\n".join([line(head), line(["---"] * len(head)), *(line(r) for r in rows)])
