// blocks whose dialog or form needs the model: a DOLLAR_m in its inheriting form (no event
// input) after a sample-hold of t on a CLOCK_c(0.1); a CLSS_f whose matrices
// are written with eye() (the translator reads its model instead); a SWITCH_f (2 inputs,
// the second connected) and a SELF_SWITCH as defined (open: 0); MIN_f and MAX_f of
// [sin 3t; 0.2]; recorded on a CLOCK_c(0.05).
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
scs_m = new_diagram(1);
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, ck] = add(scs_m, clock_c(0.1, 0));
[scs_m, h] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
d1b = DOLLAR_m("define"); d1b.model.evtin = []; d1b.graphics.pein = [];
[scs_m, d1] = add(scs_m, d1b, ["0.5"; "1"]);
[scs_m, cl] = add(scs_m, CLSS_f("define"), ["-2*eye(2,2)"; "[1;1]"; "[1 2]"; "0"; "[0.5;0]"]);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "3"; "0"]);
[scs_m, sw] = add(scs_m, SWITCH_f("define"), ["2"; "2"]);
[scs_m, ss] = add(scs_m, SELF_SWITCH("define"));
[scs_m, c3] = add(scs_m, CONST_m("define"), ["3"]);
[scs_m, c2] = add(scs_m, CONST_m("define"), ["0.2"]);
[scs_m, mx2] = add(scs_m, mux(2));
[scs_m, mn] = add(scs_m, MIN_f("define"), ["2"]);
[scs_m, mxb] = add(scs_m, MAX_f("define"), ["2"]);
[scs_m, m] = add(scs_m, mux(6));
scs_m = lnk(scs_m, tm, 1, h, 1);
scs_m = lnk(scs_m, h, 1, d1, 1);
scs_m = fan(scs_m, sn, 1, [cl 1; sw 1; ss 1; mx2 1]);
scs_m = lnk(scs_m, c2, 1, mx2, 2);
scs_m = fan(scs_m, mx2, 1, [mn 1; mxb 1]);
scs_m = lnk(scs_m, mn, 1, m, 5); scs_m = lnk(scs_m, mxb, 1, m, 6);
scs_m = lnk(scs_m, c3, 1, sw, 2);
scs_m = lnk(scs_m, sw, 1, m, 3); scs_m = lnk(scs_m, ss, 1, m, 4);
scs_m = lnk(scs_m, d1, 1, m, 1); scs_m = lnk(scs_m, cl, 1, m, 2);
scs_m = elnk(scs_m, ck, 1, h, 1);
scs_m = record_y(scs_m, m, 1, 0.05, 1000);
finish(scs_m, "pal_misc");
