exec(get_absolute_file_path("initial_pass.sce") + "xcos_helpers.sci", -1);
// Xcos initialisation: a discrete block's combinational readers before its first tick
// (docs/semantics.md). Writes initial_pass.csv (t, 2*GENSQR_f, 10*DOLLAR_m) next to itself.
loadXcosLibs(); loadScicos();
function b = tows(n, name)
  b = TOWS_c("define"); b.graphics.exprs = [string(n); name; "0"];
  b.model.ipar = [n; length(name); ascii(name)'];
endfunction
function b = gain(k)
  b = GAINBLK("define"); b.graphics.exprs = [string(k); "0"]; b.model.rpar = k;
endfunction
scs_m = xh_diagram(1.2, 0, 0);
q = GENSQR_f("define"); q.graphics.exprs = "1"; q.model.dstate = 1;
[scs_m, qi] = xh_add(scs_m, q);
[scs_m, g1] = xh_add(scs_m, gain(2));
d = DOLLAR_m("define"); d.graphics.exprs = ["3"; "0"]; d.model.dstate = 3;
[scs_m, di] = xh_add(scs_m, d);
k = CONST_m("define"); k.graphics.exprs = "1"; k.model.rpar = []; k.model.opar = list(1);
[scs_m, ki] = xh_add(scs_m, k);
[scs_m, g2] = xh_add(scs_m, gain(10));
m = MUX("define"); m.graphics.exprs = "2"; m.model.in = [-1; -2]; m.model.ipar = 2;
[scs_m, mi] = xh_add(scs_m, m);
[scs_m, w] = xh_add(scs_m, tows(100, "A"));
[scs_m, c1] = xh_add(scs_m, xh_clock(0.5, 0.5));
[scs_m, c2] = xh_add(scs_m, xh_clock(0.1, 0));
cs = CLKSPLIT_f("define");
[scs_m, csi] = xh_add(scs_m, cs);
scs_m = xh_link(scs_m, qi, 1, g1, 1);
scs_m = xh_link(scs_m, ki, 1, di, 1);
scs_m = xh_link(scs_m, di, 1, g2, 1);
scs_m = xh_link(scs_m, g1, 1, mi, 1);
scs_m = xh_link(scs_m, g2, 1, mi, 2);
scs_m = xh_link(scs_m, mi, 1, w, 1);
scs_m = xh_elink(scs_m, c1, 1, csi, 1);
scs_m = xh_elink(scs_m, csi, 1, qi, 1);
scs_m = xh_elink(scs_m, csi, 2, di, 1);
scs_m = xh_elink(scs_m, c2, 1, w, 1);
ierr = execstr("scicos_simulate(scs_m, list(), ""nw"");", "errcatch");
mprintf("ierr=%d\n", ierr);
fprintfMat(get_absolute_file_path("initial_pass.sce") + "initial_pass.csv", [A.time, A.values], "%.17g");
