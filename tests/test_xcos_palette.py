"""The palette Scilab's shipped demos and examples use, each block checked against Xcos's own
run: tests/xcos_files/gen/case_<name>.sce builds a small diagram around the blocks, exports
it with Scilab 6.1.1's Xcos (NAME.zcos, NAME.xcos) and simulates it (NAME.csv: the TOWS_c
"Y"'s times and values); blocksim imports the file and runs it. The event times must be
Xcos's exactly; the values within the tolerance given per column (the measured difference in
the comment: 0 where Xcos's arithmetic is reproduced, else Xcos's solver error at
rtol = atol = 1e-10, blocksim being nearer the exact value where one is known), and never
tighter than ``ULPS`` units in the last place of the column's largest value, the rounding
another CPU's libm or BLAS may differ by."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import blocksim
from blocksim.engine.xcos import import_file, load_xcos

HERE = Path(__file__).parent / "xcos_files"

#: case -> largest difference allowed from Xcos's output, per column (measured in comments)
CASES = {
    # IFTHEL_f, ESELECT_f, freq_div, CLKSOMV_f, EVTDLY_f, EDGE_TRIGGER, Extract_Activation,
    # MCLOCK_f (2 outputs), the held sine; on a CLOCK_f: 0 everywhere
    "ev_branch": [0.0] * 12,
    # ANDLOG_f (together, every other tick, two clocks: separate events), ANDBLK's events: 0
    "ev_and": [0.0] * 4,
    # NEGTOPOS_f, POSTONEG_f, ZCROSS_f, EVTVARDLY after NEGTOPOS_f, x at the crossing;
    # CLKSOM_f of the first two; ENDBLK: 1.27e-8, 3.1e-9, 1.27e-8, 1.27e-8, 7.8e-13 (x at the
    # crossing; LSodar imports as auto, the same on both engines), 1.27e-8 (Xcos's crossings
    # are 1.25e-8 late)
    "ev_zcross": [3e-8, 1e-8, 3e-8, 3e-8, 3e-12, 3e-8],
    # SELECT_m, SELECT_f, RELAY_f, M_SWITCH, Counter up and down, Modulo_Count, SAWTOOTH_f,
    # REGISTER, DELAY_f, QUANT_f x4, HYSTHERESIS, SAT_f: 0; TCLSS, CLSS_f, CLR_f: 4.3e-10,
    # 1.6e-9, 1.9e-9; DLR_f, INVBLK_f: 0; INTEGRAL: 1.8e-9; SAMPLEHOLD_f, DEMUX_f x2, t: 0;
    # TCLSS_f: 5.2e-10 (the larger of the two engines')
    "pal_basic": [0.0] * 16 + [3e-9, 5e-9, 5e-9, 0.0, 1e-15, 5e-9] + [0.0] * 4 + [3e-9],
    # RAND_m uniform (2), normal, RAND_f: Xcos's sequence exactly; CURV_f 0, LOOKUP_f 1.1e-16
    # (its own rounding), INTRPLBLK_f, Sigbuilder steps and linear periodic: 0
    "pal_tables": [0.0] * 5 + [3e-16] + [0.0] * 4,
    # CONVERT (double to int8 wrap and saturate, uint8, int16, int8 error), BITCLEAR, BITSET,
    # EXTRACTBITS x5, SHIFT x4, SUMMATION int8 wrap and uint8 saturate, INTMUL uint8, LOGIC
    # (2 outputs), JKFLIPFLOP (Q, !Q), SRFLIPFLOP (Q, !Q), the held ramp: 0 everywhere
    "pal_int": [0.0] * 26,
    # MATMUL x3, MATSUM x3, MATCATV, MATCATH, MATTRAN, EXTRACT, CUMSUM x3, EXTTRI x3: 0;
    # MATBKSL, MATDIV: <= 4e-15; MATDET 4.4e-16, MATINV 0, MATEXPM 4.4e-16, MATPINV,
    # MATDIAG 0 (87 columns: each result reshaped to a column by MATRESH)
    # DOLLAR_m in its inheriting form: 0; CLSS_f written with eye() (read from the model):
    # 1.9e-9; SWITCH_f (input 2), SELF_SWITCH (open), MIN_f, MAX_f: 0
    "pal_misc": [0.0, 5e-9, 0.0, 0.0, 0.0, 0.0],
    "pal_matrix": [0.0] * 63 + [1e-14] * 8 + [2e-15] + [1e-15] * 4 + [2e-15] * 4 + [0.0] * 7,
}


#: the rounding a column may differ by on another CPU, in units of its largest value's ulp
ULPS = 8


def _compare(name, engine):
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)       # (no fallback to the other engine)
        r = blocksim.run(load_xcos(HERE / f"{name}.zcos"), engine=engine)
    assert r.solver["engine"] == engine
    exp = np.loadtxt(HERE / f"{name}.csv", delimiter=",", skiprows=1, ndmin=2)
    assert np.array_equal(r.t, exp[:, 0])                   # the event times: exactly
    y = np.asarray(r["Y"]).reshape(len(r.t), -1)
    assert y.shape[1] == exp.shape[1] - 1
    err = np.abs(y - exp[:, 1:]).max(axis=0)
    # (a measured 0 is this machine's: Xcos's and blocksim's libm and BLAS may round a
    # computed value otherwise on another CPU, by an ulp or so; a wrong block is off by far more)
    ulps = ULPS * np.finfo(float).eps * np.abs(exp[:, 1:]).max(axis=0)
    assert np.all(err <= np.maximum(np.array(CASES[name]), ulps)), err


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_palette_case_reproduces_xcos(name):
    _compare(name, "interpreted")


#: cases with blocks the compiled engine refuses (``Block.interpreted_only``: MATBKSL, MATDIV,
#: MATINV, MATDET, MATEXPM and MATPINV call LAPACK, whose results are allocated)
INTERPRETED_ONLY = {"pal_matrix"}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(set(CASES) - INTERPRETED_ONLY))
def test_a_palette_case_reproduces_xcos_compiled(name):
    _compare(name, "compiled")


@pytest.mark.parametrize("name", sorted(INTERPRETED_ONLY))
def test_the_compiled_engine_refuses_a_block_it_cannot_run_naming_it(name):
    with pytest.raises(blocksim.DiagramError, match=r"block '\w+' \(mat_\w+\) runs "
                       "interpreted only: it calls LAPACK"):
        blocksim.run(load_xcos(HERE / f"{name}.zcos"), engine="compiled")


def test_the_xml_files_import_as_the_zip_files_do():
    for name in CASES:
        a = import_file(HERE / f"{name}.zcos")
        b = import_file(HERE / f"{name}.xcos")
        body = lambda text: text.split("\n", 1)[1]     # (the first line names the file)
        assert body(a.main) == body(b.main), name
        assert a.subsystems.keys() == b.subsystems.keys(), name
