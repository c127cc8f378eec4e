// discrete: a SampleCLK (ticks between the recording clock's) drives a sample-hold; an
// integrator re-initialised by a second clock; a DEMUX
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "5"; "0.2"]);
[scs_m, ck] = add(scs_m, SampleCLK("define"), ["0.05"; "0.025"]);
[scs_m, sh] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, c0] = add(scs_m, CONST_m("define"), ["[-1;1]"]);
[scs_m, dm] = add(scs_m, DEMUX("define"), ["2"]);
[scs_m, it] = add(scs_m, INTEGRAL_m("define"), ["0"; "1"; "0"; "1"; "-1"]);
[scs_m, ck2] = add(scs_m, SampleCLK("define"), ["0.5"; "0.255"]);
[scs_m, m] = add(scs_m, MUX("define"), ["3"]);
scs_m = fan(scs_m, sn, 1, [sh 1; it 1]);
scs_m = elnk(scs_m, ck, 1, sh, 1);
scs_m = lnk(scs_m, c0, 1, dm, 1);
scs_m = lnk(scs_m, dm, 1, it, 2);
scs_m = elnk(scs_m, ck2, 1, it, 1);
scs_m = lnk(scs_m, sh, 1, m, 1);
scs_m = lnk(scs_m, it, 1, m, 2);
scs_m = lnk(scs_m, dm, 2, m, 3);
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "discrete");
