"""The signature of the table glue's adapters (engine/native/table.py): numba types only, so
that compiling an adapter imports neither the loop nor the table glue (importing either
loads their machine code through numba: 1.6 s of a first run whose loop and table glue come
from their ahead-of-time libraries, and whose missing kinds of call numba compiles)."""
from numba import types

#: an adapter: (t, x, z, sig, P, Hd, its offsets, M, dx or g, dirs), as the table glue calls
#: it (engine/run/loop.py's argument types: a float, the vectors as pointers, the histories'
#: descriptor, the crossings)
ADAPT = types.void(types.float64, types.CPointer(types.float64),
                   types.CPointer(types.float64), types.CPointer(types.float64),
                   types.CPointer(types.float64), types.UniTuple(types.intp, 10),
                   types.CPointer(types.int64), types.int64, types.CPointer(types.float64),
                   types.int64[::1])
