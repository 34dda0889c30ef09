"""Atomic file writes: a temporary file in the target's directory, fsync, then os.replace."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from arctic_core.errors import InvalidInputError

__all__ = ["atomic_write_bytes", "atomic_write_text", "replacing"]

_DEFAULT_MODE = 0o644


def _new_file_mode() -> int:
    """Permission bits a freshly created file would get (0o666 less the umask), read without changing the umask."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    return _DEFAULT_MODE


def _check_target(path: Path) -> None:
    """Raise InvalidInputError when ``path`` cannot be a file we write (a directory, or no parent directory)."""
    if path.is_dir():
        msg = f"{path}: is a directory, not a file; give a file name such as {path / 'route.rtz'}"
        raise InvalidInputError(msg)
    parent = path.parent
    if not parent.exists():
        msg = f"{path}: the directory {parent} does not exist; create it first or choose another folder"
        raise InvalidInputError(msg)
    if not parent.is_dir():
        msg = f"{path}: {parent} is a file, not a directory; choose a path inside a folder"
        raise InvalidInputError(msg)


def _fsync_directory(directory: Path) -> None:
    """Flush the directory entry of a rename to disk where the platform allows it (best effort)."""
    flags = getattr(os, "O_DIRECTORY", None)
    if flags is None:
        return
    try:
        fd = os.open(directory, os.O_RDONLY | flags)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def replacing(target: Path, mode: int | None = None) -> Iterator[IO[bytes]]:
    """A new temporary file beside ``target``, open for binary writing, that replaces ``target`` after the block.

    When the block ends normally the file is closed, gets the permission bits ``mode`` (None: those
    of a new file, 0o666 less the umask) and is renamed over ``target`` with :func:`os.replace`; on
    any exception, interrupts included, it is removed and ``target`` is left as it was. Errors are
    not translated: the caller words them. A block that writes by name (``fh.name``) closes
    ``fh`` first.
    """
    tmp: str | None = None
    try:
        with tempfile.NamedTemporaryFile(
            mode="wb", dir=target.parent, prefix=f".{target.name}.", suffix=".tmp", delete=False
        ) as fh:
            tmp = fh.name
            yield fh
        os.chmod(tmp, _new_file_mode() if mode is None else mode)
        os.replace(tmp, target)
        tmp = None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    _fsync_directory(target.parent)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` so that readers see either the old file or the whole new one.

    The bytes go to a uniquely named temporary file in the same directory, which is flushed and
    fsynced and then renamed over ``path`` with :func:`os.replace`. On any failure the temporary
    file is removed and an existing ``path`` is left byte-identical. A new file gets the usual
    permissions (0o666 less the umask); an existing file keeps its permission bits. A symbolic
    link at ``path`` is replaced by a regular file.

    Parameters
    ----------
    path : str or os.PathLike
        The file to create or replace.
    data : bytes
        The complete new content.

    Returns
    -------
    pathlib.Path
        ``path`` as a Path.

    Raises
    ------
    InvalidInputError
        When ``path`` is a directory, its parent directory is missing, or the operating system
        refuses the write (permission denied, disk full, read-only file system...).
    """
    target = Path(path)
    _check_target(target)
    try:
        mode = stat.S_IMODE(target.stat().st_mode) if target.is_file() else None
    except OSError:
        mode = None
    try:
        with replacing(target, mode) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    except OSError as exc:
        reason = exc.strerror or str(exc)
        msg = f"{target}: cannot write the file ({reason}); check that the folder is writable and the disk not full"
        raise InvalidInputError(msg) from exc
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str, *, encoding: str = "utf-8") -> Path:
    """Encode ``text`` and write it with :func:`atomic_write_bytes` (its guarantees, result and errors).

    Parameters
    ----------
    path : str or os.PathLike
        The file to create or replace.
    text : str
        The complete new content; newlines are written as given (no translation).
    encoding : str, optional
        Text encoding, UTF-8 by default.

    Returns
    -------
    pathlib.Path
        What :func:`atomic_write_bytes` returns: ``path`` as a Path.

    Raises
    ------
    InvalidInputError
        When ``text`` cannot be encoded in ``encoding``, and as :func:`atomic_write_bytes`.
    """
    try:
        data = text.encode(encoding)
    except UnicodeEncodeError as exc:
        msg = f"{path}: the text cannot be encoded as {encoding} ({exc.reason}); write it as UTF-8 instead"
        raise InvalidInputError(msg) from exc
    return atomic_write_bytes(path, data)
