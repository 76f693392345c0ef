"""Output paths checked when the command line is read, before any work is done.

An ``--out`` that cannot be written is refused at once with a usage error naming the option and
the reason, not after a long simulation with a traceback. Writers create missing parent folders,
so the check is on the deepest folder that exists: it must be a folder in which a file can be
created (probed with a temporary file, which also works where permission bits do not apply).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any, Literal

import click


class OutputPath(click.Path):
    """A file or folder path the command will write; refused unless it can be written."""

    name = "output path"

    def __init__(self, kind: Literal["file", "dir"]) -> None:
        super().__init__(file_okay=kind == "file", dir_okay=kind == "dir", path_type=Path)
        self.kind = kind

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        path = super().convert(value, param, ctx)
        problem = unwritable(Path(path), self.kind)
        if problem is not None:
            self.fail(f"{path}: {problem}; choose a path you can write to", param, ctx)
        return path


def unwritable(path: Path, kind: Literal["file", "dir"]) -> str | None:
    """Why ``path`` (a file or a folder to create or overwrite) cannot be written, or None."""
    if path.exists():
        if kind == "file" and path.is_dir():
            return "is a folder, not a file"
        if kind == "dir" and not path.is_dir():
            return "is a file, not a folder"
    folder = path if kind == "dir" else path.parent
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        return f"{existing} is a file, not a folder"
    try:
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        return f"cannot create files in {existing} ({exc.strerror or type(exc).__name__})"
    return None
