"""Copy a run's tables into docs/results.md: ``python docs/make_results.py RUN_DIR``.

The tables are the ones ``tendon-cosim report RUN_DIR`` writes to ``RUN_DIR/report/tables.md``
(the same cells as the HTML report); they replace what is between the two marker lines of
docs/results.md, so the page's numbers always come from a run, never from typing.
"""

from __future__ import annotations

import sys
from pathlib import Path

RESULTS_PAGE = Path(__file__).resolve().parent / "results.md"
BEGIN, END = "<!-- begin: tables.md -->", "<!-- end: tables.md -->"


def splice(page: str, tables: str) -> str:
    """``page`` with the text between its markers replaced by ``tables`` (its title dropped and
    its headings moved one level down)."""
    head, sep, rest = page.partition(BEGIN)
    _, sep2, tail = rest.partition(END)
    if not (sep and sep2):
        raise SystemExit(f"{RESULTS_PAGE}: the markers {BEGIN} and {END} are missing")
    body = "\n".join(
        "#" + line if line.startswith("## ") else line
        for line in tables.splitlines()
        if not line.startswith("# ")
    ).strip()
    return f"{head}{BEGIN}\n\n{body}\n\n{END}{tail}"


def main(argv: list[str]) -> None:
    if len(argv) != 1:
        raise SystemExit("usage: python docs/make_results.py RUN_DIR")
    tables = Path(argv[0]) / "report" / "tables.md"
    if not tables.is_file():
        raise SystemExit(f"{tables}: no such file (run `tendon-cosim report {argv[0]}` first)")
    RESULTS_PAGE.write_text(
        splice(RESULTS_PAGE.read_text(encoding="utf-8"), tables.read_text(encoding="utf-8")),
        encoding="utf-8",
    )
    print(RESULTS_PAGE)


if __name__ == "__main__":
    main(sys.argv[1:])
