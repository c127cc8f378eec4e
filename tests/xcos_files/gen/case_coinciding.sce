// semantics: a SampleCLK whose ticks coincide with the recording clock's at t = 0.05 + 0.1 k
// (Xcos runs the two clocks' events one after the other; docs/semantics.md)
exec("gen/lib.sce", -1);
scs_m = new_diagram(1.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "1"; "0"]);
[scs_m, ck] = add(scs_m, SampleCLK("define"), ["0.1"; "0.05"]);
[scs_m, sh] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
scs_m = lnk(scs_m, sn, 1, sh, 1);
scs_m = elnk(scs_m, ck, 1, sh, 1);
scs_m = record_y(scs_m, sh, 1, 0.01, 1000);
finish(scs_m, "coinciding");
