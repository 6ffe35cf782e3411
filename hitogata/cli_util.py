"""Small helpers the command modules share."""

from __future__ import annotations

from pathlib import Path

from bodymodel.errors import InputError


def refuse_overwrite(path: Path, force: bool) -> None:
    """Refuse to replace an existing file unless the user asked for it (``--force``)."""
    if path.exists() and not force:
        raise InputError(f"{path} exists; pass --force to overwrite it")
