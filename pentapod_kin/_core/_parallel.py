"""Choosing the serial or the multi-threaded variant of a batch kernel.

Waking Numba's thread pool costs microseconds, so small batches (one control
cycle) run the serial kernel. Numba's ``workqueue`` threading layer aborts the
process when two Python threads are inside parallel kernels at once, so one
lock, shared by every parallel kernel of the package, admits one caller at a
time; a thread that finds it taken runs the serial kernel instead of waiting
(the kernels release the GIL, so such threads still run side by side).
"""

import threading
from typing import Any

import numpy as np
from numba import typeof

#: Batches from this many poses up go to the parallel kernel. On the 2-core
#: development machine two threads beat one from about 400 poses (best of
#: 200 calls: 512 poses 16 us serial, 11 us parallel); the margin keeps small
#: batches off the thread pool when the other core is busy.
PARALLEL_MIN_POSES = 1024

_PARALLEL_LOCK = threading.Lock()


def run_batch(serial, parallel, batch: np.ndarray, *args) -> None:
    """Call ``serial(batch, *args)`` or ``parallel(batch, *args)``.

    The parallel kernel is taken for C-contiguous batches of at least
    :data:`PARALLEL_MIN_POSES` poses when no other thread is in one; strided
    and broadcast views stay serial, so only one layout is compiled for it,
    and take the serial kernel's any-strides variant. ``batch`` is passed
    read-only.
    """
    if batch.flags.writeable:
        # the kernels never write their input: a read-only view makes one
        # compiled variant serve writeable and read-only input alike (each
        # variant of a batch kernel is 4-13 s of compilation; the view 0.3 us)
        batch = batch.view()
        batch.flags.writeable = False
    if not batch.flags.c_contiguous:
        _any_strides(serial, batch, args)
    elif batch.shape[0] >= PARALLEL_MIN_POSES and _PARALLEL_LOCK.acquire(blocking=False):
        try:
            parallel(batch, *args)
        finally:
            _PARALLEL_LOCK.release()
    else:
        serial(batch, *args)


def _any_strides(kernel: Any, batch: np.ndarray, args: tuple[Any, ...]) -> None:
    """Call ``kernel(batch, *args)`` through its variant for any strides.

    Numba compiles a variant for each layout it meets (Fortran order,
    strided, broadcast: 4-13 s of compilation each); the any-strides (``"A"``)
    one reads every such batch, so it is the one compiled (or loaded from the
    cache) and called, through its compiled entry point, which unboxes the
    batch with its own strides. Typing the arguments here costs a few
    microseconds a call, and only such batches pay it.
    """
    signature = (typeof(batch).copy(layout="A"), *(typeof(a) for a in args))
    compiled = kernel.overloads.get(signature)
    if compiled is None:
        kernel.compile(signature)
        compiled = kernel.overloads[signature]
    compiled.entry_point(batch, *args)
