// semantics: a variable delay whose delay input is held, changed at the recording clock's
// ticks: y = u(t - d) with u = t, d = 0.02 + 0.1 * (held t) (docs/semantics.md)
exec("gen/lib.sce", -1);
scs_m = new_diagram(1.005);
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, ex] = add(scs_m, EXPRESSION("define"), ["1"; "0.02+0.1*u1"; "0"]);
[scs_m, sh] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, vd] = add(scs_m, VARIABLE_DELAY("define"), ["1"; "0"; "1024"]);
[scs_m, m] = add(scs_m, MUX("define"), ["2"]);
[scs_m, t] = add(scs_m, TOWS_c("define"), ["1000"; "Y"; "0"]);
[scs_m, c] = add(scs_m, clock_c(0.1, 0));
scs_m = fan(scs_m, tm, 1, [ex 1; vd 1]);
scs_m = lnk(scs_m, ex, 1, sh, 1);
scs_m = fan(scs_m, sh, 1, [vd 2; m 2]);
scs_m = lnk(scs_m, vd, 1, m, 1);
scs_m = lnk(scs_m, m, 1, t, 1);
scs_m = efan(scs_m, c, 1, [sh 1; t 1]);
finish(scs_m, "vardelay_events");
