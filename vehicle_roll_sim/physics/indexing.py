"""Table reads for the compiled kernel without numba's negative-index handling.

``a[i]`` with a signed index compiles to a test for ``i < 0`` and a wrap to ``i + len(a)``
before every load (three instructions on the load's address, in series with it). The table
lookups (tyre carpets, suspension curves) read dozens of entries per step at offsets that are
>= 0 by construction, so :func:`at` reads them directly.
"""

from __future__ import annotations

from typing import Any

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _at_typer(typingctx: Any, array: Any, index: Any) -> Any:
    if not (isinstance(array, types.Array) and array.ndim == 1
            and isinstance(index, types.Integer)):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        kind = signature.args[0]
        source = context.make_array(kind)(context, builder, args[0])
        index = context.cast(builder, args[1], signature.args[1], types.intp)
        # numba's own element address (strides of a non-contiguous array included), only
        # without the wrap of a negative index and without a bounds check
        pointer = cgutils.get_item_pointer2(context, builder, source.data,
                                            cgutils.unpack_tuple(builder, source.shape),
                                            cgutils.unpack_tuple(builder, source.strides),
                                            kind.layout, [index], wraparound=False,
                                            boundscheck=False)
        return context.unpack_value(builder, kind.dtype, pointer)

    return array.dtype(array, index), codegen


#: ``at(a, i)``: ``a[i]`` of a 1-D array for an index ``0 <= i < len(a)`` (unchecked: the
#: caller's offsets guarantee it).
at: Any = intrinsic(_at_typer)
