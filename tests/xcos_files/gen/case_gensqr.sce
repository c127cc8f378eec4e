// GENSQR_f: a square wave of amplitude 2.5 flipped by a SampleCLK (ticks off the recording
// clock's grid), recorded directly (its output before the first tick is the amplitude)
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
[scs_m, ck] = add(scs_m, SampleCLK("define"), ["0.1"; "0.035"]);
[scs_m, g1] = add(scs_m, GENSQR_f("define"), ["2.5"]);
scs_m = elnk(scs_m, ck, 1, g1, 1);
scs_m = record_y(scs_m, g1, 1, 0.01, 1000);
finish(scs_m, "gensqr");
