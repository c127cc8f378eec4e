// event sources: a one-shot EVTGEN_f, an EVTDLY_c fed back to itself (a clock), an EVTDLY_c
// delaying a SampleCLK; each drives a sample-hold (no tick on the recording clock's grid)
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "3"; "0"]);
[scs_m, eg] = add(scs_m, EVTGEN_f("define"), ["0.505"]);
[scs_m, h1] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, ed] = add(scs_m, EVTDLY_c("define"), ["0.07"; "0.013"]);
[scs_m, ks] = add(scs_m, CLKSPLIT_f("define"));
[scs_m, h2] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, ck] = add(scs_m, SampleCLK("define"), ["0.1"; "0.005"]);
[scs_m, e2] = add(scs_m, EVTDLY_c("define"), ["0.02"; "-1"]);
[scs_m, h3] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, m] = add(scs_m, MUX("define"), ["3"]);
scs_m = fan(scs_m, tm, 1, [h1 1; h3 1]);
scs_m = lnk(scs_m, sn, 1, h2, 1);
scs_m = elnk(scs_m, eg, 1, h1, 1);
scs_m = elnk(scs_m, ed, 1, ks, 1);
scs_m = elnk(scs_m, ks, 1, ed, 1);
scs_m = elnk(scs_m, ks, 2, h2, 1);
scs_m = elnk(scs_m, ck, 1, e2, 1);
scs_m = elnk(scs_m, e2, 1, h3, 1);
scs_m = lnk(scs_m, h1, 1, m, 1); scs_m = lnk(scs_m, h2, 1, m, 2); scs_m = lnk(scs_m, h3, 1, m, 3);
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "events");
