// random sources and lookup tables, recorded on a CLOCK_c(0.05): RAND_m uniform (A [0;10],
// B [1;2], seed 3) and normal (1, 0.5, seed 7), RAND_f uniform (0, 1, seed 5), all on a
// CLOCK_c(0.1); CURV_f (its default curve); LOOKUP_f (its default table) of 3 sin 2t;
// INTRPLBLK_f ([0;1;2], [0;2;1]) of t (extrapolated after 2); Sigbuilder steps
// ([0;0.4;1;1.7], [1;3;-2;0.5]) and linear, periodic ([0;0.5;1.2], [0;2;-1]).
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
scs_m = new_diagram(3);
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, s2] = add(scs_m, GENSIN_f("define"), ["3"; "2"; "0"]);
[scs_m, ck] = add(scs_m, clock_c(0.1, 0));
[scs_m, r1] = add(scs_m, RAND_m("define"), ["1"; "0"; "[0;10]"; "[1;2]"; "[3 0]"]);
[scs_m, r2] = add(scs_m, RAND_m("define"), ["1"; "1"; "1"; "0.5"; "[7 0]"]);
[scs_m, r3] = add(scs_m, RAND_f("define"), ["0"; "0"; "1"; "5"]);
[scs_m, cv] = add(scs_m, CURV_f("define"));
[scs_m, lk] = add(scs_m, LOOKUP_f("define"));
[scs_m, ip] = add(scs_m, INTRPLBLK_f("define"), ["[0;1;2]"; "[0;2;1]"]);
[scs_m, sb] = add(scs_m, set_inner(Sigbuilder("define"), "CURVE_c", ["0"; "[0;0.4;1;1.7]"; "[1;3;-2;0.5]"; "n"; "n"]));
[scs_m, sp] = add(scs_m, set_inner(Sigbuilder("define"), "CURVE_c", ["1"; "[0;0.5;1.2]"; "[0;2;-1]"; "y"; "n"]));
[scs_m, m] = add(scs_m, mux(9));
scs_m = efan(scs_m, ck, 1, [r1 1; r2 1; r3 1]);
scs_m = lnk(scs_m, r1, 1, m, 1); scs_m = lnk(scs_m, r2, 1, m, 2); scs_m = lnk(scs_m, r3, 1, m, 3);
scs_m = lnk(scs_m, cv, 1, m, 4);
scs_m = lnk(scs_m, s2, 1, lk, 1); scs_m = lnk(scs_m, lk, 1, m, 5);
scs_m = lnk(scs_m, tm, 1, ip, 1); scs_m = lnk(scs_m, ip, 1, m, 6);
scs_m = lnk(scs_m, sb, 1, m, 7); scs_m = lnk(scs_m, sp, 1, m, 8);
[scs_m, c2] = add(scs_m, CONST_m("define"), ["0"]);
scs_m = lnk(scs_m, c2, 1, m, 9);
scs_m = record_y(scs_m, m, 1, 0.05, 1000);
finish(scs_m, "pal_tables");
