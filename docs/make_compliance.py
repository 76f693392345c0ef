"""Write the walking-against-compliance table into docs/coupling.md from two finished runs.

    python docs/make_compliance.py SPLIT_RUN_DIR MONOLITHIC_RUN_DIR

The runs are ``experiments/configs/compliance_walking.toml`` (the tendon co-simulated) and
``compliance_walking_monolithic.toml`` (the tendon inside the plant). Per tendon stiffness,
babbling type and condition: successes k/n with the Wilson 95 % interval and the mean speed of
the successes with its t interval, split beside monolithic, from ``tendon-cosim summary --format
json``; the table replaces what is between the page's two marker lines, so its numbers always
come from the runs.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

PAGE = Path(__file__).resolve().parent / "coupling.md"
BEGIN, END = "<!-- begin: compliance -->", "<!-- end: compliance -->"
KEY = "plant.tendon_stiffness"


def summary(run_dir: str) -> dict:
    """The run's summary document (``tendon-cosim summary --format json``)."""
    out = subprocess.run(["tendon-cosim", "summary", run_dir, "--format", "json"],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def cell(condition: dict) -> str:
    """``k/n = p % [lo, hi]; v [lo, hi] cm/s`` of one condition."""
    rate = condition["success_rate"]
    text = (f"{condition['successes']}/{condition['trials']} = {100 * rate['estimate']:.0f} % "
            f"[{100 * rate['low']:.0f}, {100 * rate['high']:.0f}]")
    speed = condition["speed_m_s"]
    if speed and speed["estimate"] is not None:
        low = "?" if speed["low"] is None else f"{100 * speed['low']:.2g}"
        high = "?" if speed["high"] is None else f"{100 * speed['high']:.2g}"
        text += f"; {100 * speed['estimate']:.2g} [{low}, {high}] cm/s"
    return text


def cells(doc: dict) -> dict[tuple[float, str, int], str]:
    return {(g["sweep"][KEY], g["babbling"], c["id"]): cell(c)
            for g in doc["groups"] for c in g["conditions"]}


def table(split: dict, mono: dict) -> str:
    a, b = cells(split), cells(mono)
    lines = ["| stiffness, N/m | babbling | condition | co-simulated (split) | monolithic |",
             "| --- | --- | --- | --- | --- |"]
    for k, kind, cid in sorted(a):
        lines.append(f"| {k:g} | {kind} | {cid} | {a[k, kind, cid]} | "
                     f"{b.get((k, kind, cid), 'n/a')} |")
    return "\n".join(lines)


def main(argv: list[str]) -> None:
    if len(argv) != 2:
        raise SystemExit("usage: python docs/make_compliance.py SPLIT_RUN_DIR MONOLITHIC_RUN_DIR")
    page = PAGE.read_text(encoding="utf-8")
    head, sep, rest = page.partition(BEGIN)
    _, sep2, tail = rest.partition(END)
    if not (sep and sep2):
        raise SystemExit(f"{PAGE}: the markers {BEGIN} and {END} are missing")
    body = table(summary(argv[0]), summary(argv[1]))
    PAGE.write_text(f"{head}{BEGIN}\n\n{body}\n\n{END}{tail}", encoding="utf-8")
    print(PAGE)


if __name__ == "__main__":
    main(sys.argv[1:])
