"""Atomic writes: build an output under a temporary name beside it, then rename it into place.

A reader (or a resumed run) therefore sees either no output or a complete one, never a half-written
file or directory, even after ``kill -9``. Temporary names start with ``.`` and contain ``.tmp-<pid>``,
so ``is_temp_name`` recognises them and ``remove_stale_temps`` can clean up after dead processes.

Files are replaced with ``os.replace`` (atomic on POSIX within one filesystem). A directory cannot be
replaced atomically when the target exists; ``atomic_dir`` then renames the old directory aside,
renames the new one into place and only then deletes the old one, so the target is missing for the
instant between two renames but is never a mixture of old and new.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from vla.errors import DataError

_TEMP_RE = re.compile(r"^\..+\.(tmp|old)-(\d+)(-[0-9a-f]+)?$")


def temp_path_for(path: Path | str, kind: str = "tmp") -> Path:
    """A unique temporary sibling of ``path``: ``<dir>/.<name>.<kind>-<pid>-<random>``.

    Same directory, so the final ``os.replace`` never crosses filesystems.
    """
    path = Path(path)
    return path.with_name(f".{path.name}.{kind}-{os.getpid()}-{uuid.uuid4().hex[:8]}")


def is_temp_name(name: str) -> bool:
    """True for names made by ``temp_path_for`` (work in progress or an aside copy, never a result)."""
    return bool(_TEMP_RE.match(name))


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temps(directory: Path | str) -> list[Path]:
    """Delete temporary files/dirs in ``directory`` whose writing process is no longer alive.

    Returns the removed paths. Temporaries of live processes (e.g. parallel workers) are kept.
    """
    directory = Path(directory)
    removed: list[Path] = []
    if not directory.is_dir():
        return removed
    for entry in directory.iterdir():
        m = _TEMP_RE.match(entry.name)
        if not m or _pid_alive(int(m.group(2))):
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


def _fsync_path(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _refuse_existing(path: Path) -> None:
    raise DataError(f"{path} already exists; pass overwrite=true to replace it (or choose another path)")


@contextlib.contextmanager
def atomic_file(path: Path | str, overwrite: bool = True, fsync: bool = True) -> Iterator[Path]:
    """Context manager yielding a temporary path to write; on success it is renamed to ``path``.

    On an exception the temporary file is deleted and ``path`` is left untouched. With
    ``overwrite=False`` an existing ``path`` raises ``DataError`` (checked before and after writing).
    """
    path = Path(path)
    if not overwrite and path.exists():
        _refuse_existing(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path_for(path)
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"atomic_file: nothing was written to {tmp}")
        if fsync:
            _fsync_path(tmp)
        if not overwrite and path.exists():
            _refuse_existing(path)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path | str, data: bytes, overwrite: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically; returns ``path``."""
    path = Path(path)
    with atomic_file(path, overwrite=overwrite) as tmp:
        tmp.write_bytes(data)
    return path


def atomic_write_text(path: Path | str, text: str, overwrite: bool = True) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically; returns ``path``."""
    return atomic_write_bytes(path, text.encode("utf-8"), overwrite=overwrite)


def atomic_write_json(path: Path | str, obj: Any, overwrite: bool = True, indent: int = 2) -> Path:
    """Write ``obj`` as JSON (sorted keys, trailing newline) to ``path`` atomically; returns ``path``."""
    return atomic_write_text(path, json.dumps(obj, indent=indent, sort_keys=True) + "\n", overwrite=overwrite)


def replace_dir(src: Path | str, dst: Path | str, overwrite: bool = False) -> Path:
    """Rename the finished directory ``src`` to ``dst``.

    If ``dst`` exists: ``DataError`` unless ``overwrite``; with ``overwrite`` the old ``dst`` is renamed
    aside first and deleted only after ``src`` is in place (if the second rename fails, it is restored).
    """
    src, dst = Path(src), Path(dst)
    if not dst.exists() and not dst.is_symlink():
        os.rename(src, dst)
        return dst
    if not overwrite:
        _refuse_existing(dst)
    aside = temp_path_for(dst, kind="old")
    os.rename(dst, aside)
    try:
        os.rename(src, dst)
    except BaseException:
        os.rename(aside, dst)
        raise
    if aside.is_dir() and not aside.is_symlink():
        shutil.rmtree(aside, ignore_errors=True)
    else:
        aside.unlink(missing_ok=True)
    return dst


@contextlib.contextmanager
def atomic_dir(path: Path | str, overwrite: bool = False) -> Iterator[Path]:
    """Context manager yielding a temporary directory path beside ``path`` (not yet created).

    The body creates and fills it; on success it is moved to ``path`` with ``replace_dir``. On an
    exception the temporary directory is deleted and ``path`` is untouched. An existing ``path``
    raises ``DataError`` before any work unless ``overwrite``.
    """
    path = Path(path)
    if not overwrite and (path.exists() or path.is_symlink()):
        _refuse_existing(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path_for(path)
    try:
        yield tmp
        if not tmp.is_dir():
            raise FileNotFoundError(f"atomic_dir: {tmp} was not created")
        replace_dir(tmp, path, overwrite=overwrite)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
