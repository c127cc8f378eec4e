"""Array views without reference counting, for the generated glue and the loop (numba intrinsics)."""
# ---- views without reference counting (for the generated glue) ----------------------------
from numba import types as _types  # noqa: E402
from numba.extending import intrinsic as _intrinsic  # noqa: E402


def _data(context, builder, typ, value):
    """The data pointer of an array, or the pointer itself (the glue's arguments)."""
    from numba.np.arrayobj import make_array
    if isinstance(typ, _types.CPointer):
        return value
    return make_array(typ)(context, builder, value).data


@_intrinsic
def view(typingctx, arr, start, stop):
    """``arr[start:stop]`` of a 1-D float64 array (or of the data behind a pointer, the glue's
    arguments: :func:`ptr`), without a reference to the parent (no atomic reference counting
    per call) and without bounds clipping: only for the generated glue, whose bounds are
    checked when it is written and whose arrays outlive the call."""
    from numba.np.arrayobj import make_array, populate_array
    ret = _types.Array(_types.float64, 1, "C")
    sig = ret(arr, start, stop)

    def codegen(context, builder, signature, args):
        data = _data(context, builder, signature.args[0], args[0])
        out = make_array(ret)(context, builder)
        lo = context.cast(builder, args[1], signature.args[1], _types.intp)
        hi = context.cast(builder, args[2], signature.args[2], _types.intp)
        itemsize = context.get_constant(_types.intp, 8)
        populate_array(out, data=builder.gep(data, [lo]), shape=[builder.sub(hi, lo)],
                       strides=[itemsize], itemsize=itemsize, meminfo=None)
        return out._getvalue()
    return sig, codegen


@_intrinsic
def ptr(typingctx, arr):
    """The data pointer of a C-contiguous array, as numba's ``CPointer`` of its type: how the
    loop passes the state, signal, parameter and derivative vectors to the generated glue
    (one word instead of an array's seven: measured, a call through a function pointer with
    the glue's arrays took 13 ns, with pointers 9 ns; the glue indexes them (``P[3]``) and
    takes views (:func:`view`)). In the plain-Python run, the array itself."""
    if not isinstance(arr, _types.Array):
        return None
    ret = _types.CPointer(arr.dtype)
    sig = ret(arr)

    def codegen(context, builder, signature, args):
        return _data(context, builder, signature.args[0], args[0])
    return sig, codegen


@_intrinsic
def row(typingctx, arr, i):
    """Row ``i`` of a C-contiguous 2-D float64 array as a 1-D view without reference
    counting (the solver's stage vectors, passed to the generated derivatives)."""
    from numba.core import cgutils
    from numba.np.arrayobj import make_array, populate_array
    ret = _types.Array(_types.float64, 1, "C")
    sig = ret(arr, i)

    def codegen(context, builder, signature, args):
        a = make_array(signature.args[0])(context, builder, args[0])
        out = make_array(ret)(context, builder)
        shape = cgutils.unpack_tuple(builder, a.shape, 2)
        k = context.cast(builder, args[1], signature.args[1], _types.intp)
        itemsize = context.get_constant(_types.intp, 8)
        populate_array(out, data=builder.gep(a.data, [builder.mul(k, shape[1])]),
                       shape=[shape[1]], strides=[itemsize], itemsize=itemsize, meminfo=None)
        return out._getvalue()
    return sig, codegen


@_intrinsic
def strip(typingctx, arr):
    """``arr`` itself (same data, shape and strides) without its reference to the memory's
    owner: numba's reference counting skips it (no atomic operation when it is passed to a
    call or put in a tuple). Only for arrays that the caller keeps alive for as long as the
    view is used (engine/cloop.py: every array of the loop belongs to its Python caller)."""
    from numba.np.arrayobj import make_array, populate_array
    if not isinstance(arr, _types.Array):
        return None
    sig = arr(arr)

    def codegen(context, builder, signature, args):
        a = make_array(arr)(context, builder, args[0])
        out = make_array(arr)(context, builder)
        populate_array(out, data=a.data, shape=a.shape, strides=a.strides,
                       itemsize=a.itemsize, meminfo=None)
        return out._getvalue()
    return sig, codegen


@_intrinsic
def view2(typingctx, arr, start, rows, cols):
    """``arr[start:start + rows*cols].reshape(rows, cols)`` of a 1-D float64 array (or of the
    data behind a pointer), C order, without a reference to the parent (a block's matrix
    parameter in the glue)."""
    from numba.np.arrayobj import make_array, populate_array
    ret = _types.Array(_types.float64, 2, "C")
    sig = ret(arr, start, rows, cols)

    def codegen(context, builder, signature, args):
        data = _data(context, builder, signature.args[0], args[0])
        out = make_array(ret)(context, builder)
        lo = context.cast(builder, args[1], signature.args[1], _types.intp)
        r = context.cast(builder, args[2], signature.args[2], _types.intp)
        c = context.cast(builder, args[3], signature.args[3], _types.intp)
        itemsize = context.get_constant(_types.intp, 8)
        populate_array(out, data=builder.gep(data, [lo]), shape=[r, c],
                       strides=[builder.mul(c, itemsize), itemsize], itemsize=itemsize,
                       meminfo=None)
        return out._getvalue()
    return sig, codegen
