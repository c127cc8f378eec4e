// recording on several clocks: TOWS_c "Y" on CLOCK_c(0.01) records an integral, TOWS_c "Z"
// on CLOCK_c(0.03, 0.005) a sample-hold of a sine driven by that clock (two_clocks.Z.csv)
exec("gen/lib.sce", -1);
scs_m = new_diagram(1.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "4"; "0"]);
[scs_m, it] = add(scs_m, INTEGRAL_f("define"), ["0"]);
[scs_m, sh] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, tz] = add(scs_m, TOWS_c("define"), ["1000"; "Z"; "0"]);
[scs_m, cz] = add(scs_m, clock_c(0.03, 0.005));
scs_m = fan(scs_m, sn, 1, [it 1; sh 1]);
scs_m = lnk(scs_m, sh, 1, tz, 1);
scs_m = efan(scs_m, cz, 1, [sh 1; tz 1]);
scs_m = record_y(scs_m, it, 1, 0.01, 1000);
finish(scs_m, "two_clocks", ["Z"]);
