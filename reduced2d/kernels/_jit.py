"""Shared numba compiler settings for every kernel of reduced2d.

Threads that wait between parallel loops spin for a short while only (``GOMP_SPINCOUNT``
1000, unless ``OMP_WAIT_POLICY`` or ``GOMP_SPINCOUNT`` is already set). libgomp's default
spin of 300000 iterations makes two threads on two shared cores, one of them busy with
another process, run 10 to 25 times slower than one thread: the waiting thread burns the
time slice that the working one needs. A short spin still bridges the microseconds between
the two passes of a step, so the cost of a parallel loop on idle cores does not change
(about 2 us here), while a passive wait would cost 10 to 20 us of wake-up per loop. It
must be set before the OpenMP runtime loads, i.e. before the first parallel kernel runs.
"""
import os

if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "1000")

import numba  # noqa: E402  (after the environment of the OpenMP runtime)

#: Every kernel: a float division by zero gives inf or nan as in IEEE arithmetic instead of
#: raising, so that the branch-free laws (:mod:`.geometry`, :mod:`.forces`), whose unused
#: cases divide by zero, need no test and their loops can be vectorised. Never ``fastmath``:
#: without it no operation is reassociated or fused, so vector and scalar code give identical
#: bits.
_SETTINGS = {"cache": True, "fastmath": False, "error_model": "numpy"}
#: Scalar helpers, inlined into the loops that call them.
jit_inline = numba.njit(inline="always", **_SETTINGS)
#: Serial kernels.
jit_serial = numba.njit(**_SETTINGS)
#: Kernels with ``prange`` loops. Each rod's result is gathered by one thread in a fixed
#: order, so results do not depend on the number of threads.
jit_parallel = numba.njit(parallel=True, **_SETTINGS)
