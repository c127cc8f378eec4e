// Case d "integrator_of_held": integral of a sample-and-held ramp.
//   TIME_f -> SAMPHOLD_m (CLOCK_c period 0.1, init 0) -> INTEGRAL_m (x0 = 0, no reinit, no saturation)
//   MUX(SAMPHOLD_m out, INTEGRAL_m out) -> TOWS_c "Y" on a second CLOCK_c (period 0.05, init 0)
//   (the 0.1 clock is objs(1), before the 0.05 clock)
// LSodar (tol(6)=0), hmax 1e-2, tf = 1.
// run from the repo root:  scilab-cli -nb -f tests/xcos/integrator_of_held.sce -quit
// output: tests/xcos/integrator_of_held.csv, columns t, held, integral
// exact: held(t) = 0.1*k on [0.1k, 0.1(k+1)), integral(t) = 0.005*k*(k-1) + 0.1*k*(t - 0.1*k)
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("integrator_of_held.sce");
exec(here + "xcos_helpers.sci", -1);

scs_m = xh_diagram(1, 0, 1e-2);
[scs_m, c1] = xh_add(scs_m, xh_clock(0.1, 0));
[scs_m, tm] = xh_add(scs_m, xh_time());
[scs_m, sh] = xh_add(scs_m, xh_samphold());
[scs_m, sp] = xh_add(scs_m, xh_split(2));
[scs_m, ig] = xh_add(scs_m, xh_integral(0, 0, 0, 1, -1));
[scs_m, mx] = xh_add(scs_m, xh_mux(2));
[scs_m, wy] = xh_add(scs_m, xh_tows(100, "Y"));
[scs_m, c2] = xh_add(scs_m, xh_clock(0.05, 0));
scs_m = xh_link(scs_m, tm, 1, sh, 1);
scs_m = xh_link(scs_m, sh, 1, sp, 1);
scs_m = xh_link(scs_m, sp, 1, mx, 1);
scs_m = xh_link(scs_m, sp, 2, ig, 1);
scs_m = xh_link(scs_m, ig, 1, mx, 2);
scs_m = xh_link(scs_m, mx, 1, wy, 1);
scs_m = xh_elink(scs_m, c1, 1, sh, 1);
scs_m = xh_elink(scs_m, c2, 1, wy, 1);
Info = scicos_simulate(scs_m, list(), "nw");

t = Y.time; j = (0:size(t,1)-1)'; k = floor(j/2);
held_x = 0.1*k; int_x = 0.005*k.*(k-1) + 0.1*k.*(t - 0.1*k);
mprintf("n=%d t(1)=%g t($)=%.17g  max|t - 0.05j| = %g\n", size(t,1), t(1), t($), max(abs(t - 0.05*j)));
mprintf("max|held - 0.1*floor(t/0.1)| = %g   max|integral - exact| = %g (at t=%g)\n", ..
    max(abs(Y.values(:,1) - held_x)), max(abs(Y.values(:,2) - int_x)), t(find(abs(Y.values(:,2)-int_x) == max(abs(Y.values(:,2)-int_x)), 1)));
xh_write([t, Y.values], here + "integrator_of_held.csv", ..
    "t,held,integral   (held = SAMPHOLD_m(TIME_f) on a 0.1 clock, integral = INTEGRAL_m(held), logged on a 0.05 clock)");
