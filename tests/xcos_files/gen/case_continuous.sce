// continuous: transfer function, state space, integrators (one with saturation, of a constant)
exec("gen/lib.sce", -1);
scs_m = new_diagram(3.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "2"; "0"]);
[scs_m, tf] = add(scs_m, CLR("define"), ["2*s+1"; "s^2+3*s+2"]);
[scs_m, ss] = add(scs_m, CLSS("define"), ["[0 1;-2 -3]"; "[0;1]"; "[1 0]"; "0"; "[0.5;0]"]);
[scs_m, i1] = add(scs_m, INTEGRAL_f("define"), ["1"]);
[scs_m, i2] = add(scs_m, INTEGRAL_m("define"), ["0"; "0"; "1"; "0.5"; "-1"]);
[scs_m, k1] = add(scs_m, CONST_m("define"), ["1"]);
[scs_m, m] = add(scs_m, MUX("define"), ["4"]);
scs_m = fan(scs_m, sn, 1, [tf 1; ss 1; i1 1]);
scs_m = lnk(scs_m, k1, 1, i2, 1);
objs = [tf ss i1 i2];
for i = 1:size(objs, "*"); scs_m = lnk(scs_m, objs(i), 1, m, i); end
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "continuous");
