"""Choosing the serial or the multi-threaded variant of a batch kernel.

Waking Numba's thread pool costs microseconds, so small batches (one control
cycle) run the serial kernel. Numba's ``workqueue`` threading layer aborts the
process when two Python threads are inside parallel kernels at once, so one
lock, shared by every parallel kernel of the package, admits one caller at a
time; a thread that finds it taken runs the serial kernel instead of waiting
(the kernels release the GIL, so such threads still run side by side).
"""

import threading

import numpy as np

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
    and broadcast views stay serial, so only one layout is compiled for it.
    """
    if batch.flags.writeable:
        # the kernels never write their input: a read-only view makes one
        # compiled variant serve writeable and read-only input alike (each
        # variant of a batch kernel is 4-13 s of compilation; the view 0.3 us)
        batch = batch.view()
        batch.flags.writeable = False
    if (
        batch.shape[0] >= PARALLEL_MIN_POSES
        and batch.flags.c_contiguous
        and _PARALLEL_LOCK.acquire(blocking=False)
    ):
        try:
            parallel(batch, *args)
        finally:
            _PARALLEL_LOCK.release()
    else:
        serial(batch, *args)
