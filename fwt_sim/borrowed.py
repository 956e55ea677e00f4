"""Borrowed array views for compiled kernels: the same data without reference counting.

numba increments and decrements the reference count of every array argument of a compiled function that
calls another compiled function (the error-status branch after the call defeats numba's reference-count
pruning), and of every array it allocates; each count change is an atomic (``lock``-prefixed) instruction of
some 20 cycles. In the model's right-hand side that was half of the run time (bench/README.md). The count of a
view without a MemInfo is never touched, so a kernel called on such views runs the same arithmetic (same bits)
without those instructions.

A borrowed view does not keep its array alive, and numba frees an array right after its last use in the code:
borrow only arguments (the caller holds them) or arrays the function allocated AND passes to :func:`hold` after
the last use of their views; never return or store a view.
"""
from __future__ import annotations

import numba
from numba.core import types
from numba.extending import intrinsic

__all__ = ['borrow', 'hold']


@intrinsic
def borrow(typingctx, arr):
    """A view of the array ``arr`` (same data, shape and strides) without a MemInfo."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, sig, args):
        src = context.make_array(arr)(context, builder, args[0])
        dst = context.make_array(arr)(context, builder)
        for name in ('nitems', 'itemsize', 'data', 'shape', 'strides'):
            setattr(dst, name, getattr(src, name))
        dst.meminfo = context.get_constant_null(types.MemInfoPointer(arr.dtype))
        dst.parent = context.get_constant_null(types.pyobject)
        return dst._getvalue()
    return arr(arr), codegen


@numba.njit(cache=True)
def hold(a0, a1=None, a2=None, a3=None, a4=None, a5=None, a6=None, a7=None):
    """Nothing, but a use of its arguments: the arrays stay allocated until this call (see the module docstring)."""
    return None
