"""Compiled kernels. Every ``@njit`` function of granchain lives in this package.

Kernels take arrays and scalars (and small NamedTuple descriptors that select a
specialisation at compile time); they do no I/O and allocate nothing in their loops.
Each kernel has a plain-numpy twin in :mod:`granchain.reference`, used as its test oracle.
"""
