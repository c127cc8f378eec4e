// Case g "integral_limits": INTEGRAL_m with saturation (limits as zero-crossing surfaces).
//   y1 = INTEGRAL_m(x0 0, reinit 0, saturation 1, upper 0.5, lower -1) of CONST_m(1)
//   y2 = SUMMATION(signs [1;-1]) of (y1, CONST_m(0.25))      = y1 - 0.25
//   y3 = INTEGRAL_m(x0 0, no saturation) of y2               (the clamped value propagates)
//   y4 = INTEGRAL_m(x0 0, saturation, upper 0.5, lower -1) of STEP_FUNCTION(step time 0.7, initial 1, final -1)
//        (leaves the upper limit at t = 0.7: no wind-up)
//   y5 = INTEGRAL_m(x0 0, saturation, upper 0.5, lower -1) of CONST_m(-2)   (lower limit)
//   MUX(y1..y5) -> TOWS_c "Y" on CLOCK_c(period 0.05, init 0)
// LSodar (tol(6)=0), hmax 1e-2, tf = 1.
// run from the repo root:  scilab-cli -nb -f tests/xcos/integral_limits.sce -quit
// output: tests/xcos/integral_limits.csv, columns t, y1, y2, y3, y4, y5
// exact: y1 = min(t,0.5); y2 = y1-0.25; y3 = t^2/2-t/4 (t<=0.5), (t-0.5)/4 (t>0.5);
//        y4 = min(t,0.5) (t<=0.7), 0.5-(t-0.7) (t>0.7); y5 = max(-2t,-1)
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("integral_limits.sce");
exec(here + "xcos_helpers.sci", -1);

scs_m = xh_diagram(1, 0, 1e-2);
[scs_m, k1] = xh_add(scs_m, xh_const(1));
[scs_m, i1] = xh_add(scs_m, xh_integral(0, 0, 1, 0.5, -1));
[scs_m, s1] = xh_add(scs_m, xh_split(2));
[scs_m, kq] = xh_add(scs_m, xh_const(0.25));
[scs_m, sm] = xh_add(scs_m, xh_sum2(1, -1));
[scs_m, s2] = xh_add(scs_m, xh_split(2));
[scs_m, i3] = xh_add(scs_m, xh_integral(0, 0, 0, 1, -1));
[scs_m, st] = xh_add(scs_m, xh_step(0.7, 1, -1));
[scs_m, i4] = xh_add(scs_m, xh_integral(0, 0, 1, 0.5, -1));
[scs_m, k5] = xh_add(scs_m, xh_const(-2));
[scs_m, i5] = xh_add(scs_m, xh_integral(0, 0, 1, 0.5, -1));
[scs_m, mx] = xh_add(scs_m, xh_mux(5));
[scs_m, wy] = xh_add(scs_m, xh_tows(100, "Y"));
[scs_m, ck] = xh_add(scs_m, xh_clock(0.05, 0));
scs_m = xh_link(scs_m, k1, 1, i1, 1);
scs_m = xh_link(scs_m, i1, 1, s1, 1);
scs_m = xh_link(scs_m, s1, 1, mx, 1);
scs_m = xh_link(scs_m, s1, 2, sm, 1);
scs_m = xh_link(scs_m, kq, 1, sm, 2);
scs_m = xh_link(scs_m, sm, 1, s2, 1);
scs_m = xh_link(scs_m, s2, 1, mx, 2);
scs_m = xh_link(scs_m, s2, 2, i3, 1);
scs_m = xh_link(scs_m, i3, 1, mx, 3);
scs_m = xh_link(scs_m, st, 1, i4, 1);
scs_m = xh_link(scs_m, i4, 1, mx, 4);
scs_m = xh_link(scs_m, k5, 1, i5, 1);
scs_m = xh_link(scs_m, i5, 1, mx, 5);
scs_m = xh_link(scs_m, mx, 1, wy, 1);
scs_m = xh_elink(scs_m, ck, 1, wy, 1);
Info = scicos_simulate(scs_m, list(), "nw");

t = Y.time; V = Y.values;
y1 = min(t, 0.5); y2 = y1 - 0.25;
y3 = (t.^2/2 - t/4).*(t <= 0.5) + ((t - 0.5)/4).*(t > 0.5);
y4 = min(t, 0.5).*(t <= 0.7) + (0.5 - (t - 0.7)).*(t > 0.7);
y5 = max(-2*t, -1);
X = [y1 y2 y3 y4 y5];
mprintf("n=%d t(1)=%g t($)=%.17g\n", size(t,1), t(1), t($));
for c = 1:5
    mprintf("y%d: max|xcos - exact| = %g\n", c, max(abs(V(:,c) - X(:,c))));
end
mprintf("max y1 = %.17g  min y5 = %.17g\n", max(V(:,1)), min(V(:,5)));
xh_write([t, V], here + "integral_limits.csv", ..
    "t,y1,y2,y3,y4,y5   (y1 = sat. INTEGRAL_m(1) in [-1,0.5]; y2 = y1-0.25; y3 = INTEGRAL_m(y2); y4 = sat. INTEGRAL_m(step 1->-1 at 0.7); y5 = sat. INTEGRAL_m(-2); 0.05 clock)");
