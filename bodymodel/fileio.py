"""Atomic writes and safe loading shared by every file format."""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import TracebackType

import numpy as np

from bodymodel.errors import InputError
from bodymodel.temporaries import (
    discard,
    publish,
    signal_pending,
    signals_held,
    take_pending_signals,
    temp_file,
    temp_folder,
)


def check_name(path: Path) -> None:
    """Refuse an output name the file system cannot hold, with the temporary beside it
    (``.NAME.XXXXXXXX.SUFFIX``).

    Raises:
        InputError: for a name that is too long.
    """
    folder = path.parent if str(path.parent) else Path(".")
    try:
        name_max = os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    size, extra = len(os.fsencode(path.name)), len(os.fsencode(path.suffix)) + 10
    if size + extra > name_max:
        raise InputError(
            f"the output name {path.name[:40]}... is {size} bytes, too long for the file "
            f"system (at most {name_max - extra})"
        )


def check_output_path(path: str | os.PathLike, suffixes: tuple[str, ...] | None = None,
                      folder_ok: bool = False) -> Path:  # fmt: skip
    """Check that ``path`` can be written: its folder exists and is writable, it is not
    a folder (unless ``folder_ok``) and its name fits the file system.

    Raises:
        InputError: for a missing or read-only folder, a folder in the way, a name too
            long, or a suffix not in ``suffixes``.
    """
    p = Path(path)
    check_name(p)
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
    if p.is_dir() and not folder_ok:
        raise InputError(f"{p} is a folder; give a file name")
    return p


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    An interrupted or failed write leaves ``path`` as it was, and no temporary.
    """
    p = check_output_path(path)
    tmp = None
    try:
        tmp = temp_file(p)
        yield tmp
        with signals_held():
            if not signal_pending():  # a signal that came first keeps the target as it was
                publish(tmp, p)
    finally:
        if tmp is not None:
            discard(tmp)


class OutputSet:
    """The outputs of one job, refused, written and published together.

    Constructed before the work starts, it refuses the job if any output exists
    (without ``force``) or cannot be written. Inside ``with``, :meth:`path` gives each
    output a temporary name beside it and :meth:`folder` a temporary folder beside a
    target folder; when the block ends without an error, all of them are renamed onto
    their targets with signals held back, and on any error or signal all of them are
    removed. So a job leaves either every output or none, and nothing else.

    Args:
        paths: the output files.
        force: whether existing outputs may be replaced.
        folders: output folders, each with the names of the files the job writes in it
            (checked like ``paths``).
        suffixes: the extensions each path may have, or None for any.
    """

    def __init__(self, paths: Iterable[str | os.PathLike], force: bool, *,
                 folders: dict[str | os.PathLike, Iterable[str]] | None = None,
                 suffixes: tuple[str, ...] | None = None) -> None:  # fmt: skip
        self.files = [check_output_path(p, suffixes) for p in paths]
        self.folders: dict[Path, tuple[str, ...]] = {}
        for folder, names in (folders or {}).items():
            f = Path(folder)
            check_name(f)
            if f.exists() and not f.is_dir():
                raise InputError(f"{f} exists and is not a folder")
            check_output_path(f / "x" if f.is_dir() else f)
            self.folders[f] = tuple(names)
        existing = [p for p in self._targets() if p.exists()]
        if existing and not force:
            names = ", ".join(str(p) for p in existing)
            raise InputError(f"{names} exist{'s' if len(existing) == 1 else ''}; pass --force "
                             "to overwrite" + (" them" if len(existing) > 1 else " it"))  # fmt: skip
        self._tmp_files: dict[Path, Path] = {}
        self._tmp_folders: dict[Path, Path] = {}

    def _targets(self) -> list[Path]:
        return self.files + [f / n for f, names in self.folders.items() for n in names]

    def __enter__(self) -> OutputSet:
        return self

    def path(self, target: str | os.PathLike) -> Path:
        """The temporary path to write ``target`` (one of ``paths``) to."""
        t = Path(target)
        if t not in self.files:
            raise ValueError(f"{t} is not one of this set's outputs")
        if t not in self._tmp_files:
            self._tmp_files[t] = temp_file(t)
        return self._tmp_files[t]

    def folder(self, target: str | os.PathLike) -> Path:
        """The temporary folder to write the files of ``target`` (one of ``folders``) in."""
        t = Path(target)
        if t not in self.folders:
            raise ValueError(f"{t} is not one of this set's output folders")
        if t not in self._tmp_folders:
            self._tmp_folders[t] = temp_folder(t)
        return self._tmp_folders[t]

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:  # fmt: skip
        with signals_held():
            try:
                # a signal that came before the renames stops the job with nothing
                # published; one that comes during them (microseconds) finds it done
                if kind is None and not signal_pending():
                    self._publish()
                    take_pending_signals()
            finally:
                for tmp in [*self._tmp_files.values(), *self._tmp_folders.values()]:
                    discard(tmp)

    def _publish(self) -> None:
        for target, tmp in self._tmp_files.items():
            publish(tmp, target)
        for target, tmp in self._tmp_folders.items():
            if not target.exists():
                publish(tmp, target)
                continue
            for f in sorted(tmp.iterdir()):
                os.replace(f, target / f.name)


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

