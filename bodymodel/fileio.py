"""Atomic writes and safe loading shared by every file format."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from bodymodel.errors import InputError


def check_output_path(path: str | os.PathLike, suffixes: tuple[str, ...] | None = None) -> Path:
    """Check that ``path`` can be written: its folder exists and is writable.

    Raises:
        InputError: for a missing or read-only folder, or a suffix not in ``suffixes``.
    """
    p = Path(path)
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise InputError(
            f"unknown output extension {p.suffix or '(none)'!r} for {p}; use one of "
            + ", ".join(suffixes)
        )
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"output folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise InputError(f"output folder {folder} cannot be written")
    return p


def publish(tmp: Path, path: Path) -> None:
    """Rename a finished temporary file onto ``path``, with the permissions a plain
    ``open()`` would have given it (``mkstemp`` creates files readable by the owner only)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    An interrupted or failed write leaves ``path`` as it was.
    """
    p = check_output_path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=p.suffix, dir=p.parent or ".")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        publish(tmp_path, p)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def save_npz(path: str | os.PathLike, **arrays: object) -> None:
    """``np.savez`` to ``path`` atomically (the name keeps its ``.npz``)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)


def require_file(path: str | os.PathLike) -> Path:
    """The path of an existing, readable file.

    Raises:
        InputError: when it is missing, a folder, or unreadable.
    """
    p = Path(path)
    if not p.exists():
        raise InputError(f"file not found: {p}")
    if p.is_dir():
        raise InputError(f"{p} is a folder, not a file")
    if not os.access(p, os.R_OK):
        raise InputError(f"cannot read {p}")
    return p


_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")


def load_npz(path: str | os.PathLike, required: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Load an ``.npz`` file without pickles, checking that ``required`` keys exist.

    Raises:
        InputError: naming the file, for anything the reader cannot take: an empty,
            truncated or corrupt archive, another kind of file, pickled objects, or a
            missing key.
    """
    p = require_file(path)
    with open(p, "rb") as f:
        head = f.read(4)
    if not head:
        raise InputError(f"{p} is empty (0 bytes), not an .npz file")
    if head not in _ZIP_MAGIC:
        raise InputError(f"{p} is not an .npz file (it is not a zip archive of arrays)")
    try:
        with np.load(p, allow_pickle=False) as data:
            out = {k: data[k] for k in data.files}
    except ValueError as exc:
        if "pickle" in str(exc):
            raise InputError(f"{p} holds Python objects, not arrays; it cannot be read") from None
        raise InputError(f"{p} is not a readable .npz file ({exc})") from None
    except Exception as exc:  # zipfile, zlib, EOF and header errors alike: a damaged file
        raise InputError(f"{p} is damaged or truncated ({type(exc).__name__}: {exc})") from None
    missing = [k for k in required if k not in out]
    if missing:
        raise InputError(f"{p} lacks {', '.join(missing)}; is it the right kind of file?")
    return out


def load_json(path: str | os.PathLike) -> object:
    """The decoded JSON document in an existing file.

    Raises:
        InputError: for a missing or unreadable file, or text that is not valid JSON.
    """
    p = require_file(path)
    try:
        return json.loads(p.read_bytes())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: not valid JSON ({exc})") from None
    except RecursionError:
        raise InputError(f"{p}: JSON nested too deeply to read") from None
    except ValueError as exc:  # an integer of thousands of digits
        raise InputError(f"{p}: {exc}") from None


def numeric_array(value: object, what: str) -> np.ndarray:
    """``value`` as a float64 array, or InputError naming ``what`` when it holds no numbers
    (strings, objects)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise InputError(f"{what} must hold numbers, not {arr.dtype.name} values")
    return arr.astype(np.float64)
