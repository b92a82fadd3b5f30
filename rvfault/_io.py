"""Ground-floor file helpers: SHA-256 of a file, atomic writes, an fsynced append, OS errors.

Every rvfault writer that must never leave a half-written file goes through :func:`write_atomic`
(the only implementation): the content is written to a temporary sibling
``.tmp-<name>-<pid>``, fsynced, renamed into place with ``os.replace`` (atomic on POSIX and
Windows for a file on the same file system), and the directory is fsynced, so the file is either
complete or absent. An :class:`OSError` of the operating system (disk full, permission denied,
read-only file system, ...) comes out as an rvfault error naming the path, with a fix
(:func:`os_error`): :class:`~rvfault.errors.ResourceError` for a full disk or quota,
:class:`~rvfault.errors.DatasetError` otherwise; its ``errno`` is the original one.

>>> import tempfile
>>> from pathlib import Path
>>> with tempfile.TemporaryDirectory() as d:
...     p = Path(d) / "a.txt"
...     write_text(p, "rv\\n")
...     sorted(q.name for q in Path(d).iterdir()), sha256_file(p)[:12]
(['a.txt'], '6c0728db04b8')
>>> str(os_error("/data/x", OSError(28, "No space left on device")))
'/data/x: no space left on the device; fix: free disk space or choose another directory'
"""

from __future__ import annotations

import errno as _errno
import hashlib
import os
from pathlib import Path

from .errors import DatasetError, ResourceError, RVFaultError

__all__ = ["sha256_file", "sha256_bytes", "write_atomic", "write_text", "write_bytes",
           "append_line", "os_error", "TMP_PREFIX"]

#: Prefix of the temporary files of :func:`write_atomic` (``.tmp-<name>-<pid>``).
TMP_PREFIX = ".tmp-"


def sha256_file(path) -> str:
    """Hex SHA-256 of the bytes of ``path``, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def sha256_bytes(data: bytes) -> str:
    """Hex SHA-256 of ``data``."""
    return hashlib.sha256(data).hexdigest()


def os_error(path, exc: OSError) -> RVFaultError:
    """The rvfault error (what, problem, fix) of an operating-system error on ``path``."""
    code = getattr(exc, "errno", None)
    if code in (_errno.ENOSPC, getattr(_errno, "EDQUOT", -1)):
        err = ResourceError(str(path), "no space left on the device",
                            "free disk space or choose another directory")
    elif code in (_errno.EACCES, _errno.EPERM):
        err = DatasetError(str(path), "permission denied",
                           "choose a directory you can write, or fix its permissions")
    elif code == _errno.EROFS:
        err = DatasetError(str(path), "read-only file system",
                           "choose a directory on a writable file system")
    elif code in (_errno.ENOTDIR, _errno.EEXIST, _errno.EISDIR):
        err = DatasetError(str(path), f"{exc.strerror or exc} (a file is in the way of a "
                           "directory or the reverse)", "choose another path")
    else:
        err = DatasetError(str(path), exc.strerror or str(exc), "check the path and the disk")
    err.errno = code
    return err


def _fsync_dir(path: Path):
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_atomic(path: Path, write) -> None:
    """Call ``write(tmp_path)``, fsync the temporary file and rename it to ``path``.

    Raises
    ------
    ResourceError, DatasetError
        The operating system refused (:func:`os_error`); no temporary file is left.
    """
    path = Path(path)
    tmp = path.parent / f"{TMP_PREFIX}{path.name}-{os.getpid()}"
    try:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write(tmp)
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
            os.replace(tmp, path)
        finally:
            try:
                tmp.unlink()
            except FileNotFoundError:
                pass
            except OSError:                                       # pragma: no cover
                pass
    except RVFaultError:
        raise
    except OSError as exc:
        raise os_error(path, exc) from None
    _fsync_dir(path.parent)


def write_text(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically (:func:`write_atomic`)."""
    write_atomic(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (:func:`write_atomic`)."""
    write_atomic(path, lambda tmp: Path(tmp).write_bytes(data))


def append_line(path: Path, line: str) -> None:
    """Append ``line`` and a newline to ``path`` (UTF-8) and fsync: a journal record.

    A crash can leave only a torn last line, which a reader of the journal must ignore.
    """
    data = (line.rstrip("\n") + "\n").encode("utf-8")
    try:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            view = memoryview(data)
            while view:
                n = os.write(fd, view)
                view = view[n:]
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        raise os_error(path, exc) from None
