"""Numba options and tuning constants shared by every kernel, kept in one place.

``fastmath=True`` would imply ``nnan``/``ninf`` and let LLVM drop the NaN marks
of unreachable feet, so only flags that keep NaN and inf semantics are on.
``reassoc`` is left out too: it lets LLVM fold the Cody-Waite range reduction
``(x - n*p1) - n*p2`` into ``x - n*(p1 + p2)`` (measured: sin(1e3) off by
4e-14), and no kernel has a reduction loop that would need it to vectorise.
``cache=True`` keeps the compiled code between processes; it sees only the
file of each kernel, so globals read by kernels must be constants, and a change
here needs the ``__pycache__/*.nb[ic]`` files cleared.
"""

from typing import Any

FASTMATH = {"nsz", "arcp", "afn"}

JIT: dict[str, Any] = {"cache": True, "nogil": True, "fastmath": FASTMATH, "error_model": "numpy"}

#: The same, for the multi-threaded variants of the batch kernels.
PARALLEL_JIT: dict[str, Any] = {**JIT, "parallel": True}

#: An ``acos`` argument this close to +-1 is clamped: the point is on the reach
#: boundary and reachable. Beyond it the foot is out of reach.
ACOS_CLAMP = 1e-12

#: Poses de-interleaved into per-leg scratch at a time: the scratch (7 rows of
#: float64) and the block's input and output stay in L1/L2.
BLOCK = 128

#: Parallel kernels split their blocks into this many contiguous chunks (each
#: with its own scratch), shared out among Numba's threads.
PARALLEL_CHUNKS = 64
