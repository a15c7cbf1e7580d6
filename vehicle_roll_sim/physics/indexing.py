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
    if not (isinstance(array, types.Array) and array.ndim == 1 and array.layout == "C"
            and isinstance(index, types.Integer)):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        source = context.make_array(signature.args[0])(context, builder, args[0])
        pointer = cgutils.gep_inbounds(builder, source.data, args[1])
        return context.unpack_value(builder, signature.args[0].dtype, pointer)

    return array.dtype(array, index), codegen


#: ``at(a, i)``: ``a[i]`` of a C-contiguous 1-D array for an index ``0 <= i < len(a)``
#: (unchecked: the caller's offsets guarantee it).
at: Any = intrinsic(_at_typer)
