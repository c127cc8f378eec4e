// routing, counters, registers, quantizers and older blocks, recorded on a CLOCK_c(0.05):
// SELECT_m, SELECT_f (1 and t, events at 0.3 k and 0.3 k + 0.15), RELAY_f (sin t and t),
// M_SWITCH (control 1.5 + 0.9 sin 3t: 10 or 20), Counter (2..5 up, and down), Modulo_Count
// (1, base 3), SAWTOOTH_f (0.3 k), REGISTER ([1;2;3]) and DELAY_f (0.1, [0;0]) of t, QUANT_f
// of 2 sin 2t (step 0.25, the four rules), HYSTHERESIS (0.5, -0.5, 1, -1) and SAT_f (-0.5,
// 0.7, slope 2) of sin 2t, TCLSS (x' = -x + 1, x = 0.25 at 0.3 k + 0.15), CLSS_f, CLR_f,
// DLR_f, INVBLK_f, INTEGRAL, SAMPLEHOLD_f, a MUX_f / DEMUX_f pair; a CLINDUMMY_f; then t, and a TCLSS_f
// (x = -0.5 at 0.3 k).
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
scs_m = new_diagram(1.5);
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, one] = add(scs_m, CONST_m("define"), ["1"]);
[scs_m, c10] = add(scs_m, CONST_m("define"), ["10"]);
[scs_m, c20] = add(scs_m, CONST_m("define"), ["20"]);
[scs_m, q25] = add(scs_m, CONST_m("define"), ["0.25"]);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "1"; "0"]);
[scs_m, s2] = add(scs_m, GENSIN_f("define"), ["1"; "2"; "0"]);
[scs_m, s3] = add(scs_m, GENSIN_f("define"), ["0.9"; "3"; "0"]);
[scs_m, c15] = add(scs_m, CONST_m("define"), ["1.5"]);
[scs_m, ctl] = add(scs_m, BIGSOM_f("define"), ["[1;1]"]);
[scs_m, g2] = add(scs_m, GAINBLK_f("define"), ["2"]);
[scs_m, ca] = add(scs_m, clock_c(0.3, 0));
[scs_m, cb] = add(scs_m, clock_c(0.3, 0.15));
[scs_m, c1] = add(scs_m, clock_c(0.1, 0));
[scs_m, sm] = add(scs_m, SELECT_m("define"), ["1"; "2"; "1"]);
[scs_m, sf] = add(scs_m, SELECT_f("define"), ["2"; "1"]);
[scs_m, rl] = add(scs_m, RELAY_f("define"), ["2"; "1"]);
[scs_m, ms] = add(scs_m, M_SWITCH("define"), ["2"; "1"; "1"]);
[scs_m, cu] = add(scs_m, Counter("define"), ["2"; "5"; "1"]);
[scs_m, cd] = add(scs_m, Counter("define"), ["2"; "5"; "2"]);
[scs_m, mo] = add(scs_m, Modulo_Count("define"), ["1"; "3"]);
[scs_m, sw] = add(scs_m, SAWTOOTH_f("define"));
[scs_m, rg] = add(scs_m, REGISTER("define"), ["[1;2;3]"]);
[scs_m, dl] = add(scs_m, set_inner(set_inner(DELAY_f("define"), "EVTDLY_f", ["0.1"; "0"]), "REGISTER_f", ["[0;0]"]));
[scs_m, q1] = add(scs_m, QUANT_f("define"), ["0.25"; "1"]);
[scs_m, q2] = add(scs_m, QUANT_f("define"), ["0.25"; "2"]);
[scs_m, q3] = add(scs_m, QUANT_f("define"), ["0.25"; "3"]);
[scs_m, q4] = add(scs_m, QUANT_f("define"), ["0.25"; "4"]);
[scs_m, hy] = add(scs_m, HYSTHERESIS("define"), ["0.5"; "-0.5"; "1"; "-1"; "1"]);
[scs_m, st] = add(scs_m, SAT_f("define"), ["-0.5"; "0.7"; "2"]);
[scs_m, tc] = add(scs_m, TCLSS("define"), ["-1"; "1"; "1"; "0"; "0"]);
[scs_m, tf] = add(scs_m, TCLSS_f("define"), ["-1"; "1"; "1"; "0"; "0"]);
[scs_m, q5] = add(scs_m, CONST_m("define"), ["-0.5"]);
[scs_m, cl] = add(scs_m, CLSS_f("define"), ["-2"; "1"; "1"; "0"; "0"]);
[scs_m, cr] = add(scs_m, CLR_f("define"), ["1"; "1+s"]);
[scs_m, dr] = add(scs_m, DLR_f("define"), ["0.5"; "z-0.5"]);
[scs_m, sh] = add(scs_m, SAMPLEHOLD_f("define"));
[scs_m, dn] = add(scs_m, BIGSOM_f("define"), ["[1;1]"]);
[scs_m, iv] = add(scs_m, INVBLK_f("define"));
[scs_m, c2] = add(scs_m, CONST_m("define"), ["2"]);
[scs_m, cs] = add(scs_m, GENSIN_f("define"), ["1"; "1"; "%pi/2"]);
[scs_m, ig] = add(scs_m, INTEGRAL("define"), ["0"; "0"; "0"; "1"; "-1"]);
[scs_m, mf] = add(scs_m, MUX_f("define"), ["2"]);
[scs_m, df] = add(scs_m, DEMUX_f("define"), ["[1;1]"]);
[scs_m, dm] = add(scs_m, CLINDUMMY_f("define"));
N = 27;
[scs_m, m] = add(scs_m, mux(N));
scs_m = fan(scs_m, tm, 1, [sm 2; sf 2; rl 2; rg 1; dl 1; mf 2; m 26]);
scs_m = fan(scs_m, one, 1, [sm 1; sf 1; tc 1; tf 1]);
scs_m = fan(scs_m, sn, 1, [rl 1; dn 2]);
scs_m = lnk(scs_m, s3, 1, ctl, 1); scs_m = lnk(scs_m, c15, 1, ctl, 2);
scs_m = lnk(scs_m, ctl, 1, ms, 1); scs_m = lnk(scs_m, c10, 1, ms, 2); scs_m = lnk(scs_m, c20, 1, ms, 3);
scs_m = fan(scs_m, g2, 1, [q1 1; q2 1; q3 1; q4 1; mf 1]);
scs_m = lnk(scs_m, q25, 1, tc, 2);
scs_m = lnk(scs_m, q5, 1, tf, 2);
scs_m = lnk(scs_m, tf, 1, m, 27);
scs_m = lnk(scs_m, c2, 1, dn, 1);
scs_m = lnk(scs_m, cs, 1, ig, 1);
scs_m = lnk(scs_m, mf, 1, df, 1);
scs_m = efan(scs_m, ca, 1, [sm 1; sf 1; rl 1; sw 1; tf 1]);
scs_m = efan(scs_m, cb, 1, [sm 2; sf 2; rl 2; tc 1]);
scs_m = efan(scs_m, c1, 1, [cu 1; cd 1; mo 1; rg 1; dr 1; sh 1]);
// the sine feeds the hysteresis, the saturation, the linear blocks and the 1 / (2 + sin)
[scs_m, spl] = add(scs_m, SPLIT_f("define"));
o = scs_m.objs(spl); o.model.out = -ones(7, 1); o.graphics.pout = zeros(7, 1); scs_m.objs(spl) = o;
scs_m = lnk(scs_m, s2, 1, spl, 1);
scs_m = lnk(scs_m, spl, 1, hy, 1); scs_m = lnk(scs_m, spl, 2, st, 1);
scs_m = lnk(scs_m, spl, 3, cl, 1); scs_m = lnk(scs_m, spl, 4, cr, 1);
scs_m = lnk(scs_m, spl, 5, dr, 1); scs_m = lnk(scs_m, spl, 6, sh, 1);
scs_m = lnk(scs_m, spl, 7, g2, 1);
scs_m = lnk(scs_m, dn, 1, iv, 1);
outs = [sm 1; sf 1; rl 1; ms 1; cu 1; cd 1; mo 1; sw 1; rg 1; dl 1; q1 1; q2 1; q3 1; q4 1; hy 1; st 1; tc 1; cl 1; cr 1; dr 1; iv 1; ig 1; sh 1; df 1; df 2];
for k = 1:size(outs, 1)
  scs_m = lnk(scs_m, outs(k, 1), outs(k, 2), m, k);
end
scs_m = record_y(scs_m, m, 1, 0.05, 1000);
finish(scs_m, "pal_basic");
