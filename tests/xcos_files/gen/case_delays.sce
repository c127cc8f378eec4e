// delays of a continuous signal: a fixed and a variable (input) delay
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "2"; "0"]);
[scs_m, td] = add(scs_m, TIME_DELAY("define"), ["0.1"; "0"; "1024"]);
[scs_m, vd] = add(scs_m, VARIABLE_DELAY("define"), ["0.5"; "0"; "1024"]);
[scs_m, c] = add(scs_m, CONST_m("define"), ["0.2"]);
[scs_m, m] = add(scs_m, MUX("define"), ["2"]);
scs_m = fan(scs_m, sn, 1, [td 1; vd 1]);
scs_m = lnk(scs_m, c, 1, vd, 2);
scs_m = lnk(scs_m, td, 1, m, 1);
scs_m = lnk(scs_m, vd, 1, m, 2);
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "delays");
