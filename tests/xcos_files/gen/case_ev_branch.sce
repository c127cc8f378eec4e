// events fired by blocks at their activation, recorded at the activating clock's own ticks
// (what a reader on that clock sees in the same instant): a CLOCK_f(0.1, 0) drives an
// IFTHEL_f on sin(3t + 0.5), an ESELECT_f on 2 sin(2t) + 2 (outputs 1..3), a freq_div
// (phase 1, ratio 3), an EVTDLY_f(0.03) and an EDGE_TRIGGER of a sample-hold of sin(5t);
// each event output samples TIME_f; a CLKSOMV_f joins ESELECT_f's 3rd output and the
// freq_div; an Extract_Activation of the held sine; an MCLOCK_f(0.07, 3). Columns: h1..h11
// (then, else, select 1, select 2, freq_div, union, delay, edge, extract, mclock 1, 2), the
// held sine.
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
scs_m = new_diagram(2.05);
[scs_m, ck] = add(scs_m, set_inner(CLOCK_f("define"), "EVTDLY_f", ["0.1"; "0"]));
[scs_m, tm] = add(scs_m, TIME_f("define"));
[scs_m, s1] = add(scs_m, GENSIN_f("define"), ["1"; "3"; "0.5"]);
[scs_m, s2] = add(scs_m, GENSIN_f("define"), ["2"; "2"; "0"]);
[scs_m, c2] = add(scs_m, CONST_m("define"), ["2"]);
[scs_m, sm] = add(scs_m, BIGSOM_f("define"), ["[1;1]"]);
[scs_m, s3] = add(scs_m, GENSIN_f("define"), ["1"; "5"; "0"]);
[scs_m, ite] = add(scs_m, IFTHEL_f("define"), ["1"; "0"]);
[scs_m, es] = add(scs_m, ESELECT_f("define"), ["3"; "1"; "0"]);
[scs_m, fd] = add(scs_m, set_inner(freq_div("define"), "Modulo_Count", ["1"; "3"]));
[scs_m, ed] = add(scs_m, EVTDLY_f("define"), ["0.03"; "-1"]);
[scs_m, hs] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, et] = add(scs_m, set_inner(EDGE_TRIGGER("define"), "EDGETRIGGER", ["1"]));
[scs_m, ex] = add(scs_m, Extract_Activation("define"));
[scs_m, cs] = add(scs_m, CLKSOMV_f("define"));
[scs_m, mc] = add(scs_m, set_inner(MCLOCK_f("define"), "MFCLCK_f", ["0.07"; "3"]));
n = 11;
h = zeros(1, n);
for k = 1:n
  [scs_m, h(k)] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
end
[scs_m, m] = add(scs_m, mux(n + 1));
// data
scs_m = fan(scs_m, tm, 1, [h(:) ones(n, 1)]);
scs_m = lnk(scs_m, s1, 1, ite, 1);
scs_m = lnk(scs_m, s2, 1, sm, 1); scs_m = lnk(scs_m, c2, 1, sm, 2);
scs_m = lnk(scs_m, sm, 1, es, 1);
scs_m = lnk(scs_m, s3, 1, hs, 1);
scs_m = fan(scs_m, hs, 1, [et 1; ex 1; m (n + 1)]);
for k = 1:n
  scs_m = lnk(scs_m, h(k), 1, m, k);
end
// events: the clock to its readers, the recorder first in the split (order must not matter)
[scs_m, t] = add(scs_m, TOWS_c("define"), [string(100); "Y"; "0"]);
scs_m = lnk(scs_m, m, 1, t, 1);
scs_m = efan(scs_m, ck, 1, [t 1; ite 1; es 1; fd 1; ed 1; hs 1]);
scs_m = elnk(scs_m, ite, 1, h(1), 1);
scs_m = elnk(scs_m, ite, 2, h(2), 1);
scs_m = elnk(scs_m, es, 1, h(3), 1);
scs_m = elnk(scs_m, es, 2, h(4), 1);
scs_m = elnk(scs_m, es, 3, cs, 1);
scs_m = efan(scs_m, fd, 1, [h(5) 1; cs 2]);
scs_m = elnk(scs_m, cs, 1, h(6), 1);
scs_m = elnk(scs_m, ed, 1, h(7), 1);
scs_m = elnk(scs_m, et, 1, h(8), 1);
scs_m = elnk(scs_m, ex, 1, h(9), 1);
scs_m = elnk(scs_m, mc, 1, h(10), 1);
scs_m = elnk(scs_m, mc, 2, h(11), 1);
finish(scs_m, "ev_branch");
