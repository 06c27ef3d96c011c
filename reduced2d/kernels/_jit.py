"""Shared numba compiler settings for every kernel of reduced2d."""
import numba

#: Scalar helpers, inlined into the loops that call them.
jit_inline = numba.njit(cache=True, fastmath=False, inline="always")
#: Serial kernels.
jit_serial = numba.njit(cache=True, fastmath=False)
#: Kernels with ``prange`` loops. Each rod's result is gathered by one thread in a fixed
#: order, so results do not depend on the number of threads.
jit_parallel = numba.njit(cache=True, fastmath=False, parallel=True)
