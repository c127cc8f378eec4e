// nested superblocks with labels; the inner gain reads the top context
exec("gen/lib.sce", -1);
function sb = superblock(inner, nin, nout, nevin, nevout)
  if argn(2) < 4 then nevin = 0; nevout = 0; end
  sb = SUPER_f("define");
  sb.model.rpar = inner;
  sb.model.in = -ones(nin, 1); sb.model.out = -ones(nout, 1);
  sb.graphics.pin = zeros(nin, 1); sb.graphics.pout = zeros(nout, 1);
  sb.model.evtin = ones(nevin, 1); sb.model.evtout = ones(nevout, 1);
  sb.graphics.pein = zeros(nevin, 1); sb.graphics.peout = zeros(nevout, 1);
endfunction
// innermost: y = integral(k * u)
d2 = scicos_diagram();
[d2, a] = add(d2, IN_f("define"), ["1"]);
[d2, g] = add(d2, GAINBLK("define"), ["k"; "0"]);
[d2, i] = add(d2, INTEGRAL_m("define"), ["x0"; "0"; "0"; "1"; "-1"]);
[d2, o] = add(d2, OUT_f("define"), ["1"]);
d2 = lnk(d2, a, 1, g, 1); d2 = lnk(d2, g, 1, i, 1); d2 = lnk(d2, i, 1, o, 1);
// middle: y1 = plant(u1 - u2), y2 = u1 + u2
d1 = scicos_diagram();
[d1, a1] = add(d1, IN_f("define"), ["1"]);
[d1, a2] = add(d1, IN_f("define"), ["2"]);
[d1, s] = add(d1, SUMMATION("define"), ["1"; "[1;-1]"; "0"]);
[d1, p] = add(d1, superblock(d2, 1, 1));
o = d1.objs(p); o.graphics.id = "plant"; d1.objs(p) = o;
[d1, s2] = add(d1, BIGSOM_f("define"), ["[1;1]"]);
[d1, o1] = add(d1, OUT_f("define"), ["1"]);
[d1, o2] = add(d1, OUT_f("define"), ["2"]);
d1 = fan(d1, a1, 1, [s 1; s2 1]); d1 = fan(d1, a2, 1, [s 2; s2 2]);
d1 = lnk(d1, s, 1, p, 1); d1 = lnk(d1, p, 1, o1, 1); d1 = lnk(d1, s2, 1, o2, 1);
scs_m = new_diagram(2.005);
scs_m.props.context = ["k = 2"; "x0 = 0.5"];
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "1"; "0"]);
[scs_m, c] = add(scs_m, CONST_m("define"), ["0.25"]);
[scs_m, mid] = add(scs_m, superblock(d1, 2, 2));
o = scs_m.objs(mid); o.graphics.id = "controller"; scs_m.objs(mid) = o;
// event ports: "ticker" holds a SampleCLK -> CLKOUTV_f; "sampler" a CLKINV_f -> SAMPHOLD_m
d3 = scicos_diagram();
[d3, ck] = add(d3, SampleCLK("define"), ["0.1"; "0.055"]);   // between the recording ticks
[d3, eo] = add(d3, CLKOUTV_f("define"), ["1"]);
d3 = elnk(d3, ck, 1, eo, 1);
d4 = scicos_diagram();
[d4, a] = add(d4, IN_f("define"), ["1"]);
[d4, ei] = add(d4, CLKINV_f("define"), ["1"]);
[d4, sh] = add(d4, SAMPHOLD_m("define"), ["1"]);
[d4, o] = add(d4, OUT_f("define"), ["1"]);
d4 = lnk(d4, a, 1, sh, 1); d4 = elnk(d4, ei, 1, sh, 1); d4 = lnk(d4, sh, 1, o, 1);
[scs_m, tk] = add(scs_m, superblock(d3, 0, 0, 0, 1));
o = scs_m.objs(tk); o.graphics.id = "ticker"; scs_m.objs(tk) = o;
[scs_m, sp] = add(scs_m, superblock(d4, 1, 1, 1, 0));
o = scs_m.objs(sp); o.graphics.id = "sampler"; scs_m.objs(sp) = o;
[scs_m, m] = add(scs_m, MUX("define"), ["3"]);
scs_m = fan(scs_m, sn, 1, [mid 1; sp 1]); scs_m = lnk(scs_m, c, 1, mid, 2);
scs_m = lnk(scs_m, mid, 1, m, 1); scs_m = lnk(scs_m, mid, 2, m, 2);
scs_m = elnk(scs_m, tk, 1, sp, 1); scs_m = lnk(scs_m, sp, 1, m, 3);
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "superblocks");
