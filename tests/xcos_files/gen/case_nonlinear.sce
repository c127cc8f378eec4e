// nonlinear: saturation, dead band, relational, logical, switch, each integrated so that their
// switching instants (zero crossings) matter
exec("gen/lib.sce", -1);
scs_m = new_diagram(3.005);
scs_m.props.context = ["thr = 0.2"];
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "3"; "0"]);
[scs_m, c] = add(scs_m, CONST_m("define"), ["thr"]);
[scs_m, sa] = add(scs_m, SATURATION("define"), ["0.5"; "-0.3"; "1"]);
[scs_m, db] = add(scs_m, DEADBAND("define"), ["0.5"; "-0.4"; "1"]);
[scs_m, ro] = add(scs_m, RELATIONALOP("define"), ["2"; "1"]);
[scs_m, lo] = add(scs_m, LOGICAL_OP("define"), ["2"; "1"]);
[scs_m, sw] = add(scs_m, SWITCH2_m("define"), ["1"; "0"; "0.1"; "1"]);
[scs_m, m1] = add(scs_m, MUX("define"), ["5"]);
[scs_m, it] = add(scs_m, INTEGRAL_m("define"), ["[0;0;0;0;0]"; "0"; "0"; "1"; "-1"]);
[scs_m, m2] = add(scs_m, MUX("define"), ["2"]);
scs_m = fan(scs_m, sn, 1, [sa 1; db 1; ro 1; lo 1; sw 2]);
scs_m = fan(scs_m, c, 1, [ro 2; lo 2; sw 1; sw 3]);
objs = [sa db ro lo sw];
for i = 1:size(objs, "*"); scs_m = lnk(scs_m, objs(i), 1, m1, i); end
scs_m = fan(scs_m, m1, 1, [it 1; m2 1]);
scs_m = lnk(scs_m, it, 1, m2, 2);
scs_m = record_y(scs_m, m2, 1, 0.01, 1000);
finish(scs_m, "nonlinear");
