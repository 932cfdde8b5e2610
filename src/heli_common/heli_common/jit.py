"""Compilation of the simulation's hot scalar arithmetic (numba, nopython mode), with
Python's floating-point semantics, so that a compiled function computes what its source
interpreted computes, bit for bit: no fast-math (no reassociation, no fused multiply-adds
or reciprocal approximations), libm's sin and cos, the IEEE square root, and a division
by zero raises ZeroDivisionError (``error_model='python'``). Each function is compiled at
import for the one signature its callers use (they hand it tuples of floats) and cached
beside its source, so only the first process after a change pays the compilation. The interpreted
source stays reachable as ``f.py_func`` (the tests compare the two).

Not for code that calls numpy's matrix products: those go through BLAS, whose kernels
may fuse and reorder, so the same products written out here would not be bit-identical.
"""
from __future__ import annotations

from numba import njit, types

F64 = types.float64
BOOL = types.boolean


def floats(n: int):
    """The numba type of a tuple of n floats."""
    return types.UniTuple(F64, n)


def as_floats(v) -> tuple[float, ...]:
    """A sequence as the tuple of floats the compiled functions take (one specialisation:
    ints, numpy scalars and arrays all become floats)."""
    return tuple(map(float, v))


def compiled(signature):
    """Decorator: compile for `signature` (a numba signature) with Python's semantics."""
    return njit(signature, cache=True, error_model='python', fastmath=False)


__all__ = ['BOOL', 'F64', 'as_floats', 'compiled', 'floats']
