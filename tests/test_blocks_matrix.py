"""Matrix blocks (blocks/matrix.py) and the shapes the compile step carries for them
(engine/compile/model.py): a diagram of them against numpy, interpreted and compiled."""
import numpy as np
import pytest

import blocksim
from blocksim.engine.diagram.reader import loads
from blocksim.engine.errors import DiagramError

DIAGRAM = """
blocksim: 1
blocks:
  A: {type: matrix_constant, value: [[1, 2, 0], [3, 4, 1]]}
  B: {type: matrix_constant, value: [[5, 6], [7, 8], [1, -1]]}
  S: {type: matrix_constant, value: [[2, 1], [1, 3]]}
  t: {type: time}
  AB: {type: mat_mul}
  AT: {type: mat_transpose}
  AtS: {type: mat_mul, rule: scalar}
  V: {type: mat_cat, n: 2}
  H: {type: mat_cat, n: 2, direction: horizontal}
  rs: {type: mat_sum, along: rows}
  cs: {type: mat_sum, along: columns}
  ex: {type: mat_extract, rows: [2, 1], columns: [3, 1]}
  cu: {type: mat_cumsum, along: columns}
  lo: {type: mat_triangle, part: upper}
  sv: {type: mat_solve}
  dv: {type: mat_divide}
  inv: {type: mat_function, function: inv}
  det: {type: mat_function, function: det}
  ex2: {type: mat_function, function: expm}
  pi: {type: mat_function, function: pinv}
  dg: {type: mat_function, function: diag}
  rsh: {type: mat_reshape, rows: 3, cols: 2}
links:
  - A.y -> AB.u1, AT.u, AtS.u1, V.u1, V.u2, rs.u, cs.u, ex.u, cu.u, lo.u, pi.u, rsh.u
  - B.y -> AB.u2
  - t.y -> AtS.u2
  - AB.y -> H.u1, sv.A, dv.B, dg.u
  - S.y -> H.u2, sv.B, dv.A, inv.u, det.u, ex2.u
solver: {final_time: 1, method: RK4, step: 0.5}
record:
  every: 0.5
  signals: {AB: AB.y, AtS: AtS.y, V: V.y, H: H.y, rs: rs.y, cs: cs.y, ex: ex.y, cu: cu.y,
            lo: lo.y, sv: sv.y, dv: dv.y, inv: inv.y, det: det.y, ex2: ex2.y, pi: pi.y,
            dg: dg.y, rsh: rsh.y}
"""


def _col(a):
    return np.asarray(a, dtype=float).flatten(order="F")


def _check(r, skip=()):
    A = np.array([[1, 2, 0], [3, 4, 1.0]])
    B = np.array([[5, 6], [7, 8], [1, -1.0]])
    S = np.array([[2, 1], [1, 3.0]])
    AB = A @ B
    w, Q = np.linalg.eigh(S)            # S is symmetric: its exponential from its eigenbasis
    expS = Q @ np.diag(np.exp(w)) @ Q.T
    t = r.t[-1]
    exp = {"AB": AB, "AtS": A * t, "V": np.vstack([A, A]), "H": np.hstack([AB, S]),
           "rs": A.sum(axis=1), "cs": A.sum(axis=0), "ex": A[np.ix_([1, 0], [2, 0])],
           "cu": np.cumsum(A, axis=1), "lo": np.triu(A), "sv": np.linalg.solve(AB, S),
           "dv": S @ np.linalg.inv(AB), "inv": np.linalg.inv(S), "det": [np.linalg.det(S)],
           "ex2": expS, "pi": np.linalg.pinv(A), "dg": np.diag(_col(AB)),
           "rsh": _col(A)}
    for k, v in exp.items():
        if k in skip:
            continue
        got = np.ravel(np.asarray(r[k])[-1])
        assert np.allclose(got, _col(v), rtol=1e-13, atol=1e-13), (k, got, _col(v))


def test_matrix_blocks_compute_what_numpy_does():
    _check(blocksim.run(loads(DIAGRAM, "matrix.yaml"), engine="interpreted"))


#: the blocks that call LAPACK (Block.interpreted_only), and the diagram without them
LAPACK = ("sv", "dv", "inv", "det", "ex2", "pi", "dg")


def _without_lapack(text):
    import yaml
    d = yaml.safe_load(text)
    d["blocks"] = {k: v for k, v in d["blocks"].items() if k not in LAPACK}
    links = []
    for link in d["links"]:
        src, dsts = (s.strip() for s in link.split("->"))
        keep = [x.strip() for x in dsts.split(",") if x.strip().split(".")[0] not in LAPACK]
        if keep:
            links.append(f"{src} -> {', '.join(keep)}")
    d["links"] = links
    d["record"]["signals"] = {k: v for k, v in d["record"]["signals"].items()
                              if k not in LAPACK}
    return yaml.safe_dump(d)


@pytest.mark.slow
def test_matrix_blocks_compiled():
    r = blocksim.run(loads(_without_lapack(DIAGRAM), "matrix.yaml"), engine="compiled")
    assert r.solver["engine"] == "compiled"
    _check(r, skip=LAPACK)


def test_the_lapack_blocks_run_interpreted_only_and_compiled_says_which():
    with pytest.raises(DiagramError, match=r"block 'sv' \(mat_solve\) runs interpreted only"):
        blocksim.run(loads(DIAGRAM, "matrix.yaml"), engine="compiled")


def test_a_shape_mismatch_is_a_compile_error_naming_the_block():
    text = DIAGRAM.replace("V.u1, V.u2, rs.u", "V.u1, rs.u").replace(
        "  - B.y -> AB.u2\n", "  - B.y -> AB.u2, V.u2\n")
    with pytest.raises(DiagramError, match="'V'.*same columns, got 2 x 3, 3 x 2"):
        blocksim.compile(loads(text, "matrix.yaml"))
