// more functions on a positive signal u = 2 + sin t, and unit delays on their own clock
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "1"; "0"]);
[scs_m, c] = add(scs_m, CONST_m("define"), ["2"]);
[scs_m, s] = add(scs_m, SUMMATION("define"), ["1"; "[1;1]"; "0"]);
[scs_m, f1] = add(scs_m, SINBLK_f("define"));
[scs_m, f2] = add(scs_m, COSBLK_f("define"));
[scs_m, f3] = add(scs_m, TANBLK_f("define"));
[scs_m, f4] = add(scs_m, ABSBLK_f("define"));
[scs_m, f5] = add(scs_m, SQRT("define"), ["1"]);
[scs_m, f6] = add(scs_m, INVBLK("define"));
[scs_m, f7] = add(scs_m, EXPBLK_m("define"), ["2"]);
[scs_m, f8] = add(scs_m, LOGBLK_f("define"), ["10"]);
[scs_m, dl] = add(scs_m, DOLLAR_m("define"), ["0.5"; "0"]);
[scs_m, d2] = add(scs_m, DOLLAR("define"), ["-0.5"; "0"]);
[scs_m, d3] = add(scs_m, DOLLAR_f("define"), ["1"; "0"]);
[scs_m, ck] = add(scs_m, clock_c(0.05, 0.005));
[scs_m, m] = add(scs_m, MUX("define"), ["11"]);
scs_m = lnk(scs_m, sn, 1, s, 1); scs_m = lnk(scs_m, c, 1, s, 2);
scs_m = fan(scs_m, s, 1, [f1 1; f2 1; f3 1; f4 1; f5 1; f6 1; f7 1; f8 1; dl 1; d2 1; d3 1]);
scs_m = efan(scs_m, ck, 1, [dl 1; d2 1; d3 1]);
outs = [f1 f2 f3 f4 f5 f6 f7 f8 dl d2 d3];
for i = 1:size(outs, "*"); scs_m = lnk(scs_m, outs(i), 1, m, i); end
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "math2");
