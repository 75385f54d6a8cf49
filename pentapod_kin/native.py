"""A native C baseline for :func:`pentapod_kin.inverse`.

How far is the Numba kernel from compiled C? This module compiles a plain C
loop of the same equations (``native_ik.c``, shipped with the package) with
the system's C compiler at ``-O3 -march=native -ffast-math``, loads it with
:mod:`ctypes`, and times it beside :func:`pentapod_kin.inverse` and the NumPy
baseline (:class:`pentapod_kin.baselines.NumpyKinematics`) on the same feet in
one run, so the ratios hold on a noisy machine. The C loop checks no joint
limits and writes no NaN marks, so it does less work than the other two.

Without a C compiler (or when the compile fails) nothing is raised:
:func:`compile_native` returns ``None`` with the reason in
:func:`unavailable_reason`, and :func:`compare` prints that reason and skips
the C row. Run it as ``python -m pentapod_kin.native [POSES]``.

The feet are those of every benchmark (:func:`pentapod_kin.benchmark.benchmark_angles`:
joint angles drawn in the inner 90% of each range, and the feet they put down).
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from importlib import resources
from typing import TextIO

import numpy as np
from numpy.typing import NDArray

from .baselines import NumpyKinematics
from .benchmark import benchmark_angles, best_time
from .kinematics import forward, inverse
from .robot import Robot

__all__ = [
    "C_FLAGS",
    "NativeComparison",
    "NativeInverse",
    "compare",
    "compile_native",
    "find_compiler",
    "main",
    "unavailable_reason",
]

#: Optimisation flags of the C baseline.
C_FLAGS = ("-O3", "-march=native", "-ffast-math")
_SOURCE = "native_ik.c"
_reason: str | None = None
_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def find_compiler() -> str | None:
    """Find the C compiler: ``$CC`` if set, else the first of ``cc``, ``gcc``, ``clang``.

    Returns
    -------
    str or None
        The compiler's path, or None when there is none.
    """
    env = os.environ.get("CC")
    candidates = [env] if env else ["cc", "gcc", "clang"]
    for name in candidates:
        path = shutil.which(name)
        if path:
            return path
    return None


def unavailable_reason() -> str | None:
    """Why the last :func:`compile_native` returned None (None after a success)."""
    return _reason


class NativeInverse:
    """The compiled C loop for one robot.

    Parameters
    ----------
    robot : Robot
    library : ctypes.CDLL
        The loaded shared object (from :func:`compile_native`).
    """

    def __init__(self, robot: Robot, library: ctypes.CDLL) -> None:
        self.robot = robot
        self._fn = library.ik_c
        self._fn.argtypes = [_DOUBLE_P, _DOUBLE_P, ctypes.c_long, ctypes.c_int, _DOUBLE_P,
                             _DOUBLE_P, _DOUBLE_P, ctypes.c_double, ctypes.c_double,
                             ctypes.c_double]
        self._fn.restype = None
        self._hip = np.ascontiguousarray(robot.hip_positions, dtype=np.float64)
        self._cos = np.ascontiguousarray(np.cos(robot.mount_angles), dtype=np.float64)
        self._sin = np.ascontiguousarray(np.sin(robot.mount_angles), dtype=np.float64)

    def __call__(self, feet: NDArray[np.float64],
                 out: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Angles ``(..., n_legs, 3)`` of C-contiguous float64 ``feet`` (not checked further).

        Parameters
        ----------
        feet : ndarray of float64, shape (..., n_legs, 3)
        out : ndarray of float64, same shape, optional
            Written in place and returned.

        Returns
        -------
        ndarray of float64, shape (..., n_legs, 3)
            ``theta, phi, alpha``; no joint-limit check, no NaN marks.
        """
        feet = np.ascontiguousarray(feet, dtype=np.float64)
        if feet.shape[-2:] != (self.robot.n_legs, 3):
            raise ValueError(f"feet must be (..., {self.robot.n_legs}, 3), got {feet.shape}")
        if out is None:
            out = np.empty_like(feet)
        elif out.shape != feet.shape or out.dtype != np.float64 or not out.flags.c_contiguous:
            raise ValueError("out must be a C-contiguous float64 array of the feet's shape")
        n = feet.size // (3 * self.robot.n_legs)
        r = self.robot
        self._fn(feet.ctypes.data_as(_DOUBLE_P), out.ctypes.data_as(_DOUBLE_P), n, r.n_legs,
                 self._hip.ctypes.data_as(_DOUBLE_P), self._cos.ctypes.data_as(_DOUBLE_P),
                 self._sin.ctypes.data_as(_DOUBLE_P), float(r.coxa), float(r.femur),
                 float(r.tibia))
        return out


def compile_native(robot: Robot | None = None, compiler: str | None = None,
                   flags: tuple[str, ...] = C_FLAGS) -> NativeInverse | None:
    """Compile the C loop and load it for ``robot``.

    Parameters
    ----------
    robot : Robot, optional
        Default: the report's robot.
    compiler : str, optional
        Default: :func:`find_compiler`.
    flags : tuple of str, default :data:`C_FLAGS`

    Returns
    -------
    NativeInverse or None
        None when there is no compiler or the compile fails;
        :func:`unavailable_reason` says which.
    """
    global _reason
    robot = Robot() if robot is None else robot
    compiler = compiler or find_compiler()
    if compiler is None:
        _reason = "no C compiler found (set CC, or install cc, gcc or clang)"
        return None
    build = tempfile.mkdtemp(prefix="pentapod_kin_native_")
    src = os.path.join(build, _SOURCE)
    lib = os.path.join(build, "native_ik" + (".dll" if sys.platform == "win32" else ".so"))
    with open(src, "w", encoding="utf-8") as fh:
        fh.write(resources.files(__package__).joinpath(_SOURCE).read_text(encoding="utf-8"))
    obj = os.path.join(build, "native_ik.o")
    # Compiled and linked in two steps: linking with -ffast-math would add crtfastmath, whose
    # constructor turns on flush-to-zero for the whole process when the library is loaded
    # (subnormals become 0 in NumPy and everywhere else); the loop's code is the same.
    steps = ([compiler, "-c", "-fPIC", *flags, src, "-o", obj],
             [compiler, "-shared", obj, "-o", lib, "-lm"])
    for cmd in steps:
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        except OSError as exc:
            _reason = f"could not run {compiler}: {exc}"
            return None
        if done.returncode != 0:
            first = (done.stderr.strip().splitlines() or ["no message"])[0]
            _reason = f"{' '.join(cmd[:2] + list(flags))} failed: {first}"
            return None
    try:
        loaded = ctypes.CDLL(lib)
    except OSError as exc:
        _reason = f"could not load the compiled loop: {exc}"
        return None
    _reason = None
    return NativeInverse(robot, loaded)


@dataclass(frozen=True)
class NativeComparison:
    """Times of one :func:`compare` run, seconds per call on ``poses`` poses."""

    poses: int
    n_legs: int
    pentapod_kin_s: float
    numpy_s: float
    native_s: float | None
    max_angle_diff: float
    """Largest ``|pentapod_kin.inverse - NumPy|`` over the reachable legs, radians."""
    masks_equal: bool
    """Whether ``pentapod_kin.inverse`` and NumPy agree on every ``ok``."""
    native_diff: float | None
    """Largest ``|C - NumPy|`` over the legs NumPy finds reachable, radians (None if skipped)."""
    compiler: str | None
    skipped: str | None
    """Why the C loop was not timed, or None."""

    def ns_per_pose(self, seconds: float) -> float:
        """``seconds`` per call as nanoseconds per pose."""
        return seconds / self.poses * 1e9


def compare(robot: Robot | None = None, poses: int = 200_000, round_s: float = 0.05,
            file: TextIO | None = sys.stdout) -> NativeComparison:
    """Time ``pentapod_kin.inverse``, the C loop and NumPy on the same feet, in one run.

    Parameters
    ----------
    robot : Robot, optional
        Default: the report's robot.
    poses : int, default 200_000
    round_s : float, default 0.05
        Length of each timing round, seconds (best of 5 rounds; NumPy of 3).
    file : text stream or None, default stdout
        Where the table is printed; None prints nothing.

    Returns
    -------
    NativeComparison
    """
    robot = Robot() if robot is None else robot
    feet = np.ascontiguousarray(forward(robot, benchmark_angles(robot, poses)), dtype=np.float64)
    numpy_k = NumpyKinematics(robot)
    angles, ok = inverse(robot, feet)
    ref, ok_ref = numpy_k.inverse(feet)
    diff = float(np.nanmax(np.abs(np.asarray(angles) - ref))) if ok_ref.any() else 0.0
    t_pk = best_time(lambda: inverse(robot, feet), round_s)
    t_np = best_time(lambda: numpy_k.inverse(feet), round_s, rounds=3)
    compiler = find_compiler()
    native = compile_native(robot, compiler)
    t_c = native_diff = None
    if native is not None:
        out = np.empty_like(feet)
        c_angles = native(feet, out).copy()
        native_diff = float(np.max(np.abs(c_angles - ref)[ok_ref], initial=0.0))
        t_c = best_time(lambda: native(feet, out), round_s)
    result = NativeComparison(poses, robot.n_legs, t_pk, t_np, t_c, diff,
                              bool(np.array_equal(ok, ok_ref)), native_diff, compiler,
                              unavailable_reason())
    if file is not None:
        print(f"poses {poses}, legs {robot.n_legs}; max |angle - NumPy| {diff:.2e} rad; "
              f"ok masks equal: {result.masks_equal}"
              + ("" if native_diff is None else f"; max |C - NumPy| {native_diff:.2e} rad"),
              file=file)
        label = f"C {' '.join(C_FLAGS)}"
        rows = [("pentapod_kin.inverse", t_pk), (label, t_c), ("NumPy + limits", t_np)]
        for name, t in rows:
            value = "skipped" if t is None else f"{result.ns_per_pose(t):8.1f} ns/pose"
            print(f"{name:34s} {value}", file=file)
        if t_c is None:
            print(f"C loop skipped: {result.skipped}", file=file)
            print(f"ratio: {t_np / t_pk:.1f}x NumPy", file=file)
        else:
            print(f"ratio: {t_c / t_pk:.2f}x the C loop, {t_np / t_pk:.1f}x NumPy", file=file)
    return result


def main(argv: list[str] | None = None) -> int:
    """``python -m pentapod_kin.native [POSES]``: print :func:`compare`'s table."""
    args = sys.argv[1:] if argv is None else argv
    try:
        poses = int(args[0]) if args else 200_000
        if poses < 1:
            raise ValueError
    except ValueError:
        print(f"usage: python -m pentapod_kin.native [POSES], got {' '.join(args)!r}",
              file=sys.stderr)
        return 2
    compare(poses=poses)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
