"""Inspect the machine code of the batch kernels and of their bound kernels.

For each kernel (compiled afresh, since cached code cannot be inspected) it
prints the widest vector register its packed double arithmetic uses, the
packed and scalar divisions and square roots, the packed multiplies (FMAs
included) and adds (subtracts included), which the ``arith`` bounds repeat per
leg, the gathers and scatters, the permutes (the de-interleaving) and the
calls. A kernel whose loop vectorised
has as many packed divisions and square roots as its bound
(:mod:`pentapod_kin._core._bound`), no gathers, and no calls but Numba's
runtime and the libm fallback of ``forward``. The answer depends on the CPU,
so this is a script, not a test. Run from the repository root::

    python bench/asm_check.py
"""

import re

import numpy as np
from numba import njit

import pentapod_kin as pk
from pentapod_kin._core import _bound, _kernels

PATTERNS = {
    "packed div": r"vdivpd\s",
    "scalar div": r"vdivsd\s",
    "packed sqrt": r"vsqrtpd\s",
    "packed mul/fma": r"v(?:mul|f(?:n)?m(?:add|sub)\w*)pd\s",
    "packed add/sub": r"v(?:add|sub)pd\s",
    "scalar sqrt": r"vsqrtsd\s",
    "gather": r"vgather\w+\s",
    "scatter": r"vscatter\w+\s",
    "permute/shuffle": r"v(?:perm|shuf|unpck)\w*\s",
    "call": r"\bcall\w*\s",
}


def _width(asm):
    """Widest register of any packed double arithmetic, in bits (0 when none)."""
    packed = re.findall(r"^\s+v(?:add|mul|fmadd\w*|div|sqrt|sub)pd\s+[^\n]*%([xyz])mm", asm, re.M)
    return max(({"x": 128, "y": 256, "z": 512}[r] for r in packed), default=0)


def fresh_asm(kernel, *args):
    """Assembly of ``kernel`` recompiled without the on-disk cache for ``args``."""
    options = {k: v for k, v in kernel.targetoptions.items() if k != "nopython"}
    fresh = njit(**{**options, "cache": False})(kernel.py_func)
    fresh(*args)
    return fresh.inspect_asm(fresh.signatures[0])


def _calls(robot):
    feet = np.ascontiguousarray(pk.forward(robot, np.zeros((300, robot.n_legs, 3))))
    p = robot._params
    angles, mask = np.empty_like(feet), np.empty(feet.shape[:-1], dtype=bool)
    flat, flat_out, flat_mask = feet.reshape(-1), angles.reshape(-1), mask.reshape(-1)
    return {
        "inverse_kernel": (_kernels.inverse_kernel, feet, p, angles, mask),
        "workspace_kernel": (_kernels.workspace_kernel, feet, p, mask),
        "forward_kernel": (_kernels.forward_kernel, feet, p, angles),
        "bound divsqrt_angles": (_bound.divsqrt_angles, flat, flat_out, flat_mask),
        "bound divsqrt_mask": (_bound.divsqrt_mask, flat, flat_mask),
        "bound arith_angles": (_bound.arith_angles, flat, flat_out, flat_mask),
        "bound arith_mask": (_bound.arith_mask, flat, flat_mask),
        "bound arith_feet": (_bound.arith_feet, flat, flat_out),
        "bound stream_angles": (_bound.stream_angles, flat, flat_out, flat_mask),
        "bound stream_mask": (_bound.stream_mask, flat, flat_mask),
        "bound stream_feet": (_bound.stream_feet, flat, flat_out),
    }


def main():
    """Print one line per kernel."""
    robot = pk.Robot()
    print(f"expected in the inverse solve's vector loop: {_bound.DIVISIONS_PER_LEG} packed "
          f"divisions, {_bound.SQRTS_PER_LEG} packed square roots (plus the scalar copies "
          "of the remainder loop)")
    for name, (kernel, *args) in _calls(robot).items():
        asm = fresh_asm(kernel, *args)
        counts = ", ".join(f"{label} {len(re.findall(p, asm))}" for label, p in PATTERNS.items())
        print(f"{name}: vector width {_width(asm)} bits; {counts}")


if __name__ == "__main__":
    main()
