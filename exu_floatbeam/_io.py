"""Atomic file writes: a reader sees the old file or the whole new one, never a half-written one."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import OutputError


def atomic_write_bytes(path, data: bytes, *, durable: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file in the target folder, then ``os.replace``).

    A killed process leaves the old file or the whole new one, never a part. With
    ``durable``, a power loss or a crash of the machine does not leave a part
    either (the rename itself may then be lost: the old file or none).

    Parameters
    ----------
    path : str or os.PathLike
        Target file; its folder must exist.
    data : bytes
        The whole content.
    durable : bool
        Flush the content to the disk (``fsync``) before the rename (the sweep's run records).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    OutputError
        (a FloatBeamError and an OSError) naming the target when the folder is missing or not writable.
    """
    path = Path(path)
    _check_parent(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise OutputError(f"cannot write {str(path)!r}: {err.strerror or err}") from err
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            if durable:
                fh.flush()
                os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the file the usual permissions
        os.replace(tmp, path)
    except OSError as err:
        _remove(tmp)
        raise OutputError(f"cannot write {str(path)!r}: {err.strerror or err}") from err
    except BaseException:
        _remove(tmp)
        raise
    return path


@contextmanager
def atomic_output_path(path) -> Iterator[Path]:
    """A temporary file name beside ``path`` for a writer that takes a file name; renamed to ``path`` on success.

    For writers that cannot hand over bytes (a movie encoder): the block writes the temporary file, which then
    replaces ``path`` atomically; on an error or an interrupt it is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : str or os.PathLike
        Target file; its folder must exist.

    Yields
    ------
    pathlib.Path
        The temporary file (same folder and suffix as ``path``).

    Raises
    ------
    OutputError
        Naming the target when its folder is missing or not writable.
    """
    path = Path(path)
    _check_parent(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    except OSError as err:
        raise OutputError(f"cannot write {str(path)!r}: {err.strerror or err}") from err
    os.close(fd)
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as err:
        _remove(tmp)
        raise OutputError(f"cannot write {str(path)!r}: {err.strerror or err}") from err
    except BaseException:
        _remove(tmp)
        raise


def atomic_write_text(path, text: str) -> Path:
    """:func:`atomic_write_bytes` of ``text`` encoded as UTF-8.

    Parameters
    ----------
    path : str or os.PathLike
        Target file.
    text : str
        The whole content.

    Returns
    -------
    pathlib.Path
    """
    return atomic_write_bytes(path, text.encode("utf-8"))


def check_output_folder(folder) -> Path:
    """Make sure ``folder`` exists (created if missing) and is writable, before any work is done.

    Parameters
    ----------
    folder : str or os.PathLike

    Returns
    -------
    pathlib.Path

    Raises
    ------
    OutputError
        Naming the folder and the reason (an existing file, no permission, ...).
    """
    out = Path(folder)
    if out.exists() and not out.is_dir():
        raise OutputError(f"cannot write into {str(out)!r}: it exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-test.", dir=out)
    except OSError as err:
        raise OutputError(f"cannot write into {str(out)!r}: {err.strerror or err}") from err
    os.close(fd)
    _remove(probe)
    return out


def _check_parent(path: Path) -> None:
    """An OutputError naming ``path`` unless its folder exists (a file in its place is named as such)."""
    if not path.parent.is_dir():
        why = (f"{str(path.parent)!r} is a file, not a folder" if path.parent.exists() else
               f"the folder {str(path.parent)!r} does not exist")
        raise OutputError(f"cannot write {str(path)!r}: {why}")


def _remove(path) -> None:
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass

