"""Numerical Jacobians: central differences extrapolated by Richardson (Ridders' method).

For each column, the central difference ``(F(v + h e_i) - F(v - h e_i)) / 2h`` is taken at
the steps ``h0, h0/1.4, h0/1.4², ...`` and the differences are extrapolated to ``h -> 0`` in a
Neville tableau (each column of it removes the next even power of ``h`` from the error). Per
entry the estimate with the smallest error estimate is kept, with that estimate (the larger
of its distances to its two parents in the tableau, and at least the rounding of one
difference, 2 eps (|f| / h + |J|)); a column stops when the tableau's
diagonal has moved away from its best by more than twice its error (rounding has taken
over). For a smooth function this reaches about 1e-12 relative error where a plain central
difference reaches 1e-10 at best (Numerical Recipes, 3rd ed., section 5.7, ``dfridr``).

Why not complex step: the blocks compute into float64 views of the run's signal vector, which
cannot carry an imaginary part. Why not ``scipy.differentiate.jacobian``: it needs scipy 1.15
(blocksim supports 1.10) and calls the function on batches of points, where a block is
evaluated at one point at a time through the engine's own pass.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

#: the step's shrinking factor and the tableau's size (Numerical Recipes' values)
CON, NTAB, SAFE = 1.4, 10, 2.0
EPS = np.finfo(float).eps


def jacobian(F: Callable[[np.ndarray], np.ndarray], v0: np.ndarray,
             h0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(J, err)``: the Jacobian of ``F`` at ``v0`` (``J[i, j] = dF_i/dv_j``) and the
    estimated absolute error of each entry. ``h0``: the first step per variable (default
    ``0.1 max(|v0|, 1)``: large, the tableau shrinks it)."""
    v0 = np.asarray(v0, dtype=float)
    f0 = np.asarray(F(v0.copy()), dtype=float)
    m, n = f0.size, v0.size
    if h0 is None:
        h0 = 0.1 * np.maximum(np.abs(v0), 1.0)
    J = np.zeros((m, n))
    E = np.zeros((m, n))
    con2 = CON * CON
    for i in range(n):
        def central(h):
            vp, vm = v0.copy(), v0.copy()
            vp[i] += h
            vm[i] -= h
            return (np.asarray(F(vp), dtype=float) - np.asarray(F(vm), dtype=float)) / \
                (vp[i] - vm[i])

        h = float(h0[i])
        a = np.zeros((NTAB, NTAB, m))
        a[0, 0] = central(h)
        best = a[0, 0].copy()
        err = np.full(m, np.inf)
        hbest = np.full(m, h)
        with np.errstate(invalid="ignore", over="ignore"):
            for k in range(1, NTAB):
                h /= CON
                a[0, k] = central(h)
                fac = con2
                for j in range(1, k + 1):
                    a[j, k] = (a[j - 1, k] * fac - a[j - 1, k - 1]) / (fac - 1.0)
                    fac *= con2
                    errt = np.maximum(np.abs(a[j, k] - a[j - 1, k]),
                                      np.abs(a[j, k] - a[j - 1, k - 1]))
                    better = np.isfinite(errt) & (errt <= err)
                    best[better] = a[j, k][better]
                    err[better] = errt[better]
                    hbest[better] = h
                if np.all(np.abs(a[k, k] - a[k - 1, k - 1]) >= SAFE * err):
                    break
        J[:, i] = best
        # the tableau cannot see the rounding of f itself (a linear f gives equal entries,
        # distance 0): at least the rounding of a difference over the step that was kept
        E[:, i] = np.maximum(err, 2 * EPS * (np.abs(f0) / hbest + np.abs(best)))
    return J, E
