// Case e "delay_of_step": what does TIME_DELAY output at the instant the delayed jump arrives?
//   path 1: STEP_FUNCTION(step time 0.3, initial 0, final 1) -> TIME_DELAY(T=0.2, initial input 0, buffer 1024)
//   path 2: TIME_f -> SAMPHOLD_m (CLOCK_c 0.1, init 0) -> TIME_DELAY(T=0.2, initial input 0, buffer 1024)
//   MUX(step, delay(step), held, delay(held)) -> TOWS_c "Y" on CLOCK_c(period 0.01, init 0)
//   the same MUX output also -> TOWS_c "Z" on CLOCK_c(period 1, init 0.495): one extra reading at
//   t = 0.495, in the middle of the 0.01 interval where the delayed step arrives.
//   (objs order: 0.1 clock, ..., 0.01 clock, 0.495 clock last)
// LSodar (tol(6)=0), hmax 1e-2, tf = 1.  The diagram has no continuous state.
// run from the repo root:  scilab-cli -nb -f tests/xcos/delay_of_step.sce -quit
// output: tests/xcos/delay_of_step.csv, columns reader, t, step, delay_step, held, delay_held
//   reader = 0: TOWS_c "Y" (0.01 clock, t = 0, 0.01, ..., 0.99); reader = 1: TOWS_c "Z" (the single t = 0.495 row)
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("delay_of_step.sce");
exec(here + "xcos_helpers.sci", -1);

scs_m = xh_diagram(1, 0, 1e-2);
[scs_m, c1] = xh_add(scs_m, xh_clock(0.1, 0));
[scs_m, st] = xh_add(scs_m, xh_step(0.3, 0, 1));
[scs_m, s1] = xh_add(scs_m, xh_split(2));
[scs_m, d1] = xh_add(scs_m, xh_delay(0.2, 0, 1024));
[scs_m, tm] = xh_add(scs_m, xh_time());
[scs_m, sh] = xh_add(scs_m, xh_samphold());
[scs_m, s2] = xh_add(scs_m, xh_split(2));
[scs_m, d2] = xh_add(scs_m, xh_delay(0.2, 0, 1024));
[scs_m, mx] = xh_add(scs_m, xh_mux(4));
[scs_m, sm] = xh_add(scs_m, xh_split(2));
[scs_m, wy] = xh_add(scs_m, xh_tows(200, "Y"));
[scs_m, wz] = xh_add(scs_m, xh_tows(10, "Z"));
[scs_m, c2] = xh_add(scs_m, xh_clock(0.01, 0));
[scs_m, c3] = xh_add(scs_m, xh_clock(1, 0.495));
scs_m = xh_link(scs_m, st, 1, s1, 1);
scs_m = xh_link(scs_m, s1, 1, mx, 1);
scs_m = xh_link(scs_m, s1, 2, d1, 1);
scs_m = xh_link(scs_m, d1, 1, mx, 2);
scs_m = xh_link(scs_m, tm, 1, sh, 1);
scs_m = xh_link(scs_m, sh, 1, s2, 1);
scs_m = xh_link(scs_m, s2, 1, mx, 3);
scs_m = xh_link(scs_m, s2, 2, d2, 1);
scs_m = xh_link(scs_m, d2, 1, mx, 4);
scs_m = xh_link(scs_m, mx, 1, sm, 1);
scs_m = xh_link(scs_m, sm, 1, wy, 1);
scs_m = xh_link(scs_m, sm, 2, wz, 1);
scs_m = xh_elink(scs_m, c1, 1, sh, 1);
scs_m = xh_elink(scs_m, c2, 1, wy, 1);
scs_m = xh_elink(scs_m, c3, 1, wz, 1);
Info = scicos_simulate(scs_m, list(), "nw");

t = Y.time; V = Y.values;
mprintf("n=%d t(1)=%g t($)=%.17g max|t-0.01j|=%g\n", size(t,1), t(1), t($), max(abs(t - 0.01*(0:size(t,1)-1)')));
for tt = [0.29 0.3 0.31 0.49 0.5 0.51 0.6 0.7]
    i = find(abs(t - tt) < 1e-9);
    mprintf("t=%.17g  step=%.17g delay_step=%.17g  held=%.17g delay_held=%.17g\n", t(i), V(i,1), V(i,2), V(i,3), V(i,4));
end
mprintf("reader Z: t=%.17g  step=%.17g delay_step=%.17g  held=%.17g delay_held=%.17g\n", Z.time, Z.values);
xh_write([zeros(t), t, V; 1, Z.time, Z.values], here + "delay_of_step.csv", ..
    "reader,t,step,delay_step,held,delay_held   (STEP_FUNCTION 0->1 at 0.3 and SAMPHOLD_m(TIME_f) on a 0.1 clock, each through TIME_DELAY(0.2, init 0, 1024); logged on a 0.01 clock (reader 0) and once at t=0.495 (reader 1))");
