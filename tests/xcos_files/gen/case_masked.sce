// a masked superblock (DSUPER): parameters K (gain) and x0 (initial state) of an inner
// integrator of K*u; the mask values are expressions of the top context
exec("gen/lib.sce", -1);
d = scicos_diagram();
[d, a] = add(d, IN_f("define"), ["1"]);
[d, g] = add(d, GAINBLK("define"), ["K"; "0"]);
[d, i] = add(d, INTEGRAL_m("define"), ["x0"; "0"; "0"; "1"; "-1"]);
[d, o] = add(d, OUT_f("define"), ["1"]);
d = lnk(d, a, 1, g, 1); d = lnk(d, g, 1, i, 1); d = lnk(d, i, 1, o, 1);
sb = SUPER_f("define");
sb.model.rpar = d;
sb.gui = "DSUPER"; sb.model.sim = "csuper"; sb.model.ipar = 1;
sb.graphics.exprs = list(["2*w"; "0.25"], list(["K"; "x0"], ["Mask"; "gain K"; "initial x0"], list("vec", 1, "vec", 1)));
sb.graphics.id = "masked";
scs_m = new_diagram(2.005);
scs_m.props.context = ["w = 1.5"];
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "w"; "0"]);
[scs_m, s] = add(scs_m, sb);
scs_m = lnk(scs_m, sn, 1, s, 1);
scs_m = record_y(scs_m, s, 1, 0.01, 1000);
finish(scs_m, "masked");
