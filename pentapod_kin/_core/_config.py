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

#: The same for the one-pose kernels, which keep the GIL: releasing and taking
#: it back costs about a tenth of such a call (35 of 430 ns on the 2-vCPU
#: development VM, the bare compiled entry point of the inverse), and the call
#: is over before another thread could have used it. They allocate nothing, so
#: they are compiled without Numba's reference counting too (``_nrt``, as
#: :data:`LEAF_JIT`): converting an array argument then makes no counted
#: wrapper, which at one pose is a good part of the call.
POSE_JIT: dict[str, Any] = {**JIT, "nogil": False, "_nrt": False}

#: The same, for kernels that allocate nothing and are called many times a
#: tick: without Numba's reference counting (``_nrt``), a function takes each
#: array argument with an atomic increment and gives it back with a decrement,
#: and an inlined helper taking an array adds a pair at each call; measured
#: with gdb on the planner's tick, some 200 such pairs a tick, about 3 us.
LEAF_JIT: dict[str, Any] = {**JIT, "_nrt": False}

#: The same, for a helper that LLVM inlines into every caller (``alwaysinline``)
#: rather than Numba: Numba's ``inline="always"`` types the callee's code again
#: at every call site, which for the workspace exits' crossings and their
#: search took seconds of compilation a call (5.3 s for one loop over
#: ``ray_events``); LLVM's inlining of the compiled function costs next to
#: nothing, and a loop over it still vectorises.
LLVM_INLINE_JIT: dict[str, Any] = {**LEAF_JIT, "forceinline": True}

#: The same, for the multi-threaded variants of the batch kernels.
PARALLEL_JIT: dict[str, Any] = {**JIT, "parallel": True}

#: An ``acos`` argument this close to +-1 is clamped: the point is on the reach
#: boundary and reachable. Beyond it the foot is out of reach.
ACOS_CLAMP = 1e-12

#: Poses per lane group: the batch kernels run over the flat ``(M * n_legs)``
#: feet in groups of ``LANES * n_legs``, so each vector lane meets the same leg
#: in every group and reads that leg's constants from a ``LANES * n_legs``
#: table by unit-stride loads. A multiple of 8 (doubles in a 512-bit vector);
#: 64 measured fastest of 8, 32, 64 and 128 for the two-loop inverse solve
#: (by thread CPU time on the shared 2-core Xeon: 55, 46, 41-44, 47 ns per pose).
LANES = 64

#: Vector width the batch kernels ask LLVM for, bits (``prefer-vector-width``).
#: LLVM's default on AVX-512 CPUs is 256; the inverse loop is long enough that
#: twice the lanes per instruction pay. On CPUs without AVX-512 LLVM takes
#: the widest it has.
VECTOR_BITS = 512

#: Poses the posed kernels (``_posed.py``) de-interleave into per-leg scratch
#: at a time: the scratch and the block's input and output stay in L1/L2.
BLOCK = 128

#: Parallel kernels split their lane groups into this many contiguous chunks,
#: shared out among Numba's threads.
PARALLEL_CHUNKS = 64
