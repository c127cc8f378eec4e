"""engine.history.History: the delay histories, against hand-made data (no simulator)."""
import numpy as np
import pytest

from blocksim.engine.run.history import History


def pc(max_delay=None, **kw):
    return History(1, True, max_delay, **kw)


def cont(max_delay=None, size=1, **kw):
    return History(size, False, max_delay, **kw)


def add_segment(h, f, a, b):
    h.append_segment(a, b, *(np.atleast_1d(f(a + s * (b - a))) for s in (0, 1 / 3, 2 / 3, 1)))


# ---- piecewise constant ----------------------------------------------------------------
def test_piecewise_constant_reads_are_right_continuous():
    h = pc()
    for t, v in ((0.0, 1.0), (1.0, 2.0), (2.5, 3.0)):
        h.append_value(t, np.array([v]))
    assert h.at(0.0)[0] == 1.0
    assert h.at(0.999999)[0] == 1.0
    assert h.at(1.0)[0] == 2.0                 # at the jump: the value after it
    assert h.at(2.4999)[0] == 2.0
    assert h.at(2.5)[0] == 3.0
    assert h.at(1e9)[0] == 3.0                 # holds after the last entry
    assert h.t_start == 0.0 and h.t_end == 2.5 and len(h) == 3


def test_piecewise_constant_time_tolerance():
    # a read within the tolerance before an entry reads it: tick 1 of a 1e-3 clock is at
    # 0.001, but a 0.01 delay read at tick 11 asks for 11*1e-3 - 0.01 = 0.0009999999999999992
    h = pc()
    h.append_value(0.0, np.array([1.0]))
    h.append_value(1 * 1e-3, np.array([2.0]))
    q = 11 * 1e-3 - 0.01
    assert q < 1e-3
    assert h.at(q)[0] == 2.0
    h.append_value(0.01, np.array([3.0]))
    assert h.at(0.01 - 0.5e-10)[0] == 3.0
    assert h.at(0.01 - 2e-10)[0] == 2.0
    h0 = pc(time_tolerance=0.0)
    h0.append_value(0.0, np.array([1.0]))
    h0.append_value(0.3, np.array([2.0]))
    assert h0.at(0.1 * 3 - 1e-12)[0] == 1.0


def test_same_time_overwrite():
    h = pc()
    h.append_value(0.0, np.array([1.0]))
    h.append_value(1.0, np.array([2.0]))
    h.append_value(1.0, np.array([5.0]))       # a second value at one instant: it wins
    assert len(h) == 2
    assert h.at(1.0)[0] == 5.0
    assert h.at(0.5)[0] == 1.0


def test_reads_before_start_return_none():
    h = pc()
    assert h.at(0.0) is None and h.t_start is None and h.t_end is None
    h.append_value(1.0, np.array([4.0]))
    assert h.at(0.5) is None
    assert h.at(1.0)[0] == 4.0
    c = cont()
    assert c.at(0.0) is None
    add_segment(c, lambda t: t, 1.0, 2.0)
    assert c.at(0.99) is None
    assert c.at(1.0)[0] == pytest.approx(1.0, abs=1e-12)


def test_pruning_keeps_reads_right_and_memory_bounded():
    dt, D, n = 1e-3, 0.05, 100_000
    h = pc(max_delay=D)
    cap0 = h.vals.shape[0]
    for k in range(n):
        t = k * dt
        h.append_value(t, np.array([float(k)]))
        h.prune(t)
        if t >= D and k % 97 == 0:
            for q in (t - D, t - D / 3, t):
                expect = np.floor(q / dt + 1e-6)       # the last entry at or before q
                assert h.at(q)[0] == expect
    assert len(h) <= int(D / dt) + 3
    assert h.vals.shape[0] == cap0                 # no growth: the live part is small
    assert len(h.t0) <= cap0
    assert h.dropped == n - len(h)
    # older than the kept window: an error, never a silently wrong value
    with pytest.raises(LookupError):
        h.at((n - 1) * dt - 2 * D)


def test_without_max_delay_nothing_is_lost():
    h = pc()
    for k in range(5000):
        h.append_value(k * 1.0, np.array([k * 2.0]))
        h.prune(k * 1.0)
    assert len(h) == 5000 and h.dropped == 0
    assert h.at(0.5)[0] == 0.0 and h.at(1234.0)[0] == 2468.0


def test_pruning_keeps_the_entry_holding_at_the_horizon():
    h = pc(max_delay=1.0)
    h.append_value(0.0, np.array([1.0]))
    h.append_value(5.0, np.array([2.0]))
    h.prune(5.5)                     # horizon 4.5: the entry at 0 still holds there
    assert h.at(4.5)[0] == 1.0
    assert h.at(5.0)[0] == 2.0


# ---- continuous ------------------------------------------------------------------------
def test_cubic_segments_reproduce_a_cubic_exactly():
    p = np.polynomial.Polynomial([0.7, -2.0, 0.5, 0.3])
    h = cont()
    edges = np.array([0.0, 0.1, 0.25, 0.3, 0.7, 1.3, 2.0])     # uneven steps
    for a, b in zip(edges[:-1], edges[1:]):
        add_segment(h, p, a, b)
    tq = np.linspace(0, 2.0, 1001)
    got = np.array([h.at(t)[0] for t in tq])
    assert np.abs(got - p(tq)).max() < 1e-13
    assert h.at(2.0)[0] == pytest.approx(p(2.0), abs=1e-13)


def test_cubic_segments_vector_signal():
    h = cont(size=2)
    f = lambda t: np.array([t ** 3, 1 - t])       # noqa: E731
    for a in np.arange(0, 1, 0.2):
        add_segment(h, f, a, a + 0.2)
    for t in (0.05, 0.33, 0.71, 0.99):
        assert np.abs(h.at(t) - f(t)).max() < 1e-13


@pytest.mark.parametrize("w", [1.0, 3.0])
def test_sine_error_is_fourth_order(w):
    def max_err(hstep):
        h = cont()
        edges = np.arange(0, 2 + 1e-12, hstep)
        for a, b in zip(edges[:-1], edges[1:]):
            add_segment(h, lambda t: np.sin(w * t), a, b)
        tq = np.linspace(0, edges[-1], 4001)
        return np.abs(np.array([h.at(t)[0] for t in tq]) - np.sin(w * tq)).max()
    e1, e2 = max_err(0.1), max_err(0.05)
    # |f''''|/4! * max|s(s-1/3)(s-2/3)(s-1)| * h^4
    assert e1 <= w ** 4 / 24 * 0.01235 * 0.1 ** 4 * 1.01
    assert 13 < e1 / e2 < 19


def test_continuous_reads_are_not_shifted_by_the_time_tolerance():
    # the tolerance picks the segment; the value is interpolated at the time asked for
    h = cont(time_tolerance=1e-6)
    add_segment(h, lambda t: 1000 * t, 0.0, 1.0)
    assert h.at(0.5)[0] == pytest.approx(500.0, abs=1e-9)


def test_continuous_jump_between_segments_is_right_continuous():
    h = cont()
    add_segment(h, lambda t: 0.0 * t, 0.0, 1.0)
    add_segment(h, lambda t: 1.0 + 0.0 * t, 1.0, 2.0)
    assert h.at(1.0 - 1e-6)[0] == pytest.approx(0.0, abs=1e-12)
    assert h.at(1.0)[0] == pytest.approx(1.0, abs=1e-12)
    assert h.at(1.5)[0] == pytest.approx(1.0, abs=1e-12)


def test_continuous_pruning():
    h = cont(max_delay=0.3)
    f = lambda t: np.sin(t)        # noqa: E731
    for k in range(20000):
        a = k * 0.01
        add_segment(h, f, a, a + 0.01)
        h.prune(a + 0.01)
        if k % 501 == 0 and a > 0.3:
            now = a + 0.01
            assert h.at(now - 0.3)[0] == pytest.approx(np.sin(now - 0.3), abs=1e-11)
    assert len(h) <= 0.3 / 0.01 + 3
    assert h.vals.shape[0] <= 256
    with pytest.raises(LookupError):
        h.at(200.0 - 1.0)


# ---- the compiled engine's history arrays read as History does (engine.block.helpers) -----
from blocksim.engine.block.helpers import _history_at_arrays, _history_span_arrays  # noqa: E402
from numba import njit  # noqa: E402

from blocksim.engine.testing import history_arrays  # noqa: E402

TOL = dict(rtol=1e-12, atol=1e-14)
history_at = njit(_history_at_arrays)
history_span = njit(_history_span_arrays)


def rng(seed=0):
    return np.random.default_rng(seed)


def f_sig(t):
    return np.array([np.sin(3 * t) + 2.0, t * t - 1.0, np.cos(t) * 4.0])


def make_histories():
    """[piecewise constant (size 2), continuous (size 3), empty pc (size 2), continuous
    pruned (size 3, start > 0, compacted), pc size 3]"""
    a = History(2, True, None, capacity=4)
    for k, t in enumerate([0.0, 0.1, 0.25, 0.25, 0.4, 0.7, 0.7000000000001, 1.0, 1.3]):
        a.append_value(t, np.array([k + 1.0, -2.0 * k]))
    b = History(3, False, None, capacity=4)
    edges = [0.0, 0.05, 0.2, 0.2, 0.45, 0.5, 0.8, 1.1, 1.2]    # one zero-length segment
    for t0, t1 in zip(edges[:-1], edges[1:]):
        b.append_segment(t0, t1, *(f_sig(t0 + s * (t1 - t0)) for s in (0, 1 / 3, 2 / 3, 1)))
    c = History(2, True, 0.5)
    d = History(3, False, 0.3, capacity=4)
    for k in range(40):
        t0, t1 = 0.05 * k, 0.05 * (k + 1)
        d.append_segment(t0, t1, *(f_sig(t0 + s * (t1 - t0)) for s in (0, 1 / 3, 2 / 3, 1)))
        d.prune(t1)
    assert d.start > 0
    e = History(3, True, None)
    for k in range(6):
        e.append_value(0.3 * k, f_sig(0.3 * k))
    return [a, b, c, d, e]


def query_times(h):
    ts = [-1.0, -1e-11, 0.0, 5e-11, 2e-10, 1e9]
    for k in range(h.start, len(h.t0)):
        t = h.t0[k]
        ts += [t, t - 0.5e-10, t - 2e-10, t + 1e-13, t + 1e-3]
        if not h.pc:
            ts += [h.t1[k], h.t1[k] + 0.02]
    if len(h):
        ts += list(np.linspace(h.t_start, h.t_end + 0.1, 37))
    return ts


def test_history_at_and_span_mirror_history():
    hists = make_histories()
    H = history_arrays(hists)
    for line, h in enumerate(hists):
        first, last = history_span(H, line)
        if len(h):
            assert (first, last) == (h.t_start, h.t_end)
        else:
            assert first == np.inf and last == -np.inf
        nonempty = 0
        for tq in query_times(h) + list(rng(line).uniform(-0.1, 2.5, 40)):
            out = np.full(h.size, np.nan)
            try:
                ref = h.at(tq)
            except LookupError:
                # older than the kept window: the interpreted engine raises; the kernel
                # reads "before the start" (documented in the report)
                assert not history_at(H, line, tq, out)
                continue
            ok = history_at(H, line, tq, out)
            assert ok == (ref is not None), (line, tq)
            if ref is None:
                assert np.all(np.isnan(out))        # nothing written
            else:
                nonempty += 1
                np.testing.assert_allclose(out, ref, **TOL)
        assert nonempty or not len(h)
