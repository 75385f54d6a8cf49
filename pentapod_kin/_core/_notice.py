"""One line on stderr while the kernels compile on a cold Numba cache.

On a cold cache (a fresh install, or after the sources changed) the kernels
compile as they are first used: the single-pose inverse kernel on import
(it has explicit signatures), the rest on their first call, tens of seconds in
all, in silence. When stderr is a terminal and the cache holds no up-to-date
compiled ``inverse_pose_kernel`` (the one import compiles), this says so, once,
at import.
Scripts, pipes and tests (stderr not a terminal) get nothing, so a command's
one-line error output stays one line.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import TextIO

HERE = Path(__file__).resolve().parent
#: The kernel module whose cache entries stand for all of them (its one-pose
#: inverse kernel has explicit signatures: import compiles it).
KERNELS = HERE / "_pose.py"
MESSAGE = ("pentapod_kin: compiling the Numba kernels as they are first used (after installing "
           "or updating: up to half a minute; they are cached for later runs) ...")


def cache_dirs() -> list[Path]:
    """Where Numba keeps this package's compiled kernels: NUMBA_CACHE_DIR if set, else in-tree."""
    env = os.environ.get("NUMBA_CACHE_DIR")
    return [Path(env)] if env else [HERE / "__pycache__"]


def kernels_cached(dirs: Iterable[Path] | None = None, source: Path = KERNELS) -> bool:
    """Whether a compiled ``inverse_pose_kernel`` newer than its source is in the cache."""
    tag = f"py{sys.version_info.major}{sys.version_info.minor}"
    pattern = f"{source.stem}.inverse_pose_kernel-*.{tag}.nbi"
    try:
        stamp = source.stat().st_mtime
    except OSError:
        return True  # no source to compile from: nothing to announce
    for folder in cache_dirs() if dirs is None else dirs:
        if not folder.is_dir():
            continue
        found = folder.glob(pattern) if folder.name == "__pycache__" else folder.rglob(pattern)
        if any(entry.stat().st_mtime >= stamp for entry in found):
            return True
    return False


def notify_if_cold(stream: TextIO | None = None, dirs: Iterable[Path] | None = None) -> bool:
    """Print :data:`MESSAGE` on ``stream`` (stderr) if it is a terminal and the cache is cold.

    Returns
    -------
    bool
        Whether the line was printed.
    """
    stream = sys.stderr if stream is None else stream
    try:
        interactive = stream.isatty()
    except (AttributeError, ValueError):  # closed or not a file
        return False
    if not interactive or os.environ.get("NUMBA_DISABLE_JIT") == "1" or kernels_cached(dirs):
        return False
    print(MESSAGE, file=stream, flush=True)
    return True
