// Case b "clock_edges": which CLOCK_c ticks does a TOWS_c record?
//   CLOCK_c(period 0.1, init 0)    -> TOWS_c "A" logging TIME_f
//   CLOCK_c(period 0.1, init 0.05) -> TOWS_c "B" logging TIME_f
// run 1: tf = 1.0 ; run 2: tf = 1.05 (so t = 1.0 is no longer the final time)
// LSodar (tol(6)=0), hmax 1e-2.
// run from the repo root:  scilab-cli -nb -f tests/xcos/clock_edges.sce -quit
// output: tests/xcos/clock_edges.csv, columns run, clock_t0, t, time_f
//   (one row per recorded tick; `t` is TOWS_c's time stamp, `time_f` the TIME_f value logged)
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("clock_edges.sce");
exec(here + "xcos_helpers.sci", -1);

tfs = [1.0, 1.05];
R = [];
for run = 1:2
    scs_m = xh_diagram(tfs(run), 0, 1e-2);
    [scs_m, c0] = xh_add(scs_m, xh_clock(0.1, 0));
    [scs_m, c5] = xh_add(scs_m, xh_clock(0.1, 0.05));
    [scs_m, t0] = xh_add(scs_m, xh_time());
    [scs_m, t5] = xh_add(scs_m, xh_time());
    [scs_m, wa] = xh_add(scs_m, xh_tows(1000, "A"));
    [scs_m, wb] = xh_add(scs_m, xh_tows(1000, "B"));
    scs_m = xh_link(scs_m, t0, 1, wa, 1);
    scs_m = xh_link(scs_m, t5, 1, wb, 1);
    scs_m = xh_elink(scs_m, c0, 1, wa, 1);
    scs_m = xh_elink(scs_m, c5, 1, wb, 1);
    clear A B;
    Info = scicos_simulate(scs_m, list(), "nw");
    R = [R; run*ones(A.time), 0*A.time, A.time, A.values; run*ones(B.time), 0.05+0*B.time, B.time, B.values];
    mprintf("run %d tf=%g: clock t0=0   : n=%d first t=%.17g last t=%.17g  max|t-k*0.1|=%g  max|time_f-t|=%g\n", ..
        run, tfs(run), size(A.time,1), A.time(1), A.time($), max(abs(A.time - 0.1*(0:size(A.time,1)-1)')), max(abs(A.values-A.time)));
    mprintf("run %d tf=%g: clock t0=0.05: n=%d first t=%.17g last t=%.17g  max|t-(0.05+k*0.1)|=%g\n", ..
        run, tfs(run), size(B.time,1), B.time(1), B.time($), max(abs(B.time - (0.05+0.1*(0:size(B.time,1)-1)'))));
    mprintf("   A.time = %s\n", strcat(msprintf("%.17g\n", A.time), " "));
end
xh_write(R, here + "clock_edges.csv", "run,clock_t0,t,time_f   (run 1: tf=1.0, run 2: tf=1.05; CLOCK_c period 0.1)");
