// The paper's diagram (diagrams/mrac_master_slave.yaml, ../shared/MODEL.md) built in scicos from
// Xcos 6.1's own palette, simulated with LSodar at atol = rtol = 1e-10 (hmax 1e-2, ttol 1e-10),
// for the cycle time dt in the environment variable MRAC_DT (default 1e-4), 30 s.
// Writes mrac_dt<dt>.csv next to this file: t, q^M, q^S, qd^S, Q_e, logged by a TOWS_c on its
// own 1e-2 s clock (continuous states only: their values at a tick do not depend on the order
// Xcos runs coinciding clocks in).
//   run from the repo root:  MRAC_DT=1e-3 scilab-cli -nb -f tests/xcos/mrac.sce -quit
// The custom blocks of the YAML diagram are written with EXPRESSION blocks (no zero crossings:
// the equations are smooth), INTEGRAL_m, SAMPHOLD_m, SATURATION, TIME_DELAY and CLOCK_c:
//   master:  q''M = (I qdd_des - C nu^2 S^2 q'M) / I,  qdd_des the surgeon's PD of eq. (1)
//   plant:   eqs. (3)-(4): q''S, Q'e (the tissue's force inline)
//   control: 7 sample-holds on the dt clock, the PID-type policy (5), the RFPT deformer (7)-(8)
//            with sigma = SATURATION(1, -1), its past output through TIME_DELAY(dt) and a
//            sample-hold, the approximate inverse model (6) feeding the coil's U.
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("mrac.sce");
exec(here + "xcos_helpers.sci", -1);
sdt = getenv("MRAC_DT", "1e-4");
dt = evstr(sdt);
slog = getenv("MRAC_LOG", "1e-2");      // the log's period (benchmarks/solvers.py: 1e-3, as the YAML)
dlog = evstr(slog);
tf = 30;

function [scs_m, n] = expr_blk(scs_m, nin, txt)
    // EXPRESSION with nin scalar inputs, no zero crossings; scicos_simulate compiles the text
    b = EXPRESSION("define");
    b.graphics.exprs = [string(nin); txt; "0"];
    b.model.in = ones(nin, 1); b.model.in2 = ones(nin, 1); b.model.intyp = ones(nin, 1);
    b.model.nzcross = 0; b.model.nmode = 0;
    b.graphics.pin = zeros(nin, 1);
    [scs_m, n] = xh_add(scs_m, b);
endfunction

function scs_m = fan(scs_m, f, fp, targets)
    // output port fp of block f to every [block port] row of targets (a SPLIT_f if several)
    if size(targets, 1) == 1 then
        scs_m = xh_link(scs_m, f, fp, targets(1, 1), targets(1, 2));
        return
    end
    [scs_m, s] = xh_add(scs_m, xh_split(size(targets, 1)));
    scs_m = xh_link(scs_m, f, fp, s, 1);
    for i = 1:size(targets, 1)
        scs_m = xh_link(scs_m, s, i, targets(i, 1), targets(i, 2));
    end
endfunction

function scs_m = efan(scs_m, f, targets)
    // event output 1 of f to every block of targets (a chain of CLKSPLIT_f)
    src = f; sp = 1;
    for i = 1:length(targets) - 1
        [scs_m, s] = xh_add(scs_m, xh_clksplit());
        scs_m = xh_elink(scs_m, src, sp, s, 1);
        scs_m = xh_elink(scs_m, s, 1, targets(i), 1);
        src = s; sp = 2;
    end
    scs_m = xh_elink(scs_m, src, sp, targets($), 1);
endfunction

scs_m = scicos_diagram();
scs_m.props.tf = tf;
scs_m.props.tol = [1e-10; 1e-10; 1e-10; 100001; 0; 0; 1e-2];

// ---- master -------------------------------------------------------------------------------
[scs_m, qN] = xh_add(scs_m, xh_gensin(10, 0.3, 0, "10", "0.3", "0"));
[scs_m, qdN] = xh_add(scs_m, xh_gensin(3, 0.3, %pi/2, "3", "0.3", "%pi/2"));
[scs_m, qddN] = xh_add(scs_m, xh_gensin(0.9, 0.3, %pi, "0.9", "0.3", "%pi"));
// u1 = qdd^N, u2 = qd^N, u3 = q^N, u4 = qd^M, u5 = q^M  (I = 20, Lambda_M = 2, C nu^2 S^2 = 0.3)
[scs_m, accM] = expr_blk(scs_m, 5, "(20*(u1 + 4*(u2 - u4) + 4*(u3 - u5)) - 0.3*u4)/20");
[scs_m, qdM] = xh_add(scs_m, xh_integral(0, 0, 0, 0, 0));
[scs_m, qM] = xh_add(scs_m, xh_integral(0, 0, 0, 0, 0));
// ---- plant: u1 = Q_e, u2 = qd^S, u3 = q^S; the tissue (eq. 4) with w = nu qd, r = w/Dw ------
tissue = "0.005*(-(30*((0.1*u2/0.2)/(1 + abs(0.1*u2/0.2))) - 30*(0.1*u2/0.2)^3/(1 + (0.1*u2/0.2)^4)))";
[scs_m, accS] = expr_blk(scs_m, 3, "(u1 + " + tissue + " - 0.1*u2 - 0.01*9.81*0.05*sin(0.1*u3))/0.01");
[scs_m, qdS] = xh_add(scs_m, xh_integral(0, 0, 0, 0, 0));
[scs_m, qS] = xh_add(scs_m, xh_integral(0, 0, 0, 0, 0));
// u1 = Q_e, u2 = qd^S, u3 = U  (R = 1, K = 0.01, L = 0.5)
[scs_m, dQe] = expr_blk(scs_m, 3, "(-1*u1 - 0.0001*u2 + 0.01*u3)/0.5");
[scs_m, Qe] = xh_add(scs_m, xh_integral(0, 0, 0, 0, 0));
// ---- controller ------------------------------------------------------------------------------
[scs_m, eM] = expr_blk(scs_m, 2, "u1 - u2");
[scs_m, eI] = xh_add(scs_m, xh_integral(0, 0, 0, 0, 0));
[scs_m, clk] = xh_add(scs_m, xh_clock(dt, 0));
[scs_m, hqM] = xh_add(scs_m, xh_samphold());
[scs_m, hqdM] = xh_add(scs_m, xh_samphold());
[scs_m, hqddM] = xh_add(scs_m, xh_samphold());
[scs_m, hqS] = xh_add(scs_m, xh_samphold());
[scs_m, hqdS] = xh_add(scs_m, xh_samphold());
[scs_m, heI] = xh_add(scs_m, xh_samphold());
[scs_m, hqddS] = xh_add(scs_m, xh_samphold());
[scs_m, hreq] = xh_add(scs_m, xh_samphold());
// eq. (5), Lambda_S = 1: u1 = qdd^M, u2 = qd^M, u3 = qd^S, u4 = e_I, u5 = q^M, u6 = q^S
[scs_m, pid] = expr_blk(scs_m, 6, "u1 + u4 + 3*(u5 - u6) + 3*(u2 - u3)");
// eqs. (7)-(8): sigma(Ac (response - desired)), Ac = 1e-9; y = (prev + Kc)(1 + Bc sigma) - Kc
[scs_m, rfarg] = expr_blk(scs_m, 2, "1e-9*(u1 - u2)");
[scs_m, sat] = xh_add(scs_m, xh_saturation(1, -1, 0));
[scs_m, rfpt] = expr_blk(scs_m, 2, "(u1 + 1e8)*(1 - u2) - 1e8");
[scs_m, past] = xh_add(scs_m, xh_delay(dt, 0, 1024));
// eq. (6): u1 = qdd^Req, u2 = q^S, u3 = qd^S  (Theta = 0.01, b = 0.1, m g S = 0.004905, C nu^2 S^2 = 0.3)
[scs_m, inv] = expr_blk(scs_m, 3, "(1/0.01)*(0.01*u1 + 0.1*u3 + 0.01*9.81*0.05*sin(0.1*u2) + 0.3*u3) + 0.01*u3");
// ---- the log: a clock of period MRAC_LOG, q^M, q^S, qd^S, Q_e --------------------------------------------
[scs_m, mux] = xh_add(scs_m, xh_mux(4));
[scs_m, logclk] = xh_add(scs_m, xh_clock(dlog, 0));
[scs_m, tows] = xh_add(scs_m, xh_tows(round(tf / dlog) + 1, "Y"));
// ---- links -------------------------------------------------------------------------------
scs_m = fan(scs_m, qN, 1, [accM 3]);
scs_m = fan(scs_m, qdN, 1, [accM 2]);
scs_m = fan(scs_m, qddN, 1, [accM 1]);
scs_m = fan(scs_m, accM, 1, [qdM 1; hqddM 1]);
scs_m = fan(scs_m, qdM, 1, [accM 4; qM 1; hqdM 1]);
scs_m = fan(scs_m, qM, 1, [accM 5; eM 1; hqM 1; mux 1]);
scs_m = fan(scs_m, accS, 1, [qdS 1; hqddS 1]);
scs_m = fan(scs_m, qdS, 1, [accS 2; qS 1; dQe 2; hqdS 1; mux 3]);
scs_m = fan(scs_m, qS, 1, [accS 3; eM 2; hqS 1; mux 2]);
scs_m = fan(scs_m, dQe, 1, [Qe 1]);
scs_m = fan(scs_m, Qe, 1, [accS 1; dQe 1; mux 4]);
scs_m = fan(scs_m, eM, 1, [eI 1]);
scs_m = fan(scs_m, eI, 1, [heI 1]);
scs_m = fan(scs_m, hqM, 1, [pid 5]);
scs_m = fan(scs_m, hqdM, 1, [pid 2]);
scs_m = fan(scs_m, hqddM, 1, [pid 1]);
scs_m = fan(scs_m, hqS, 1, [pid 6; inv 2]);
scs_m = fan(scs_m, hqdS, 1, [pid 3; inv 3]);
scs_m = fan(scs_m, heI, 1, [pid 4]);
scs_m = fan(scs_m, hqddS, 1, [rfarg 1]);
scs_m = fan(scs_m, pid, 1, [rfarg 2]);
scs_m = fan(scs_m, rfarg, 1, [sat 1]);
scs_m = fan(scs_m, sat, 1, [rfpt 2]);
scs_m = fan(scs_m, hreq, 1, [rfpt 1]);
scs_m = fan(scs_m, rfpt, 1, [past 1; inv 1]);
scs_m = fan(scs_m, past, 1, [hreq 1]);
scs_m = fan(scs_m, inv, 1, [dQe 3]);
scs_m = fan(scs_m, mux, 1, [tows 1]);
scs_m = efan(scs_m, clk, [hqM hqdM hqddM hqS hqdS heI hqddS hreq]);
scs_m = xh_elink(scs_m, logclk, 1, tows, 1);

tic();
Info = scicos_simulate(scs_m, list(), "nw");
wall = toc();
mprintf("MRAC dt=%s: %d samples, wall %.2f s, q^S(30) = %.12g\n", sdt, size(Y.time, 1), wall, Y.values($, 2));
out = here + "mrac_dt" + sdt + ".csv";
if slog <> "1e-2" then out = TMPDIR + "/mrac_dt" + sdt + "_log" + slog + ".csv"; end
xh_write([Y.time Y.values], out, ..
         "t,qM,qS,qdS,Qe  (the paper''s diagram in scicos, LSodar atol=rtol=1e-10, hmax 1e-2, dt=" + sdt + ", TOWS_c on a " + slog + " clock; wall " + msprintf("%.2f", wall) + " s)");
