// math: gains, sums, products, functions, expression on a sine
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
scs_m.props.context = ["k=3"; "A=1.5 // amplitude"];
[scs_m, s] = add(scs_m, GENSIN_f("define"), ["A"; "2"; "0.3"]);
[scs_m, c] = add(scs_m, CONST_m("define"), ["0.25"]);
[scs_m, g1] = add(scs_m, GAINBLK("define"), ["k"; "0"]);
[scs_m, g2] = add(scs_m, GAIN_f("define"), ["-2"]);
[scs_m, g3] = add(scs_m, GAINBLK_f("define"), ["0.5"]);
[scs_m, s1] = add(scs_m, SUMMATION("define"), ["1"; "[1;-1]"; "0"]);
[scs_m, s2] = add(scs_m, BIGSOM_f("define"), ["[2;1]"]);
[scs_m, p1] = add(scs_m, PRODUCT("define"), ["[1;-1]"]);
[scs_m, p2] = add(scs_m, PROD_f("define"));
[scs_m, t1] = add(scs_m, TrigFun("define"), ["cos"]);
[scs_m, a1] = add(scs_m, ABS_VALUE("define"), ["1"]);
[scs_m, sg] = add(scs_m, SIGNUM("define"), ["1"]);
[scs_m, pw] = add(scs_m, POWBLK_f("define"), ["2"]);
[scs_m, ex] = add(scs_m, EXPRESSION("define"), ["2"; "u1^2+0.5*sin(u2)-%pi*(u1>0)"; "1"]);
[scs_m, s3] = add(scs_m, SUM_f("define"));
[scs_m, m] = add(scs_m, MUX("define"), ["13"]);
scs_m = fan(scs_m, s, 1, [g1 1; g2 1; g3 1; s1 1; s2 1; p1 1; p2 1; t1 1; a1 1; sg 1; pw 1; ex 1; s3 1]);
scs_m = fan(scs_m, c, 1, [s1 2; s2 2; p1 2; p2 2; ex 2; s3 2; s3 3]);
outs = [g1 g2 g3 s1 s2 p1 p2 t1 a1 sg pw ex s3];
for i = 1:size(outs, "*"); scs_m = lnk(scs_m, outs(i), 1, m, i); end
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "math");
