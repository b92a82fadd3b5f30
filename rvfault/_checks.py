"""Ground-floor argument checks shared by the library and the commands (one implementation each).

* :func:`positive` — a positive finite number (or whole number), else :class:`ParameterError`.
* :func:`check_jobs` — a worker count ``>= 1``, capped at the usable CPUs with a note.
* :func:`refuse_unless_overwrite` — an existing output is refused unless ``overwrite``.
* :func:`check_destination` — an output path that can be created and written (not under
  ``/proc`` or ``/sys``, not under a regular file, not read-only), with its free space.

Examples
--------
>>> positive("--speed", 1515.0)
1515.0
>>> positive("--batch", 0, integer=True)
Traceback (most recent call last):
...
rvfault.errors.ParameterError: --batch: must be a whole number > 0, got 0; fix: pass a whole \
number > 0 for --batch
>>> n, note = check_jobs(1)
>>> n, note
(1, None)
"""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path

from .errors import DatasetError, ParameterError

__all__ = ["positive", "MAX_ARRAY_BYTES", "check_array_bytes", "usable_cpus", "check_jobs", "refuse_unless_overwrite",
           "check_destination", "VIRTUAL_ROOTS"]

#: Kernel file systems that can never hold rvfault output.
VIRTUAL_ROOTS = ("/proc", "/sys", "/dev")


#: Largest single array rvfault allocates [B] (a solver's output block, 4 GiB): a larger request
#: is refused before any work, with its size and the fix (fewer runs per batch, shorter records).
MAX_ARRAY_BYTES = 4 * 2**30


def check_array_bytes(what: str, n_bytes: float, fix: str) -> None:
    """Refuse an array of ``n_bytes`` above :data:`MAX_ARRAY_BYTES` with a ResourceError.

    Examples
    --------
    >>> check_array_bytes("duration", 1e9, "simulate less")          # 1 GB: allowed
    >>> check_array_bytes("duration", 1.7e14, "simulate less")
    Traceback (most recent call last):
    ...
    rvfault.errors.ResourceError: duration: needs an array of 170000.0 GB, above the 4.3 GB limit; fix: simulate less
    """
    if n_bytes > MAX_ARRAY_BYTES:
        from .errors import ResourceError

        raise ResourceError(what, f"needs an array of {n_bytes / 1e9:.1f} GB, above the "
                                  f"{MAX_ARRAY_BYTES / 1e9:.1f} GB limit", fix)


def positive(what: str, value, *, integer: bool = False, allow_none: bool = False,
             maximum: float | None = None, fix: str | None = None):
    """Return ``value`` if it is a positive finite number (a whole one with ``integer``).

    Parameters
    ----------
    what : str
        The argument's name as the user wrote it (``"--speed"``, ``"duration"``).
    value : int or float or None
    integer : bool
        Require a whole number (bool is refused).
    allow_none : bool
        ``None`` passes (an optional argument left out).
    maximum : float, optional
        Inclusive upper bound (the range the model covers).
    fix : str, optional
        The fix of the error (default: "pass a positive number for <what>").

    Raises
    ------
    ParameterError
    """
    if value is None and allow_none:
        return None
    kind = "a whole number" if integer else "a number"
    ok_type = (isinstance(value, numbers.Integral) if integer
               else isinstance(value, numbers.Real)) and not isinstance(value, bool)
    if ok_type and not integer:
        ok_type = math.isfinite(value)
    if not ok_type or not value > 0:
        raise ParameterError(what, f"must be {kind} > 0, got {value!r}",
                             fix or f"pass {kind} > 0 for {what}")
    if maximum is not None and value > maximum:
        raise ParameterError(what, f"must be at most {maximum:g}, got {value!r}",
                             fix or f"pass {kind} in (0, {maximum:g}] for {what}")
    return value


def usable_cpus() -> int:
    """CPUs this process may run on (affinity mask, else ``os.cpu_count()``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):                             # pragma: no cover
        return max(1, os.cpu_count() or 1)


def check_jobs(jobs, what: str = "--jobs") -> tuple:
    """Check a worker count and cap it at :func:`usable_cpus`.

    Returns
    -------
    jobs : int
        The count to use.
    note : str or None
        Why it was capped (for the user), or None.

    Raises
    ------
    ParameterError
        ``jobs`` is not a whole number >= 1.
    """
    positive(what, jobs, integer=True, fix=f"pass {what} 1, 2, ... (at most {usable_cpus()} "
                                           "here)")
    cpus = usable_cpus()
    if jobs > cpus:
        return cpus, f"{what} {jobs} capped at {cpus}, the CPUs available to this process"
    return jobs, None


def refuse_unless_overwrite(path, overwrite: bool, *, what: str = "--out",
                            flag: str = "--overwrite", kind: str = "file") -> Path:
    """Refuse an existing ``path`` unless ``overwrite``; refuse the wrong kind always.

    ``kind`` is what will be written there: ``"file"`` (an existing directory is refused even
    with ``overwrite``: rvfault never replaces a directory by a file) or ``"dir"``.

    Raises
    ------
    DatasetError
    """
    p = Path(path)
    if kind == "file" and p.is_dir():
        raise DatasetError(f"{what} {p}", "is a directory, not a file",
                           "give the path of a file to write (e.g. inside that directory)")
    if kind == "dir" and p.exists() and not p.is_dir():
        raise DatasetError(f"{what} {p}", "exists and is not a directory",
                           "choose another path")
    if p.exists() and not overwrite:
        raise DatasetError(f"{what} {p}", "already exists",
                           f"add {flag} to replace what rvfault wrote there, or choose another "
                           "path")
    return p


def _read_only(path) -> bool:
    """Whether ``path`` is on a file system mounted read-only (no permission fixes that)."""
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):
        return False


def check_destination(path, *, what: str = "--out") -> int:
    """Check that ``path`` (file or directory, existing or not) can be created and written.

    Returns the free space of its file system [B].

    Raises
    ------
    DatasetError
        Under ``/proc``, ``/sys`` or ``/dev``, under a regular file, or not writable.
    """
    p = Path(os.path.abspath(path))
    for root in VIRTUAL_ROOTS:
        if p == Path(root) or Path(root) in p.parents:
            raise DatasetError(f"{what} {path}", f"is under {root}, a kernel file system",
                               "choose a directory on a disk, e.g. ./datasets/NAME")
    anc = p
    while not anc.exists():
        anc = anc.parent
    if not anc.is_dir() and anc != p:
        raise DatasetError(f"{what} {path}", f"{anc} is a regular file, not a directory",
                           "choose a path whose parents are directories")
    probe = anc if anc.is_dir() else anc.parent
    if _read_only(probe):
        raise DatasetError(f"{what} {path}", f"{probe} is on a read-only file system",
                           "choose a directory on a writable file system, e.g. "
                           "./datasets/NAME under your home directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise DatasetError(f"{what} {path}", f"permission denied: cannot write in {probe}",
                           "choose a directory you can write, or fix its permissions")
    try:
        st = os.statvfs(probe)
    except OSError:                                               # pragma: no cover
        return -1
    return st.f_bavail * st.f_frsize
