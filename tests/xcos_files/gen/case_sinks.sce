// sinks: scopes and a display beside the TOWS_c (the same clock): they import as recorded signals
exec("gen/lib.sce", -1);
scs_m = new_diagram(1.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "2"; "0"]);
[scs_m, it] = add(scs_m, INTEGRAL_f("define"), ["0"]);
[scs_m, cs] = add(scs_m, CSCOPE("define"));
[scs_m, cm] = add(scs_m, CMSCOPE("define"));
[scs_m, af] = add(scs_m, AFFICH_m("define"));
[scs_m, t] = add(scs_m, TOWS_c("define"), ["1000"; "Y"; "0"]);
[scs_m, c] = add(scs_m, clock_c(0.01, 0));
scs_m = fan(scs_m, sn, 1, [it 1; cs 1; cm 1]);
scs_m = fan(scs_m, it, 1, [cm 2; af 1; t 1]);
scs_m = efan(scs_m, c, 1, [cs 1; cm 1; af 1; t 1]);
finish(scs_m, "sinks");
