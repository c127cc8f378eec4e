// Case c "samphold_unitdelay_order": what does a reader see at the tick instant?
//   GENSIN_f(M=1, F=2*%pi, P=0.5) -> SAMPHOLD_m -> DOLLAR_m(initial 0, inherit 0)
//   MUX(SAMPHOLD_m out, DOLLAR_m out) -> TOWS_c "Y"
//   one CLOCK_c(period 0.1, init 0) activates SAMPHOLD_m, DOLLAR_m and TOWS_c "Y" (through CLKSPLIT_f)
//   two more, independent CLOCK_c(0.1, 0) (same tick times, separate events) activate TOWS_c "P" and
//   TOWS_c "Q", which log the same MUX output. The clock of "P" is put in scs_m.objs BEFORE the main
//   clock, the clock of "Q" AFTER it: this shows how simultaneous events of different clocks are ordered.
// LSodar (tol(6)=0), hmax 1e-2, tf = 1.
// run from the repo root:  scilab-cli -nb -f tests/xcos/samphold_unitdelay_order.sce -quit
// output: tests/xcos/samphold_unitdelay_order.csv, columns
//   t, samphold, dollar          (logged by "Y", on the shared clock)
//   p_samphold, p_dollar         (logged by "P", independent clock placed before the main clock)
//   q_samphold, q_dollar         (logged by "Q", independent clock placed after the main clock)
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("samphold_unitdelay_order.sce");
exec(here + "xcos_helpers.sci", -1);

scs_m = xh_diagram(1, 0, 1e-2);
[scs_m, ckp] = xh_add(scs_m, xh_clock(0.1, 0));   // objs(1): before the main clock
[scs_m, gs] = xh_add(scs_m, xh_gensin(1, 2*%pi, 0.5, "1", "2*%pi", "0.5"));
[scs_m, sh] = xh_add(scs_m, xh_samphold());
[scs_m, sp] = xh_add(scs_m, xh_split(2));
[scs_m, dl] = xh_add(scs_m, xh_dollar(0));
[scs_m, mx] = xh_add(scs_m, xh_mux(2));
[scs_m, sp2] = xh_add(scs_m, xh_split(3));
[scs_m, wy] = xh_add(scs_m, xh_tows(100, "Y"));
[scs_m, wq] = xh_add(scs_m, xh_tows(100, "Q"));
[scs_m, wp] = xh_add(scs_m, xh_tows(100, "P"));
[scs_m, ck] = xh_add(scs_m, xh_clock(0.1, 0));
[scs_m, ck2] = xh_add(scs_m, xh_clock(0.1, 0));
[scs_m, cs1] = xh_add(scs_m, xh_clksplit());
[scs_m, cs2] = xh_add(scs_m, xh_clksplit());
scs_m = xh_link(scs_m, gs, 1, sh, 1);
scs_m = xh_link(scs_m, sh, 1, sp, 1);
scs_m = xh_link(scs_m, sp, 1, dl, 1);
scs_m = xh_link(scs_m, sp, 2, mx, 1);
scs_m = xh_link(scs_m, dl, 1, mx, 2);
scs_m = xh_link(scs_m, mx, 1, sp2, 1);
scs_m = xh_link(scs_m, sp2, 1, wy, 1);
scs_m = xh_link(scs_m, sp2, 2, wq, 1);
scs_m = xh_link(scs_m, sp2, 3, wp, 1);
scs_m = xh_elink(scs_m, ck, 1, cs1, 1);
scs_m = xh_elink(scs_m, cs1, 1, wy, 1);     // reader first in the split, on purpose
scs_m = xh_elink(scs_m, cs1, 2, cs2, 1);
scs_m = xh_elink(scs_m, cs2, 1, dl, 1);
scs_m = xh_elink(scs_m, cs2, 2, sh, 1);
scs_m = xh_elink(scs_m, ck2, 1, wq, 1);
scs_m = xh_elink(scs_m, ckp, 1, wp, 1);
Info = scicos_simulate(scs_m, list(), "nw");

t = Y.time; n = size(t, 1);
u = sin(2*%pi*t + 0.5);
mprintf("n=%d t(1)=%g t($)=%.17g  max|Q.time-Y.time|=%g\n", n, t(1), t($), max(abs(Q.time - t)));
mprintf("max|samphold - sin(2pi t_k+0.5)| = %g\n", max(abs(Y.values(:,1) - u)));
mprintf("dollar(1) = %g ; max|dollar(k) - samphold(k-1)| = %g\n", Y.values(1,2), max(abs(Y.values(2:$,2) - Y.values(1:$-1,1))));
mprintf("max|Q - Y| (values) = %g  max|P.time-Y.time|=%g\n", max(abs(Q.values - Y.values)), max(abs(P.time - t)));
mprintf("P(1,:) = %s ; max|P(k) - Y(k-1)| = %g\n", sci2exp(P.values(1,:)), max(abs(P.values(2:$,:) - Y.values(1:$-1,:))));
xh_write([t, Y.values, P.values, Q.values], here + "samphold_unitdelay_order.csv", ..
    "t,samphold,dollar,p_samphold,p_dollar,q_samphold,q_dollar   (SAMPHOLD_m(sin(2*pi*t+0.5)) and DOLLAR_m of it on a 0.1 clock; p_*/q_* logged on independent clocks with the same ticks, placed before/after the main clock)");
