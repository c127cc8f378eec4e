// sources: constants, time, ramp, step, sine (the step and the ramp's kink fall on ticks)
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
[scs_m, c1] = add(scs_m, CONST("define"), ["-1.5"]);
[scs_m, c2] = add(scs_m, CONST_f("define"), ["3"]);
[scs_m, c3] = add(scs_m, CONST_m("define"), ["[1;2]"]);
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, rp] = add(scs_m, RAMP("define"), ["2"; "0.5"; "1"]);
[scs_m, st] = add(scs_m, STEP_FUNCTION("define"));
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["2"; "3"; "0.5"]);
[scs_m, m] = add(scs_m, MUX("define"), ["7"]);
objs = [c1 c2 c3 tm rp st sn];
for i = 1:size(objs, "*"); scs_m = lnk(scs_m, objs(i), 1, m, i); end
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "sources");
