// event coincidence: a CLOCK_c(0.1) drives both inputs of an ANDLOG_f (always together), and
// with a freq_div (ratio 2) of itself a second ANDLOG_f and an ANDBLK (together every other
// tick); a second, independent CLOCK_c(0.1) and the first drive a third ANDLOG_f (separate
// events in Xcos, though at the same times); the ANDBLK's events sample TIME_f. Recorded on
// the first clock.
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
scs_m = new_diagram(1.05);
[scs_m, ck] = add(scs_m, clock_c(0.1, 0));
[scs_m, c2] = add(scs_m, clock_c(0.1, 0));
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, fd] = add(scs_m, set_inner(freq_div("define"), "Modulo_Count", ["0"; "2"]));
[scs_m, a1] = add(scs_m, ANDLOG_f("define"));
[scs_m, a2] = add(scs_m, ANDLOG_f("define"));
[scs_m, a3] = add(scs_m, ANDLOG_f("define"));
[scs_m, ab] = add(scs_m, ANDBLK("define"));
[scs_m, h] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, m] = add(scs_m, mux(4));
[scs_m, t] = add(scs_m, TOWS_c("define"), ["100"; "Y"; "0"]);
scs_m = lnk(scs_m, tm, 1, h, 1);
scs_m = lnk(scs_m, a1, 1, m, 1); scs_m = lnk(scs_m, a2, 1, m, 2);
scs_m = lnk(scs_m, a3, 1, m, 3); scs_m = lnk(scs_m, h, 1, m, 4);
scs_m = lnk(scs_m, m, 1, t, 1);
scs_m = efan(scs_m, ck, 1, [t 1; a1 1; a1 2; fd 1; a2 1; ab 1; a3 1]);
scs_m = efan(scs_m, fd, 1, [a2 2; ab 2]);
scs_m = elnk(scs_m, ab, 1, h, 1);
scs_m = elnk(scs_m, c2, 1, a3, 2);
finish(scs_m, "ev_and");
