// the integer palette, recorded on a CLOCK_c(0.05) through CONVERTs to double: a ramp
// r = 150 t held on a CLOCK_c(0.1) converted to int8 (wrap, saturate), uint8 (wrap),
// int16 of 20000 r (wrap) and int8 with error off (never overflows: r / 10); BITCLEAR
// (bit 5) and BITSET (bit 7) of int8(37); EXTRACTBITS of uint8(37) (upper half shifted,
// lower half, 3 bits from the MSB shifted, bits 2..4 shifted) and of the int8 ramp (upper
// half shifted); SHIFT of the int8 ramp (left 1, right 2 arithmetic, left 3 circular,
// right 2 circular); SUMMATION int8 of the ramp and int8(100) (wrap) and uint8 saturate;
// INTMUL uint8 (ramp x uint8(3)); LOGIC (2 inputs: XOR, AND) of two int8 squares; a
// JKFLIPFLOP (J, K int8 slow squares, clk a double 0.1 square); an SRFLIPFLOP.
exec("gen/lib.sce", -1);
exec("gen/lib_palette.sce", -1);
function [scs_m, k] = cv(scs_m, it, ot, np)
  [scs_m, k] = add(scs_m, CONVERT("define"), [string(it); string(ot); string(np)]);
endfunction
scs_m = new_diagram(3);
[scs_m, rp] = add(scs_m, RAMP("define"), ["150"; "0"; "0"]);
[scs_m, c1] = add(scs_m, clock_c(0.1, 0));
[scs_m, hr] = add(scs_m, SAMPHOLD_m("define"), ["1"]);
[scs_m, g1] = add(scs_m, GAINBLK_f("define"), ["20000"]);
[scs_m, g2] = add(scs_m, GAINBLK_f("define"), ["0.1"]);
[scs_m, k8w] = cv(scs_m, 1, 5, 0);
[scs_m, k8s] = cv(scs_m, 1, 5, 1);
[scs_m, ku8] = cv(scs_m, 1, 8, 0);
[scs_m, k16] = cv(scs_m, 1, 4, 0);
[scs_m, k8e] = cv(scs_m, 1, 5, 2);
[scs_m, c37] = add(scs_m, CONST_m("define"), ["int8(37)"]);
[scs_m, u37] = add(scs_m, CONST_m("define"), ["uint8(37)"]);
[scs_m, bc] = add(scs_m, BITCLEAR("define"), ["5"; "5"]);
[scs_m, bs] = add(scs_m, BITSET("define"), ["5"; "7"]);
[scs_m, e1] = add(scs_m, EXTRACTBITS("define"), ["8"; "1"; "0"; "1"]);
[scs_m, e2] = add(scs_m, EXTRACTBITS("define"), ["8"; "2"; "0"; "0"]);
[scs_m, e3] = add(scs_m, EXTRACTBITS("define"), ["8"; "3"; "3"; "1"]);
[scs_m, e4] = add(scs_m, EXTRACTBITS("define"), ["8"; "5"; "[2;4]"; "1"]);
[scs_m, e5] = add(scs_m, EXTRACTBITS("define"), ["5"; "1"; "0"; "1"]);
[scs_m, s1] = add(scs_m, SHIFT("define"), ["5"; "1"; "0"]);
[scs_m, s2] = add(scs_m, SHIFT("define"), ["5"; "-2"; "0"]);
[scs_m, s3] = add(scs_m, SHIFT("define"), ["5"; "3"; "1"]);
[scs_m, s4] = add(scs_m, SHIFT("define"), ["5"; "-2"; "1"]);
[scs_m, c100] = add(scs_m, CONST_m("define"), ["int8(100)"]);
[scs_m, sm] = add(scs_m, SUMMATION("define"), ["5"; "[1;1]"; "0"]);
[scs_m, u200] = add(scs_m, CONST_m("define"), ["uint8(200)"]);
[scs_m, ss] = add(scs_m, SUMMATION("define"), ["8"; "[1;1]"; "1"]);
[scs_m, u3] = add(scs_m, CONST_m("define"), ["uint8(3)"]);
[scs_m, im] = add(scs_m, INTMUL("define"), ["8"; "0"]);
// squares: clk on the 0.1 clock, J on a 0.4 clock, K on a 0.7 clock (all from 0: an
// integer block driven by a clock that has not ticked yet starts at 0 in blocksim, at its
// input in Xcos)
[scs_m, c4] = add(scs_m, clock_c(0.4, 0));
[scs_m, c7] = add(scs_m, clock_c(0.7, 0));
[scs_m, qk] = add(scs_m, GENSQR_f("define"), ["1"]);
[scs_m, qj] = add(scs_m, GENSQR_f("define"), ["1"]);
[scs_m, qq] = add(scs_m, GENSQR_f("define"), ["1"]);
[scs_m, kk] = cv(scs_m, 1, 5, 0);
[scs_m, kj] = cv(scs_m, 1, 5, 0);
[scs_m, lg] = add(scs_m, LOGIC("define"), ["[0 0;1 0;1 0;0 1]"; "1"]);
[scs_m, jk] = add(scs_m, JKFLIPFLOP("define"));
[scs_m, sr] = add(scs_m, SRFLIPFLOP("define"));
// back to double for the recorder
outs = [k8w 1; k8s 1; ku8 1; k16 1; k8e 1; bc 1; bs 1; e1 1; e2 1; e3 1; e4 1; e5 1; s1 1; s2 1; s3 1; s4 1; sm 1; ss 1; im 1; lg 1; lg 2; jk 1; jk 2; sr 1; sr 2];
types = [5 5 8 4 5 5 5 8 8 8 8 5 5 5 5 5 5 8 8 5 5 5 5 5 5];
N = size(outs, 1);
[scs_m, m] = add(scs_m, mux(N + 1));
for k = 1:N
  [scs_m, d] = cv(scs_m, types(k), 1, 0);
  scs_m = lnk(scs_m, outs(k, 1), outs(k, 2), d, 1);
  scs_m = lnk(scs_m, d, 1, m, k);
end
scs_m = lnk(scs_m, rp, 1, hr, 1);
scs_m = fan(scs_m, hr, 1, [k8w 1; k8s 1; ku8 1; g1 1; g2 1; m (N + 1)]);
scs_m = lnk(scs_m, g1, 1, k16, 1);
scs_m = lnk(scs_m, g2, 1, k8e, 1);
scs_m = lnk(scs_m, c37, 1, bc, 1);
scs_m = fan(scs_m, u37, 1, [e1 1; e2 1; e3 1; e4 1]);
scs_m = lnk(scs_m, k8s, 1, bs, 1);
scs_m = fan(scs_m, k8w, 1, [e5 1; s1 1; s2 1; s3 1; s4 1; sm 1]);
scs_m = lnk(scs_m, c100, 1, sm, 2);
scs_m = fan(scs_m, ku8, 1, [ss 1; im 1]);
scs_m = lnk(scs_m, u200, 1, ss, 2);
scs_m = lnk(scs_m, u3, 1, im, 2);
scs_m = lnk(scs_m, qq, 1, jk, 2);
scs_m = lnk(scs_m, qj, 1, kj, 1);
scs_m = lnk(scs_m, qk, 1, kk, 1);
scs_m = fan(scs_m, kj, 1, [jk 1; lg 1; sr 1]);
scs_m = fan(scs_m, kk, 1, [jk 3; lg 2; sr 2]);
scs_m = efan(scs_m, c1, 1, [hr 1; qq 1]);
scs_m = elnk(scs_m, c4, 1, qj, 1);
scs_m = elnk(scs_m, c7, 1, qk, 1);
scs_m = record_y(scs_m, m, 1, 0.05, 1000);
finish(scs_m, "pal_int");
