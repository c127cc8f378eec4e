"""Matrix operations (Xcos's Matrix palette): products, sums, concatenation, transposition,
extraction, triangles, solving, inverse, pseudo-inverse, determinant, exponential.

A matrix signal is a signal of rows x cols values stored column by column, as Xcos stores
it; its shape travels with it through the compile step (``add_output(..., shape=...)``,
``self.shapes``), so a block knows the rows and columns of what it reads. A vector without
a shape is a column.
"""
from __future__ import annotations

import math

import numpy as np

from blocksim.engine.block.helpers import helper
from blocksim.engine.block.api import Block, Param
from blocksim.engine.errors import ParameterError


@helper
def _mat(v, m, n):
    """The column-major data ``v`` as an m x n array (a new array: LAPACK wants C order)."""
    a = np.empty((m, n))
    for j in range(n):
        for i in range(m):
            a[i, j] = v[i + j * m]
    return a


@helper
def _put(a, out):
    m, n = a.shape
    for j in range(n):
        for i in range(m):
            out[i + j * m] = a[i, j]


class MatrixConstant(Block):
    """A constant matrix.

    Equation: y = value (rows x cols, stored column by column).
    Outputs: y (a rows x cols matrix). Parameters: value (a list of rows).
    Xcos: CONST_m with a matrix value.
    """

    type_name = "matrix_constant"
    category = "matrix"
    xcos = "CONST_m"
    parameters = (Param("value", "matrix", doc="the matrix (a list of rows)"),)

    def setup(self, p):
        a = np.asarray(p.value, dtype=float)
        self.add_output("y", shape=a.shape)

    def derived(self, p):
        return {"data": np.asarray(p.value, dtype=float).flatten(order="F")}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = p.data[i]


class _MatBlock(Block):
    def shape_of(self, name):
        return self.shapes.get(name, (self.sizes.get(name, 1), 1))


def _shape(name):
    return lambda s: s.get(name)


class MatMul(_MatBlock):
    """Matrix product: y = u1 u2 (``matrix``), u1 .* u2 (``elementwise``) or u1 times the
    scalar u2 (``scalar``).

    Inputs: u1 (m x n), u2 (n x p; the same shape; 1 x 1). Outputs: y (m x p; u1's shape).
    Parameters: rule.
    Xcos: MATMUL (its rule 1, 2, 3; datatype 1 double).
    """

    type_name = "mat_mul"
    category = "matrix"
    xcos = "MATMUL"
    parameters = (Param("rule", "choice", "matrix", "the product",
                        choices=("matrix", "elementwise", "scalar")),)

    def setup(self, p):
        self.add_input("u1")
        self.add_input("u2")
        self._rule = ("matrix", "elementwise", "scalar").index(p.rule)
        if self._rule == 0:
            shape = lambda s: ((s["u1"][0], s["u2"][1]) if "u1" in s and "u2" in s
                               else None)
        else:
            shape = _shape("u1")
        self.add_output("y", shape=shape)

    def check_sizes(self):
        (m, n), (q, r) = self.shape_of("u1"), self.shape_of("u2")
        if self._rule == 0 and n != q:
            return f"u1 is {m} x {n} and u2 {q} x {r}: the product needs {n} rows in u2"
        if self._rule == 1 and (m, n) != (q, r):
            return f"an elementwise product needs one shape, got {m} x {n} and {q} x {r}"
        if self._rule == 2 and q * r != 1:
            return f"u2 must be a scalar, got {q} x {r}"
        return None

    def derived(self, p):
        (m, n), (_, r) = self.shape_of("u1"), self.shape_of("u2")
        return {"how": self._rule, "m": m, "n": n, "r": r}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if p.how == 0:
            for j in range(p.r):
                for i in range(p.m):
                    acc = 0.0
                    for k in range(p.n):
                        acc += u.u1[i + k * p.m] * u.u2[k + j * p.n]
                    y.y[i + j * p.m] = acc
        elif p.how == 1:
            for i in range(y.y.size):
                y.y[i] = u.u1[i] * u.u2[i]
        else:
            for i in range(y.y.size):
                y.y[i] = u.u1[i] * u.u2[0]


class MatSum(_MatBlock):
    """Sum of a matrix's elements: all of them (1 x 1), of each row (``rows``: m x 1) or of
    each column (``columns``: 1 x n).

    Inputs: u (m x n). Outputs: y. Parameters: along.
    Xcos: MATSUM (0 all, 1 the sum of each column, 2 of each line: mat_sumc.c, mat_suml.c).
    """

    type_name = "mat_sum"
    category = "matrix"
    xcos = "MATSUM"
    parameters = (Param("along", "choice", "all", "what is summed",
                        choices=("all", "rows", "columns")),)

    def setup(self, p):
        self.add_input("u")
        k = ("all", "rows", "columns").index(p.along)
        self._k = k
        self.add_output("y", shape=lambda s: None if "u" not in s else
                        ((1, 1), (s["u"][0], 1), (1, s["u"][1]))[k])

    def derived(self, p):
        m, n = self.shape_of("u")
        return {"k": self._k, "m": m, "n": n}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if p.k == 0:
            acc = 0.0
            for i in range(u.u.size):
                acc += u.u[i]
            y.y[0] = acc
        elif p.k == 1:
            for i in range(p.m):
                acc = 0.0
                for j in range(p.n):
                    acc += u.u[i + j * p.m]
                y.y[i] = acc
        else:
            for j in range(p.n):
                acc = 0.0
                for i in range(p.m):
                    acc += u.u[i + j * p.m]
                y.y[j] = acc


class MatCat(_MatBlock):
    """Concatenation of matrices: one above the other (``vertical``: the same columns) or
    side by side (``horizontal``: the same rows).

    Inputs: u1 ... u<n>. Outputs: y. Parameters: n (>= 1), direction.
    Xcos: MATCATV / MATCATH.
    """

    type_name = "mat_cat"
    category = "matrix"
    xcos = "MATCATV"
    parameters = (
        Param("n", "int", 2, "number of inputs", min=1),
        Param("direction", "choice", "vertical", "how they join",
              choices=("vertical", "horizontal")),
    )

    def setup(self, p):
        names = [f"u{k + 1}" for k in range(p.n)]
        for nm in names:
            self.add_input(nm)
        self._v = p.direction == "vertical"

        def shape(s):
            if not all(nm in s for nm in names):
                return None
            if self._v:
                return (sum(s[nm][0] for nm in names), s[names[0]][1])
            return (s[names[0]][0], sum(s[nm][1] for nm in names))
        self.add_output("y", shape=shape)

    def check_sizes(self):
        sh = [self.shape_of(f"u{k + 1}") for k in range(len(self.inputs))]
        key = 1 if self._v else 0
        if len({s[key] for s in sh}) > 1:
            what = "columns" if self._v else "rows"
            return f"the inputs must have the same {what}, got " + ", ".join(
                f"{a} x {b}" for a, b in sh)
        return None

    def derived(self, p):
        rows = np.array([self.shape_of(f"u{k + 1}")[0] for k in range(len(self.inputs))],
                        dtype=float)
        return {"vertical": self._v, "rows": rows, "cols": self.shape_of("u1")[1]}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if not p.vertical:
            k = 0
            for i in range(len(u)):
                src = u[i]
                for j in range(src.size):
                    y.y[k] = src[j]
                    k += 1
            return
        total = 0
        for i in range(len(u)):
            total += int(p.rows[i])       # (a parameter array holds doubles)
        off = 0
        for i in range(len(u)):
            src = u[i]
            mi = int(p.rows[i])
            for c in range(p.cols):
                for r in range(mi):
                    y.y[off + r + c * total] = src[r + c * mi]
            off += mi


class MatTranspose(_MatBlock):
    """Transpose: y = u' (n x m for an m x n input).

    Inputs: u. Outputs: y. Xcos: MATTRAN (datatype 1: both rules transpose).
    """

    type_name = "mat_transpose"
    category = "matrix"
    xcos = "MATTRAN"

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", shape=lambda s: None if "u" not in s else (s["u"][1], s["u"][0]))

    def derived(self, p):
        m, n = self.shape_of("u")
        return {"m": m, "n": n}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(p.m):
            for j in range(p.n):
                y.y[j + i * p.n] = u.u[i + j * p.m]


class MatExtract(_MatBlock):
    """Extract rows and columns: y = u(rows, columns) (indices from 1, in the order
    given).

    Inputs: u (m x n). Outputs: y (len(rows) x len(columns)).
    Parameters: rows, columns.
    Xcos: EXTRACT (datatype 1).
    """

    type_name = "mat_extract"
    category = "matrix"
    xcos = "EXTRACT"
    parameters = (
        Param("rows", "vector", 1, "the rows, from 1"),
        Param("columns", "vector", 1, "the columns, from 1"),
    )

    def setup(self, p):
        r = np.asarray(p.rows, dtype=float).reshape(-1)
        c = np.asarray(p.columns, dtype=float).reshape(-1)
        if np.any(r < 1) or np.any(c < 1) or np.any(r % 1) or np.any(c % 1):
            raise ParameterError("rows", "rows and columns are indices from 1")
        self._rc = (r.astype(np.int64) - 1, c.astype(np.int64) - 1)
        self.add_input("u")
        self.add_output("y", shape=(r.size, c.size))

    def check_sizes(self):
        m, n = self.shape_of("u")
        r, c = self._rc
        if r.max() >= m or c.max() >= n:
            return f"rows {list(r + 1)} and columns {list(c + 1)} do not fit a {m} x {n} input"
        return None

    def derived(self, p):
        return {"ri": self._rc[0].astype(float), "ci": self._rc[1].astype(float),
                "m": self.shape_of("u")[0]}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        nr = p.ri.size
        for b in range(p.ci.size):
            for a in range(nr):
                y.y[a + b * nr] = u.u[int(p.ri[a]) + int(p.ci[b]) * p.m]


class MatCumSum(_MatBlock):
    """Cumulative sum: down each column (``rows``), along each row (``columns``) or over
    all the elements in their order (``all``).

    Inputs: u (m x n). Outputs: y (m x n). Parameters: along.
    Xcos: CUMSUM (0 the first non-singleton dimension: a vector's elements, a matrix's
    columns; 1 rows; 2 columns: cumsum_m.c, cumsum_r.c, cumsum_c.c).
    """

    type_name = "mat_cumsum"
    category = "matrix"
    xcos = "CUMSUM"
    parameters = (Param("along", "choice", "all", "the direction",
                        choices=("all", "rows", "columns")),)

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", shape=_shape("u"))
        self._k = ("all", "rows", "columns").index(p.along)

    def derived(self, p):
        m, n = self.shape_of("u")
        return {"k": self._k, "m": m, "n": n}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        m, n = p.m, p.n
        if p.k == 0:
            acc = 0.0
            for i in range(u.u.size):
                acc += u.u[i]
                y.y[i] = acc
        elif p.k == 1:
            for j in range(n):
                y.y[j * m] = u.u[j * m]
                for i in range(1, m):
                    y.y[i + j * m] = u.u[i + j * m] + y.y[i - 1 + j * m]
        else:
            for i in range(m):
                y.y[i] = u.u[i]
            for j in range(1, n):
                for i in range(m):
                    y.y[i + j * m] = u.u[i + j * m] + y.y[i + (j - 1) * m]


class MatTriangle(_MatBlock):
    """Lower or upper triangle, or the diagonal, of a matrix (the rest set to 0).

    Inputs: u (m x n). Outputs: y (m x n). Parameters: part.
    Xcos: EXTTRI (1 lower, 2 upper, 3 diagonal).
    """

    type_name = "mat_triangle"
    category = "matrix"
    xcos = "EXTTRI"
    parameters = (Param("part", "choice", "lower", "what is kept",
                        choices=("lower", "upper", "diagonal")),)

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", shape=_shape("u"))
        self._k = ("lower", "upper", "diagonal").index(p.part)

    def derived(self, p):
        m, n = self.shape_of("u")
        return {"k": self._k, "m": m, "n": n}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for j in range(p.n):
            for i in range(p.m):
                keep = (i >= j) if p.k == 0 else ((i <= j) if p.k == 1 else i == j)
                y.y[i + j * p.m] = u.u[i + j * p.m] if keep else 0.0


class MatSolve(_MatBlock):
    """Left division: y = A \\ B (the solution of A y = B; least squares when A is not
    square).

    Inputs: A (m x n), B (m x p). Outputs: y (n x p).
    Xcos: MATBKSL (LAPACK's LU for a square A, a least-squares solution otherwise, a
    singular A included; blocksim uses numpy's solve and lstsq: the same solution to
    rounding for a full-rank A, the minimum-norm one for a singular A, where Xcos's dgelsy
    gives a basic solution).
    """

    interpreted_only = ("calls LAPACK, whose results are allocated, and the compiled "
                        "engine's code allocates nothing")

    type_name = "mat_solve"
    category = "matrix"
    xcos = "MATBKSL"

    def setup(self, p):
        self.add_input("A")
        self.add_input("B")
        self.add_output("y", shape=lambda s: (s["A"][1], s["B"][1])
                        if "A" in s and "B" in s else None)

    def check_sizes(self):
        if self.shape_of("A")[0] != self.shape_of("B")[0]:
            return f"A and B must have the same rows, got {self.shape_of('A')} and " \
                   f"{self.shape_of('B')}"
        return None

    def derived(self, p):
        (m, n), (_, q) = self.shape_of("A"), self.shape_of("B")
        return {"m": m, "n": n, "q": q}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        a = _mat(u.A, p.m, p.n)
        b = _mat(u.B, p.m, p.q)
        if p.m == p.n and np.linalg.matrix_rank(a) == p.n:
            r = np.linalg.solve(a, b)
        else:                       # (not square, or singular: Xcos's least squares too)
            r = np.linalg.lstsq(a, b)[0]
        _put(r, y.y)


class MatDivide(_MatBlock):
    """Right division: y = A / B (the solution of y B = A; least squares when B is not
    square).

    Inputs: A (m x n), B (p x n). Outputs: y (m x p).
    Xcos: MATDIV (its first input is A, its second B, as A / B in Scilab).
    """

    interpreted_only = ("calls LAPACK, whose results are allocated, and the compiled "
                        "engine's code allocates nothing")

    type_name = "mat_divide"
    category = "matrix"
    xcos = "MATDIV"

    def setup(self, p):
        self.add_input("A")
        self.add_input("B")
        self.add_output("y", shape=lambda s: (s["A"][0], s["B"][0])
                        if "A" in s and "B" in s else None)

    def check_sizes(self):
        if self.shape_of("A")[1] != self.shape_of("B")[1]:
            return f"A and B must have the same columns, got {self.shape_of('A')} and " \
                   f"{self.shape_of('B')}"
        return None

    def derived(self, p):
        (m, n), (q, _) = self.shape_of("A"), self.shape_of("B")
        return {"m": m, "n": n, "q": q}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        a = _mat(u.A, p.m, p.n)
        b = _mat(u.B, p.q, p.n)
        if p.q == p.n and np.linalg.matrix_rank(b) == p.n:
            r = np.linalg.solve(b.T.copy(), a.T.copy()).T.copy()
        else:
            r = np.linalg.lstsq(b.T.copy(), a.T.copy())[0].T.copy()
        _put(r, y.y)


class MatFunction(_MatBlock):
    """A function of a square matrix: its inverse, determinant or exponential; or of any
    matrix: its pseudo-inverse; or of a vector: the diagonal matrix of it.

    Inputs: u (n x n; m x n for the pseudo-inverse; n elements for diag). Outputs: y (n x n;
    1 x 1 for det; n x m for pinv).
    Parameters: function (inv, det, expm, pinv, diag).
    Xcos: MATINV, MATDET, MATEXPM, MATPINV, MATDIAG (LAPACK's LU, its SVD and Scilab's
    Pade approximant with scaling; blocksim takes numpy's inverse, determinant and SVD
    pseudo-inverse and a degree-13 Pade approximant with scaling and squaring, Higham's:
    the same values to rounding).
    """

    interpreted_only = ("calls LAPACK, whose results are allocated, and the compiled "
                        "engine's code allocates nothing")

    type_name = "mat_function"
    category = "matrix"
    xcos = "MATINV"
    parameters = (Param("function", "choice", "inv", "the function",
                        choices=("inv", "det", "expm", "pinv", "diag")),)

    def setup(self, p):
        self.add_input("u")
        f = p.function
        self._f = ("inv", "det", "expm", "pinv", "diag").index(f)

        def shape(s):
            if "u" not in s:
                return None
            m, n = s["u"]
            return {"det": (1, 1), "pinv": (n, m), "diag": (m * n, m * n)}.get(f, (m, n))
        self.add_output("y", shape=shape)

    def check_sizes(self):
        m, n = self.shape_of("u")
        if self._f in (0, 1, 2) and m != n:
            return f"the matrix must be square, got {m} x {n}"
        return None

    def derived(self, p):
        m, n = self.shape_of("u")
        return {"f": self._f, "m": m, "n": n}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        if p.f == 4:
            k = u.u.size
            for i in range(k * k):
                y.y[i] = 0.0
            for i in range(k):
                y.y[i + i * k] = u.u[i]
            return
        a = _mat(u.u, p.m, p.n)
        if p.f == 0:
            _put(np.linalg.inv(a), y.y)
        elif p.f == 1:
            y.y[0] = np.linalg.det(a)
        elif p.f == 2:
            _put(_expm(a), y.y)
        else:
            _put(np.linalg.pinv(a), y.y)


_PADE13 = np.array([64764752532480000., 32382376266240000., 7771770303897600.,
                    1187353796428800., 129060195264000., 10559470521600., 670442572800.,
                    33522128640., 1323241920., 40840800., 960960., 16380., 182., 1.])


@helper
def _expm(a):
    """exp(a) by Higham's (2005) scaling and squaring with the degree-13 Pade approximant."""
    n = a.shape[0]
    nrm = 0.0
    for j in range(n):
        s = 0.0
        for i in range(n):
            s += abs(a[i, j])
        nrm = max(nrm, s)
    sq = 0
    if nrm > 5.371920351148152:
        sq = int(math.ceil(math.log2(nrm / 5.371920351148152)))
    a = np.ascontiguousarray(a / (2.0 ** sq))
    b = _PADE13
    ident = np.eye(n)
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a4 @ a2
    uu = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4
              + b[3] * a2 + b[1] * ident)
    vv = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 \
        + b[0] * ident
    r = np.ascontiguousarray(np.linalg.solve(vv - uu, vv + uu))
    for _ in range(sq):
        r = r @ r
    return r


class MatReshape(_MatBlock):
    """Reshape: the same values (in their column-by-column order) as a rows x cols matrix.

    Inputs: u (rows x cols elements). Outputs: y (rows x cols).
    Parameters: rows, cols.
    Xcos: MATRESH (its "Output size desired"; datatype 1).
    """

    type_name = "mat_reshape"
    category = "matrix"
    xcos = "MATRESH"
    parameters = (
        Param("rows", "int", doc="rows of the output", min=1),
        Param("cols", "int", 1, "columns of the output", min=1),
    )

    def setup(self, p):
        self.add_input("u", size=p.rows * p.cols)
        self.add_output("y", shape=(p.rows, p.cols))

    @staticmethod
    def outputs(t, x, z, u, p, y):
        for i in range(y.y.size):
            y.y[i] = u.u[i]


class VectorExtremum(Block):
    """The smallest or largest element of a vector.

    Equation: y = min_i u_i (``min``) or max_i u_i (``max``).
    Inputs: u. Outputs: y (size 1). Parameters: which.
    Xcos: MIN_f / MAX_f (minblk.f, maxblk.f: the extremum of the input's elements).
    """

    type_name = "vector_extremum"
    category = "matrix"
    xcos = "MIN_f"
    parameters = (Param("which", "choice", "min", "min or max", choices=("min", "max")),)

    def setup(self, p):
        self.add_input("u")
        self.add_output("y", size=1)
        self._max = p.which == "max"

    def derived(self, p):
        return {"largest": self._max}

    @staticmethod
    def outputs(t, x, z, u, p, y):
        w = u.u[0]
        for i in range(1, u.u.size):
            if p.largest:
                w = max(w, u.u[i])
            else:
                w = min(w, u.u[i])
        y.y[0] = w
