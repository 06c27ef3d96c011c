"""Numba kernels of the 2D model. They import nothing from the layers above them.

One physics, two backends:

* the physics, one scalar function per law, written without branches: :mod:`.geometry`
  (closest points of two axes), :mod:`.forces` (Hertz/Coulomb rod contact, the pair entry,
  the wall), and the packing of the coefficients, :mod:`.layout`;
* :mod:`.integrate`, the reference kernels (rods in the caller's order, a plain CSR
  neighbour list from :mod:`.neighbours`): the test oracle, and the forces of placement;
* :mod:`.engine`, the production step (rods in spatially sorted slots, vectorised pair
  pass), bit-identical to the reference.

:mod:`.placement` and :mod:`.overlap` use the same closest-point function. All kernels share
the compiler settings of :mod:`reduced2d.kernels._jit`.
"""
