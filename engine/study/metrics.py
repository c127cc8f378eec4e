"""Metrics: one number per run, from an expression over the run's recorded signals.

A metric is an expression of :mod:`engine.expr` (never Python) in the recorded signal names,
``t`` (the recorded times) and the diagram's context entries (numbers), with these functions
added (a vector signal gives one value per element):

============================  ==============================================================
``max(x)``, ``min(x)``         the largest / smallest sample (with two arguments,
                               ``max(a, b)`` is still the elementwise maximum)
``mean(x)``, ``rms(x)``,       mean, root mean square, standard deviation of the samples
``std(x)``                     (with ``record: every:`` that is the time average)
``integral(x)``                trapezoidal integral over ``t``
``final(x)``, ``initial(x)``   the last / first sample
``at(T, x)``                   the value at time ``T`` (linear interpolation)
``argmax(x)``, ``argmin(x)``   the time of the largest / smallest sample
``norm(v)``                    Euclidean norm of a vector signal, per sample (``v[i]`` is
                               its element ``i``, over time)
``after(T, x)``,               ``x`` restricted to ``t >= T``, ``t <= T``, ``a <= t <= b``:
``before(T, x)``,              the other samples become NaN, and every reduction above
``between(a, b, x)``           skips NaN samples
``overshoot(y[, yf, yi])``,    step-response characteristics as MATLAB's ``stepinfo`` defines
``undershoot(y[, yf, yi])``,   them, relative to ``yi`` (the value before the step, default
``rise_time(y[, yf, yi,        0) and ``yf`` (the steady-state value, default the last
lo, hi])``,                    sample): overshoot and undershoot in percent of
``settling_time(y[, yf, yi,    ``|yf - yi|``, the rise time from ``lo`` to ``hi`` of the way
threshold])``                  (default 0.1, 0.9), the settling time until ``|y - yf|``
                               stays within ``threshold |yf - yi|`` (default 0.02), from the
                               first sample (a step at T: ``after(T, y)``); crossings are
                               interpolated linearly between samples
``steady_state_error(y, r)``   ``final(r) - final(y)``
============================  ==============================================================

so the paper's tracking error after 5 s is ``max(after(5, abs(qM - qS)))``
(equivalently ``max(abs(qM - qS) * (t >= 5))`` for a non-negative signal).
A metric must reduce to one number; this is checked before the study runs, on a few dummy
samples, together with the names it uses.
"""
from __future__ import annotations

import warnings
from typing import Any, Callable, Mapping

import numpy as np

from blocksim.engine.errors import BlocksimError, ExpressionError
from blocksim.engine.diagram.expr import FUNCTIONS, compile_expression
from blocksim.engine.study.design import StudyError


class MetricError(BlocksimError):
    """A metric that cannot be evaluated on a run's signals."""


def _arr(x):
    return np.asarray(x, dtype=float)


def _along(x, t):
    """``x`` as an array with time on the last axis (a constant is broadcast)."""
    x = _arr(x)
    if x.ndim == 0 or x.shape[-1] != t.shape[0]:      # a constant (number or vector)
        x = np.broadcast_to(x[..., None], x.shape + t.shape)
    return x


def functions_for(t: np.ndarray) -> dict[str, tuple[Callable, int, int]]:
    """The expression functions of a metric over recorded times ``t``. Arrays have time on
    their last axis: a signal is ``(n,)``, a vector signal of size k ``(k, n)``."""
    t = _arr(t)
    n = t.shape[0]

    def restrict(mask_fn):
        def f(*args):
            *bounds, x = args
            return np.where(mask_fn(*[float(b) for b in bounds]), _along(x, t), np.nan)
        return f

    def reduce(fn_nan):
        def f(x):
            x = _along(x, t)
            if n == 0:
                return np.full(x.shape[:-1], np.nan) if x.ndim > 1 else np.nan
            with warnings.catch_warnings():          # an all-NaN window gives NaN, quietly
                warnings.simplefilter("ignore", RuntimeWarning)
                return fn_nan(x, axis=-1)
        return f

    def mx(a, b=None):
        return reduce(np.nanmax)(a) if b is None else np.maximum(a, b)

    def mn(a, b=None):
        return reduce(np.nanmin)(a) if b is None else np.minimum(a, b)

    def rms(x):
        return np.sqrt(reduce(np.nanmean)(np.square(_along(x, t))))

    def pick(last: bool):
        def f(x):
            x = _along(x, t)
            ok = ~np.isnan(x.reshape(-1, n)).all(axis=0) if n else np.zeros(0, bool)
            idx = np.flatnonzero(ok)
            if idx.size == 0:
                return np.full(x.shape[:-1], np.nan) if x.ndim > 1 else np.nan
            return x[..., idx[-1] if last else idx[0]]
        return f

    def integral(x):
        x = _along(x, t)
        seg = 0.5 * (x[..., 1:] + x[..., :-1]) * np.diff(t)
        return np.nansum(seg, axis=-1)

    def at(T, x):
        x = _along(x, t)
        flat = x.reshape(-1, n)
        return np.array([np.interp(float(T), t, row) for row in flat]).reshape(x.shape[:-1])

    def argt(fn):
        def f(x):
            x = _along(x, t)
            if x.ndim > 1:
                raise ValueError("argmax/argmin take one signal (index a vector: v[0])")
            if n == 0 or np.all(np.isnan(x)):
                return np.nan
            return t[fn(x)]
        return f

    def norm(x):
        x = _arr(x)
        return np.sqrt(np.sum(np.square(x), axis=0)) if x.ndim > 1 else np.abs(x)

    def scalar_signal(y, what):
        y = _along(y, t)
        if y.ndim > 1:
            raise ValueError(f"{what} takes one signal (index a vector: v[0])")
        return y

    def step_args(name, y, yf=None, yi=None):
        """The samples kept (not NaN), their times from the first, and (y - yi) / (yf - yi)."""
        y = scalar_signal(y, name)
        ok = ~np.isnan(y)
        ts, ys = t[ok], y[ok]
        if ys.size == 0:
            return None
        yf = ys[-1] if yf is None else float(yf)
        yi = 0.0 if yi is None else float(yi)
        span = yf - yi
        if span == 0 or not np.isfinite(span):
            return None
        return ts - ts[0], (ys - yi) / span, abs(span)

    def overshoot(y, yf=None, yi=None):
        a = step_args("overshoot", y, yf, yi)
        return np.nan if a is None else 100.0 * max(0.0, float(np.max(a[1])) - 1.0)

    def undershoot(y, yf=None, yi=None):
        a = step_args("undershoot", y, yf, yi)
        return np.nan if a is None else 100.0 * max(0.0, -float(np.min(a[1])))

    def first_crossing(ts, yn, level):
        """The first time yn reaches ``level`` (linear between samples), NaN if never."""
        above = np.flatnonzero(yn >= level)
        if above.size == 0:
            return np.nan
        k = above[0]
        if k == 0:
            return ts[0]
        y0, y1 = yn[k - 1], yn[k]
        return ts[k - 1] + (level - y0) / (y1 - y0) * (ts[k] - ts[k - 1])

    def rise_time(y, yf=None, yi=None, lo=0.1, hi=0.9):
        a = step_args("rise_time", y, yf, yi)
        if a is None:
            return np.nan
        lo, hi = float(lo), float(hi)
        if not 0 <= lo < hi <= 1:
            raise ValueError(f"rise_time limits must satisfy 0 <= lo < hi <= 1, got {lo:g}, "
                             f"{hi:g}")
        return first_crossing(a[0], a[1], hi) - first_crossing(a[0], a[1], lo)

    def settling_time(y, yf=None, yi=None, threshold=0.02):
        a = step_args("settling_time", y, yf, yi)
        if a is None:
            return np.nan
        ts, yn, _ = a
        threshold = float(threshold)
        if not threshold > 0:
            raise ValueError(f"settling_time threshold must be > 0, got {threshold:g}")
        err = np.abs(yn - 1.0)
        out = np.flatnonzero(err > threshold)
        if out.size == 0:
            return 0.0
        k = out[-1]
        if k == ts.size - 1:
            return np.nan                             # not settled by the end of the run
        e0, e1 = err[k], err[k + 1]                   # leaves the band between k and k + 1
        return ts[k] + (e0 - threshold) / (e0 - e1) * (ts[k + 1] - ts[k])

    def steady_state_error(y, r):
        return pick(True)(r) - pick(True)(scalar_signal(y, "steady_state_error"))

    fns = dict(FUNCTIONS)
    fns.update({
        "max": (mx, 1, 2), "min": (mn, 1, 2),
        "mean": (reduce(np.nanmean), 1, 1), "std": (reduce(np.nanstd), 1, 1),
        "rms": (rms, 1, 1), "integral": (integral, 1, 1),
        "final": (pick(True), 1, 1), "initial": (pick(False), 1, 1),
        "at": (at, 2, 2), "argmax": (argt(np.nanargmax), 1, 1),
        "argmin": (argt(np.nanargmin), 1, 1), "norm": (norm, 1, 1),
        "after": (restrict(lambda T: t >= T), 2, 2),
        "before": (restrict(lambda T: t <= T), 2, 2),
        "between": (restrict(lambda a, b: (t >= a) & (t <= b)), 3, 3),
        "overshoot": (overshoot, 1, 3), "undershoot": (undershoot, 1, 3),
        "rise_time": (rise_time, 1, 5), "settling_time": (settling_time, 1, 4),
        "steady_state_error": (steady_state_error, 2, 2),
    })
    return fns


#: the names of the functions a metric may call (for messages and docs)
METRIC_FUNCTIONS = tuple(sorted(functions_for(np.zeros(1))))


def evaluate_metric(name: str, text: str, t, signals: Mapping[str, np.ndarray],
                    context: Mapping[str, Any]) -> float:
    """The value of one metric on one run. Raises :class:`MetricError`."""
    t = _arr(t)
    env: dict[str, Any] = {k: v for k, v in context.items()
                           if isinstance(v, (int, float, np.ndarray)) and not isinstance(v, bool)}
    # a vector signal as (element, time): v[0] is its first element, over time
    env.update({k: (_arr(v).T if np.ndim(v) == 2 else _arr(v)) for k, v in signals.items()})
    env["t"] = t
    try:
        expr = compile_expression(text, set(env), functions=functions_for(t))
        with np.errstate(all="ignore"):
            v = np.asarray(expr.evaluate(env), dtype=float)
    except ExpressionError as exc:
        raise MetricError(f"metric '{name}': {exc}") from None
    except (TypeError, ValueError, IndexError) as exc:
        raise MetricError(f"metric '{name}' = {text}: {exc}") from None
    if v.ndim >= 1 and v.shape[-1] == t.size and t.size > 1:
        raise MetricError(f"metric '{name}' = {text} gives one value per recorded sample, "
                          "not one number: reduce it with max(), mean(), rms(), final(), ...")
    if v.size != 1:
        raise MetricError(f"metric '{name}' = {text} gives {v.size} values (shape "
                          f"{v.shape}), not one number: reduce it with max(), mean(), "
                          "final(), ... (a vector signal: norm() first, or index it, x[0])")
    return float(v.reshape(-1)[0])


def check_metrics(metrics, model) -> None:
    """Names and shape of every metric, on dummy samples of the model's recorded signals:
    raises :class:`StudyError` before anything runs."""
    if not metrics:
        return
    if not model.record:
        raise StudyError("the diagram records no signals (its record: section), so there is "
                         "nothing to compute metrics from")
    t = np.array([0.0, 0.5, 1.0])
    sigs = {r.name: (np.ones(3) if r.size == 1 else np.ones((3, r.size)))
            for r in model.record}
    names = set(sigs) | {"t"} | {k for k, v in model.context.items()
                                 if isinstance(v, (int, float, np.ndarray))}
    for name, text in metrics:
        try:
            compile_expression(text, names, functions=functions_for(t))
        except ExpressionError as exc:
            raise StudyError(f"metric '{name}': {exc}; it may use the recorded signals "
                             f"({', '.join(sigs)}), t, the context entries and the functions "
                             f"{', '.join(METRIC_FUNCTIONS)}") from None
        try:
            evaluate_metric(name, text, t, sigs, model.context)
        except MetricError as exc:
            raise StudyError(str(exc)) from None


def for_metrics(diagram, metrics):
    """``diagram`` recording only the signals the metrics name, and without figures (which
    name recorded signals): a study's run records what it reduces and nothing else. On the
    paper's diagram at dt = 1e-3, recording its 13 signals at every tick takes 27-29 ms a
    run, the two of ``max(abs(qM - qS))`` 24 ms, none 22.7 ms (docs/performance.md). A
    recording on several clocks is left as it is (which clocks tick the recording would
    change with it), and one signal is kept when the metrics name none (``t`` is the
    recording's times)."""
    import dataclasses
    from blocksim.engine.frozen import FrozenDict
    if diagram.record_clocks or not diagram.record:
        return diagram
    names = set()
    for _, text in metrics:
        try:
            names |= set(compile_expression(text, None, functions=functions_for(np.zeros(1))).names)
        except ExpressionError:
            return diagram            # (check_metrics has reported it)
    kept = tuple(r for r in diagram.record if r[0] in names) or diagram.record[:1]
    return dataclasses.replace(diagram, record=kept, figures=FrozenDict({}),
                               figure_lines=FrozenDict({}))


def decimate(t, signals: Mapping[str, np.ndarray], every: float | None):
    """Keep the first sample at or after each multiple of ``every`` (from the first time)."""
    t = _arr(t)
    if every is None or t.size == 0:
        return t, dict(signals)
    grid = np.arange(t[0], t[-1] + every * 1e-9, every)
    idx = np.unique(np.searchsorted(t, grid - 1e-12 * max(1.0, abs(t[-1]))))
    idx = idx[idx < t.size]
    return t[idx], {k: np.asarray(v)[idx] for k, v in signals.items()}


__all__ = ["evaluate_metric", "check_metrics", "functions_for", "decimate", "for_metrics",
           "MetricError",
           "METRIC_FUNCTIONS"]
