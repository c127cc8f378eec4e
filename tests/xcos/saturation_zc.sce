// Case f "saturation_zc": integral of a saturated sine, SATURATION zero crossing on vs off.
//   GENSIN_f(M=2, F=2*%pi, P=0) -> SATURATION(upper 1, lower -1, zero crossing zc) -> INTEGRAL_m(x0 = 0)
//   MUX(SATURATION out, INTEGRAL_m out) -> TOWS_c "Y" on CLOCK_c(period 0.01, init 0)
// run 1: zc = 1 (on), run 2: zc = 0 (off), LSodar (tol(6)=0), hmax 1e-2, atol = rtol = 1e-6 (defaults), tf = 2.
// runs 3, 4: the same with atol = rtol = 1e-10 (to separate solver error from the zero-crossing effect).
// run from the repo root:  scilab-cli -nb -f tests/xcos/saturation_zc.sce -quit
// output: tests/xcos/saturation_zc.csv, columns t, sat_zc_on, int_zc_on, sat_zc_off, int_zc_off,
//   int_zc_on_tol1e-10, int_zc_off_tol1e-10
// exact: I(t) = int_0^t sat(2 sin(2 pi s)) ds, piecewise closed form in sat_exact() below
//   (|2 sin| > 1 on (1/12, 5/12) and (7/12, 11/12) of each period).
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("saturation_zc.sce");
exec(here + "xcos_helpers.sci", -1);

function I = sat_exact(t)
    s = t - floor(t); I = zeros(t);
    F1 = (1 - cos(%pi/6))/%pi;  F5 = F1 + 1/3;
    for i = 1:size(t, "*")
        x = s(i);
        if x <= 1/12 then
            I(i) = (1 - cos(2*%pi*x))/%pi;
        elseif x <= 5/12 then
            I(i) = F1 + (x - 1/12);
        elseif x <= 7/12 then
            I(i) = F5 + (cos(5*%pi/6) - cos(2*%pi*x))/%pi;
        elseif x <= 11/12 then
            I(i) = F5 - (x - 7/12);
        else
            I(i) = F1 + (cos(11*%pi/6) - cos(2*%pi*x))/%pi;
        end
    end
endfunction

function scs_m = build(zc, tol)
    scs_m = xh_diagram(2, 0, 1e-2);
    scs_m.props.tol(1:2) = [tol; tol];
    [scs_m, gs] = xh_add(scs_m, xh_gensin(2, 2*%pi, 0, "2", "2*%pi", "0"));
    [scs_m, sa] = xh_add(scs_m, xh_saturation(1, -1, zc));
    [scs_m, sp] = xh_add(scs_m, xh_split(2));
    [scs_m, ig] = xh_add(scs_m, xh_integral(0, 0, 0, 1, -1));
    [scs_m, mx] = xh_add(scs_m, xh_mux(2));
    [scs_m, wy] = xh_add(scs_m, xh_tows(300, "Y"));
    [scs_m, ck] = xh_add(scs_m, xh_clock(0.01, 0));
    scs_m = xh_link(scs_m, gs, 1, sa, 1);
    scs_m = xh_link(scs_m, sa, 1, sp, 1);
    scs_m = xh_link(scs_m, sp, 1, mx, 1);
    scs_m = xh_link(scs_m, sp, 2, ig, 1);
    scs_m = xh_link(scs_m, ig, 1, mx, 2);
    scs_m = xh_link(scs_m, mx, 1, wy, 1);
    scs_m = xh_elink(scs_m, ck, 1, wy, 1);
endfunction

scs_m = build(1, 1e-6);  Info = scicos_simulate(scs_m, list(), "nw"); Yon = Y; clear Y;
scs_m = build(0, 1e-6);  Info = scicos_simulate(scs_m, list(), "nw"); Yoff = Y; clear Y;
scs_m = build(1, 1e-10); Info = scicos_simulate(scs_m, list(), "nw"); Yon2 = Y; clear Y;
scs_m = build(0, 1e-10); Info = scicos_simulate(scs_m, list(), "nw"); Yoff2 = Y;

t = Yon.time; ex = sat_exact(t); sx = max(-1, min(1, 2*sin(2*%pi*t)));
mprintf("n=%d t(1)=%g t($)=%.17g  max|t_on - t_off| = %g\n", size(t,1), t(1), t($), max(abs(Yoff.time - t)));
mprintf("zc on : max|sat - exact| = %g  max|int - exact| = %g  int(t=1.99)=%.17g\n", max(abs(Yon.values(:,1)-sx)), max(abs(Yon.values(:,2)-ex)), Yon.values($,2));
mprintf("zc off: max|sat - exact| = %g  max|int - exact| = %g  int(t=1.99)=%.17g\n", max(abs(Yoff.values(:,1)-sx)), max(abs(Yoff.values(:,2)-ex)), Yoff.values($,2));
mprintf("tol 1e-10: zc on max|int - exact| = %g ; zc off max|int - exact| = %g\n", max(abs(Yon2.values(:,2)-ex)), max(abs(Yoff2.values(:,2)-ex)));
mprintf("max|int_on - int_off| = %g ; exact I(1.99) = %.17g\n", max(abs(Yon.values(:,2)-Yoff.values(:,2))), ex($));
xh_write([t, Yon.values, Yoff.values, Yon2.values(:,2), Yoff2.values(:,2)], here + "saturation_zc.csv", ..
    "t,sat_zc_on,int_zc_on,sat_zc_off,int_zc_off,int_zc_on_tol1e-10,int_zc_off_tol1e-10   (SATURATION(1,-1) of 2*sin(2*pi*t) and its INTEGRAL_m, zero crossing on / off; 0.01 clock; LSodar hmax=1e-2, rtol=atol=1e-6 except the last two columns: 1e-10)");
