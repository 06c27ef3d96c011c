"""Numba kernels of the 2D model. They import nothing from the layers above them.

All kernels share the compiler settings of :mod:`reduced2d.kernels._jit`.
"""
