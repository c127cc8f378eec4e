// the matrix palette on A = [1 2;3 4], B = [5 6;7 8], a row [1 2 3], a column [2;1] and
// sin(t); every result reshaped to a column by MATRESH, recorded on a CLOCK_c(0.25): MATMUL
// (A B, A .* B, A sin t), MATSUM (all, lines, columns), MATCATV, MATCATH, MATTRAN, EXTRACT
// (rows [2 1], column 2), CUMSUM (0, 1, 2), EXTTRI (lower, upper, diagonal), MATBKSL,
// MATDIV, MATDET, MATINV, MATEXPM (A / 4, written out), MATPINV (the row), MATDIAG (the
// column).
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
scs_m = new_diagram(1);
[scs_m, A] = add(scs_m, CONST_m("define"), ["[1 2;3 4]"]);
[scs_m, B] = add(scs_m, CONST_m("define"), ["[5 6;7 8]"]);
[scs_m, A4] = add(scs_m, CONST_m("define"), ["[0.25 0.5;0.75 1]"]);
[scs_m, R] = add(scs_m, CONST_m("define"), ["[1 2 3]"]);
[scs_m, C] = add(scs_m, CONST_m("define"), ["[2;1]"]);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "1"; "0"]);
function [scs_m, k] = blk(scs_m, b, exprs)
  [scs_m, k] = add(scs_m, b, exprs);
endfunction
// (block, its exprs, its inputs as [object port; ...], its output's size [rows cols])
ops = list();
ops($+1) = list(MATMUL("define"), ["1"; "1"; "0"], [A 1; B 1], [2 2]);
ops($+1) = list(MATMUL("define"), ["1"; "2"; "0"], [A 1; B 1], [2 2]);
ops($+1) = list(MATMUL("define"), ["1"; "3"; "0"], [A 1; sn 1], [2 2]);
ops($+1) = list(MATSUM("define"), ["1"; "0"], [A 1], [1 1]);
ops($+1) = list(MATSUM("define"), ["1"; "1"], [A 1], [1 2]);
ops($+1) = list(MATSUM("define"), ["1"; "2"], [A 1], [2 1]);
ops($+1) = list(MATCATV("define"), ["2"], [A 1; B 1], [4 2]);
ops($+1) = list(MATCATH("define"), ["2"], [A 1; B 1], [2 4]);
ops($+1) = list(MATTRAN("define"), ["1"; "1"], [A 1], [2 2]);
ops($+1) = list(EXTRACT("define"), ["1"; "[2 1]"; "[2]"], [A 1], [2 1]);
ops($+1) = list(CUMSUM("define"), ["1"; "0"], [A 1], [2 2]);
ops($+1) = list(CUMSUM("define"), ["1"; "1"], [A 1], [2 2]);
ops($+1) = list(CUMSUM("define"), ["1"; "2"], [A 1], [2 2]);
ops($+1) = list(EXTTRI("define"), ["1"; "1"], [A 1], [2 2]);
ops($+1) = list(EXTTRI("define"), ["1"; "2"], [A 1], [2 2]);
ops($+1) = list(EXTTRI("define"), ["1"; "3"], [A 1], [2 2]);
ops($+1) = list(MATBKSL("define"), ["1"], [A 1; B 1], [2 2]);
ops($+1) = list(MATDIV("define"), ["1"], [A 1; B 1], [2 2]);
ops($+1) = list(MATDET("define"), ["1"], [A 1], [1 1]);
ops($+1) = list(MATINV("define"), ["1"], [A 1], [2 2]);
ops($+1) = list(MATEXPM("define"), ["1"], [A4 1], [2 2]);
ops($+1) = list(MATPINV("define"), ["1"], [R 1], [3 1]);
ops($+1) = list(MATDIAG("define"), ["1"], [C 1], [2 2]);
sel = getenv("OPS", ""); if sel <> "" then execstr("idx = " + sel + ";"); o2 = list(); for i = idx; o2($+1) = ops(i); end; ops = o2; end
N = size(ops);
[scs_m, m] = add(scs_m, mux(N));
feeds = list();    // per source object: the (object, port) it feeds
ks = zeros(1, N);
for i = 1:N
  o = ops(i);
  [scs_m, ks(i)] = add(scs_m, o(1), o(2));
  sz = o(4);
  [scs_m, rs] = add(scs_m, MATRESH("define"), ["1"; sci2exp(sz); sci2exp([prod(sz) 1])]);
  scs_m = lnk(scs_m, ks(i), 1, rs, 1);
  scs_m = lnk(scs_m, rs, 1, m, i);
end
// each source to its readers through one SPLIT_f chain
srcs = [A B A4 R C sn];
for s = srcs
  t = [];
  for i = 1:N
    o = ops(i); ins = o(3);
    for j = 1:size(ins, 1)
      if ins(j, 1) == s then t = [t; ks(i) j]; end
    end
  end
  if size(t, 1) > 0 then scs_m = fan(scs_m, s, 1, t); end
end
scs_m = record_y(scs_m, m, 1, 0.25, 100);
finish(scs_m, "pal_matrix");
