// Case h "integral_reinit": INTEGRAL_m with re-initialization.
//   CONST_m(1) -> INTEGRAL_m(x0 0, reinit 1, no saturation) input 1
//   CONST_m(-2) -> INTEGRAL_m input 2 (the reset value)
//   reset event: CLOCK_c(period 1, init 0.5) -> CLKSPLIT_f -> INTEGRAL_m event input, and TOWS_c "R"
//   (so "R" logs the integral on the reset event itself, at t = 0.5 only within tf = 1)
//   TOWS_c "P" on CLOCK_c(0.05, 0) placed in scs_m.objs BEFORE the reset clock
//   TOWS_c "Y" on CLOCK_c(0.05, 0) placed AFTER the reset clock
// LSodar (tol(6)=0), hmax 1e-2, tf = 1.
// run from the repo root:  scilab-cli -nb -f tests/xcos/integral_reinit.sce -quit
// output: tests/xcos/integral_reinit.csv, columns reader, t, x
//   reader 0 = "Y" (0.05 clock after the reset clock), 1 = "P" (0.05 clock before it), 2 = "R" (reset event)
// exact: x = t (t < 0.5), x = -2 + (t - 0.5) (t >= 0.5)
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("integral_reinit.sce");
exec(here + "xcos_helpers.sci", -1);

scs_m = xh_diagram(1, 0, 1e-2);
[scs_m, cp] = xh_add(scs_m, xh_clock(0.05, 0));
[scs_m, k1] = xh_add(scs_m, xh_const(1));
[scs_m, k2] = xh_add(scs_m, xh_const(-2));
[scs_m, ig] = xh_add(scs_m, xh_integral(0, 1, 0, 1, -1));
[scs_m, cr] = xh_add(scs_m, xh_clock(1, 0.5));
[scs_m, cs] = xh_add(scs_m, xh_clksplit());
[scs_m, sp] = xh_add(scs_m, xh_split(3));
[scs_m, wr] = xh_add(scs_m, xh_tows(10, "R"));
[scs_m, wp] = xh_add(scs_m, xh_tows(100, "P"));
[scs_m, wy] = xh_add(scs_m, xh_tows(100, "Y"));
[scs_m, cy] = xh_add(scs_m, xh_clock(0.05, 0));
scs_m = xh_link(scs_m, k1, 1, ig, 1);
scs_m = xh_link(scs_m, k2, 1, ig, 2);
scs_m = xh_link(scs_m, ig, 1, sp, 1);
scs_m = xh_link(scs_m, sp, 1, wr, 1);
scs_m = xh_link(scs_m, sp, 2, wp, 1);
scs_m = xh_link(scs_m, sp, 3, wy, 1);
scs_m = xh_elink(scs_m, cr, 1, cs, 1);
scs_m = xh_elink(scs_m, cs, 1, ig, 1);
scs_m = xh_elink(scs_m, cs, 2, wr, 1);
scs_m = xh_elink(scs_m, cp, 1, wp, 1);
scs_m = xh_elink(scs_m, cy, 1, wy, 1);
Info = scicos_simulate(scs_m, list(), "nw");

t = Y.time; ex = t.*(t < 0.5) + (-2 + (t - 0.5)).*(t >= 0.5);
mprintf("Y: n=%d max|x - exact| = %g   x(t=0.45)=%.17g x(t=0.5)=%.17g x(t=0.55)=%.17g\n", size(t,1), max(abs(Y.values - ex)), ..
    Y.values(10), Y.values(11), Y.values(12));
mprintf("P: n=%d max|P.time-Y.time|=%g  x(t=0.5)=%.17g  rows differing from Y: %s\n", size(P.time,1), max(abs(P.time - t)), P.values(11), ..
    sci2exp(find(abs(P.values - Y.values) > 1e-12)));
mprintf("R: n=%d t=%.17g x=%.17g\n", size(R.time,1), R.time, R.values);
xh_write([zeros(t), t, Y.values; ones(P.time), P.time, P.values; 2*ones(R.time), R.time, R.values], here + "integral_reinit.csv", ..
    "reader,t,x   (x = INTEGRAL_m(1), reset to -2 by an event at t=0.5; reader 0: 0.05 clock after the reset clock in objs, 1: 0.05 clock before it, 2: on the reset event)");
