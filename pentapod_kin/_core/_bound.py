"""Bound kernels: the batch kernels' cost if only their divider, arithmetic or memory bound.

Each reads and writes exactly the arrays of one batch kernel, flattened, in
one pass, with the same Numba options (``error_model="numpy"``, the
fastmath subset of :mod:`._config`). The ``divsqrt`` kernels also do, per leg,
the divisions and square roots the inverse solve does, all independent of each
other so only the divider's throughput binds; the ``stream`` kernels do one
add or compare per value, so only the bytes moved bind. A leg's three values
are taken from the three thirds of the flat array (leg ``j`` reads ``src[j]``,
``src[L + j]``, ``src[2 L + j]``): the same bytes as the kernel's, by unit-stride
loads that need no de-interleaving, so the bound is the lower one. ``bench/`` and
``pentapod-kin bench`` print each batch kernel as a multiple of its bound.

The counts come from the solve's own code: :func:`._leg.solve_leg` calls
:func:`._vmath.atan2` three times (one ``/`` each) and ``math.sqrt`` twice,
and nothing else divides or takes a root; ``bench/asm_check.py`` checks that
both the kernel's and the bound's vector loops hold those packed instructions.

The ``arith`` kernels also do, per leg, as many multiplies (or FMAs) and adds
(or subtracts) as the kernel's vector loops hold (:data:`SOLVE_MULS_PER_LEG`
and the rest, counted in the AVX-512 assembly of the development EPYC), in
four independent chains each, on top of the ``divsqrt`` work for the solve:
what the kernel would cost if only its arithmetic bound, without its compares,
selects, permutes and scratch traffic. Each count is rounded down, so the
bound stays a lower one.
"""

import math

from numba import njit, prange

from ._config import JIT, PARALLEL_CHUNKS, PARALLEL_JIT
from ._vmath import fma

__all__ = [
    "DIVISIONS_PER_LEG",
    "FORWARD_ADDS_PER_LEG",
    "FORWARD_MULS_PER_LEG",
    "SOLVE_ADDS_PER_LEG",
    "SOLVE_MULS_PER_LEG",
    "SQRTS_PER_LEG",
    "arith_angles",
    "arith_angles_parallel",
    "arith_feet",
    "arith_feet_parallel",
    "arith_mask",
    "arith_mask_parallel",
    "divsqrt_angles",
    "divsqrt_angles_parallel",
    "divsqrt_mask",
    "divsqrt_mask_parallel",
    "stream_angles",
    "stream_feet",
    "stream_feet_parallel",
    "stream_angles_parallel",
    "stream_mask",
    "stream_mask_parallel",
]

#: Divisions of one leg's inverse solve: one per ``atan2``, three ``atan2``.
DIVISIONS_PER_LEG = 3
#: Square roots of one leg's inverse solve: the radial reach and Heron's sine.
SQRTS_PER_LEG = 2
#: Packed multiplies and FMAs, and packed adds and subtracts, of the inverse
#: solve's two vector loops (38 + 30 and 25 + 17, ``bench/asm_check.py``);
#: the workspace check's loops hold the same.
SOLVE_MULS_PER_LEG = 68
SOLVE_ADDS_PER_LEG = 42
#: The same for the vector loop of forward kinematics (three ``sincos``).
FORWARD_MULS_PER_LEG = 77
FORWARD_ADDS_PER_LEG = 25


@njit(inline="always", **JIT)
def _divsqrt(x, y, z):
    """Three divisions and two square roots of one leg's values, all independent."""
    return x / y, y / z, z / x, math.sqrt(x * x + y * y), math.sqrt(y * y + z * z)


@njit(inline="always", **JIT)
def _chains(x, y, z, fma_rounds, add_rounds):
    """Four FMA chains of ``fma_rounds`` and four add chains of ``add_rounds``, summed.

    ``4 fma_rounds`` FMAs and ``15 + 4 add_rounds`` adds (8 to start the
    chains, 7 to sum them), independent of each other but for the sum, so
    only the FMA and add throughput binds.
    """
    a0, a1, a2, a3 = x + 0.25, x + 0.5, x + 0.75, x + 1.0
    b0, b1, b2, b3 = y + 0.25, y + 0.5, y + 0.75, y + 1.0
    for _ in range(fma_rounds):
        a0, a1, a2, a3 = fma(a0, y, z), fma(a1, y, z), fma(a2, y, z), fma(a3, y, z)
    for _ in range(add_rounds):
        b0, b1, b2, b3 = b0 + z, b1 + z, b2 + z, b3 + z
    return ((a0 + a1) + (a2 + a3)) + ((b0 + b1) + (b2 + b3))


#: :func:`_chains` rounds of the ``arith`` bounds: ``_divsqrt`` already does 4
#: multiplies and 2 adds, the stores 1 to 4 adds more.
_SOLVE_FMA_ROUNDS = (SOLVE_MULS_PER_LEG - 4) // 4
_SOLVE_ADD_ROUNDS = (SOLVE_ADDS_PER_LEG - 15 - 2 - 4) // 4
_FORWARD_FMA_ROUNDS = FORWARD_MULS_PER_LEG // 4
_FORWARD_ADD_ROUNDS = (FORWARD_ADDS_PER_LEG - 15 - 2) // 4


@njit(inline="always", **JIT)
def _thirds(a, lo, hi):
    """Legs ``[lo, hi)`` of each third of the flat ``a`` (one value of each leg), as views.

    The loops index the views from 0: indexed at ``lo + j`` with ``lo`` computed
    at run time (the parallel chunks), ``a`` keeps Numba's negative-index
    wraparound inside the loop, which then does not vectorise (the parallel
    bounds ran 4x slower than the serial ones on one thread).
    """
    n = a.size // 3
    return a[lo:hi], a[n + lo:n + hi], a[2 * n + lo:2 * n + hi]


@njit(inline="always", **JIT)
def _divsqrt_angles_range(src, dst, ok, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    u, v, w = _thirds(dst, lo, hi)
    mask = ok[lo:hi]
    for j in range(mask.size):
        q1, q2, q3, r1, r2 = _divsqrt(x[j], y[j], z[j])
        u[j] = q1 + r1
        v[j] = q2 + r2
        w[j] = q3
        mask[j] = r1 > r2


@njit(inline="always", **JIT)
def _divsqrt_mask_range(src, ok, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    mask = ok[lo:hi]
    for j in range(mask.size):
        q1, q2, q3, r1, r2 = _divsqrt(x[j], y[j], z[j])
        mask[j] = q1 + q2 + r1 > q3 + r2


@njit(inline="always", **JIT)
def _stream_angles_range(src, dst, ok, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    u, v, w = _thirds(dst, lo, hi)
    mask = ok[lo:hi]
    for j in range(mask.size):
        u[j] = x[j] + 1.0
        v[j] = y[j] + 1.0
        w[j] = z[j] + 1.0
        mask[j] = x[j] > y[j]


@njit(inline="always", **JIT)
def _stream_feet_range(src, dst, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    u, v, w = _thirds(dst, lo, hi)
    for j in range(x.size):
        u[j] = x[j] + 1.0
        v[j] = y[j] + 1.0
        w[j] = z[j] + 1.0


@njit(inline="always", **JIT)
def _stream_mask_range(src, ok, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    mask = ok[lo:hi]
    for j in range(mask.size):
        mask[j] = x[j] + y[j] > z[j]


@njit(inline="always", **JIT)
def _arith_angles_range(src, dst, ok, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    u, v, w = _thirds(dst, lo, hi)
    mask = ok[lo:hi]
    for j in range(mask.size):
        q1, q2, q3, r1, r2 = _divsqrt(x[j], y[j], z[j])
        s = _chains(x[j], y[j], z[j], _SOLVE_FMA_ROUNDS, _SOLVE_ADD_ROUNDS)
        u[j] = (q1 + r1) + s
        v[j] = q2 + r2
        w[j] = q3
        mask[j] = r1 > r2


@njit(inline="always", **JIT)
def _arith_mask_range(src, ok, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    mask = ok[lo:hi]
    for j in range(mask.size):
        q1, q2, q3, r1, r2 = _divsqrt(x[j], y[j], z[j])
        s = _chains(x[j], y[j], z[j], _SOLVE_FMA_ROUNDS, _SOLVE_ADD_ROUNDS)
        mask[j] = q1 + q2 + r1 + s > q3 + r2


@njit(inline="always", **JIT)
def _arith_feet_range(src, dst, lo, hi):
    x, y, z = _thirds(src, lo, hi)
    u, v, w = _thirds(dst, lo, hi)
    for j in range(x.size):
        s = _chains(x[j], y[j], z[j], _FORWARD_FMA_ROUNDS, _FORWARD_ADD_ROUNDS)
        u[j] = s
        v[j] = s + y[j]
        w[j] = s + z[j]


@njit(inline="always", **JIT)
def _chunk(chunk, n):
    """Legs ``[lo, hi)`` of chunk ``chunk`` of :data:`PARALLEL_CHUNKS` over ``n`` legs."""
    return chunk * n // PARALLEL_CHUNKS, (chunk + 1) * n // PARALLEL_CHUNKS


@njit(**JIT)
def divsqrt_angles(src, dst, ok):
    """Write :func:`_divsqrt` of each leg of ``src`` ``(3 L,)`` into ``dst`` and ``ok`` ``(L,)``."""
    _divsqrt_angles_range(src, dst, ok, 0, ok.size)


@njit(**PARALLEL_JIT)
def divsqrt_angles_parallel(src, dst, ok):
    """:func:`divsqrt_angles` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, ok.size)
        _divsqrt_angles_range(src, dst, ok, lo, hi)


@njit(**JIT)
def divsqrt_mask(src, ok):
    """:func:`divsqrt_angles` writing only the mask, as the workspace check does."""
    _divsqrt_mask_range(src, ok, 0, ok.size)


@njit(**PARALLEL_JIT)
def divsqrt_mask_parallel(src, ok):
    """:func:`divsqrt_mask` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, ok.size)
        _divsqrt_mask_range(src, ok, lo, hi)


@njit(**JIT)
def stream_angles(src, dst, ok):
    """Read ``src`` ``(3 L,)``, write ``dst`` ``(3 L,)`` and ``ok`` ``(L,)``: the bytes only."""
    _stream_angles_range(src, dst, ok, 0, ok.size)


@njit(**PARALLEL_JIT)
def stream_angles_parallel(src, dst, ok):
    """:func:`stream_angles` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, ok.size)
        _stream_angles_range(src, dst, ok, lo, hi)


@njit(**JIT)
def stream_mask(src, ok):
    """Read ``src`` ``(3 L,)``, write ``ok`` ``(L,)``: the bytes of the workspace check."""
    _stream_mask_range(src, ok, 0, ok.size)


@njit(**PARALLEL_JIT)
def stream_mask_parallel(src, ok):
    """:func:`stream_mask` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, ok.size)
        _stream_mask_range(src, ok, lo, hi)


@njit(**JIT)
def stream_feet(src, dst):
    """Read ``src`` ``(3 L,)``, write ``dst`` ``(3 L,)``: the bytes of forward kinematics."""
    _stream_feet_range(src, dst, 0, src.size // 3)


@njit(**PARALLEL_JIT)
def stream_feet_parallel(src, dst):
    """:func:`stream_feet` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, src.size // 3)
        _stream_feet_range(src, dst, lo, hi)


@njit(**JIT)
def arith_angles(src, dst, ok):
    """:func:`divsqrt_angles` plus the solve's multiplies and adds (:func:`_chains`)."""
    _arith_angles_range(src, dst, ok, 0, ok.size)


@njit(**PARALLEL_JIT)
def arith_angles_parallel(src, dst, ok):
    """:func:`arith_angles` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, ok.size)
        _arith_angles_range(src, dst, ok, lo, hi)


@njit(**JIT)
def arith_mask(src, ok):
    """:func:`divsqrt_mask` plus the solve's multiplies and adds (:func:`_chains`)."""
    _arith_mask_range(src, ok, 0, ok.size)


@njit(**PARALLEL_JIT)
def arith_mask_parallel(src, ok):
    """:func:`arith_mask` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, ok.size)
        _arith_mask_range(src, ok, lo, hi)


@njit(**JIT)
def arith_feet(src, dst):
    """:func:`stream_feet`'s bytes with forward kinematics' multiplies and adds."""
    _arith_feet_range(src, dst, 0, src.size // 3)


@njit(**PARALLEL_JIT)
def arith_feet_parallel(src, dst):
    """:func:`arith_feet` on all threads."""
    for chunk in prange(PARALLEL_CHUNKS):
        lo, hi = _chunk(chunk, src.size // 3)
        _arith_feet_range(src, dst, lo, hi)
