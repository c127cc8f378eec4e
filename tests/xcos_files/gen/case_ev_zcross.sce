// events at zero crossings: x = integral of cos(3t) (= sin(3t)/3, a continuous state) feeds a
// NEGTOPOS_f, a POSTONEG_f and a ZCROSS_f, each sampling TIME_f at its events; the
// NEGTOPOS_f's events also go through an EVTVARDLY of 0.2 (a CONST_m) and the POSTONEG_f's
// sample x itself; an ENDBLK ends the run at 2.5 (tf = 4). Columns: the three crossing
// times, the delayed one, x at the falling crossings, the time of either crossing joined by a
// CLKSOM_f.
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
scs_m = new_diagram(4);
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, cs] = add(scs_m, GENSIN_f("define"), ["1"; "3"; "%pi/2"]);
[scs_m, ig] = add(scs_m, INTEGRAL_m("define"), ["0"; "0"; "0"; "1"; "-1"]);
[scs_m, np] = add(scs_m, NEGTOPOS_f("define"));
[scs_m, pn] = add(scs_m, POSTONEG_f("define"));
[scs_m, zc] = add(scs_m, ZCROSS_f("define"), ["1"]);
[scs_m, c2] = add(scs_m, CONST_m("define"), ["0.2"]);
[scs_m, vd] = add(scs_m, EVTVARDLY("define"), ["-1"]);
[scs_m, en] = add(scs_m, set_inner(ENDBLK("define"), "END_c", ["2.5"]));
[scs_m, so] = add(scs_m, CLKSOM_f("define"));
n = 6;
h = zeros(1, n);
for k = 1:n
  [scs_m, h(k)] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
end
[scs_m, m] = add(scs_m, mux(n));
scs_m = fan(scs_m, tm, 1, [h([1:4 6])' ones(5, 1)]);
scs_m = lnk(scs_m, cs, 1, ig, 1);
scs_m = fan(scs_m, ig, 1, [np 1; pn 1; zc 1; h(5) 1]);
scs_m = lnk(scs_m, c2, 1, vd, 1);
for k = 1:n
  scs_m = lnk(scs_m, h(k), 1, m, k);
end
scs_m = efan(scs_m, np, 1, [h(1) 1; vd 1; so 1]);
scs_m = efan(scs_m, pn, 1, [h(2) 1; h(5) 1; so 2]);
scs_m = elnk(scs_m, so, 1, h(6), 1);
scs_m = elnk(scs_m, zc, 1, h(3), 1);
scs_m = elnk(scs_m, vd, 1, h(4), 1);
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "ev_zcross");
