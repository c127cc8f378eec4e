// Xcos's lincos and steadycos on the diagrams of tests/test_linearize.py (Scilab 6.1.1, scicos
// built in script, no Java). Writes tests/xcos/linearize.json: per case the matrices A, B, C,
// D (or the equilibrium X, U, Y, XP), the states' values in Xcos's order, and the inputs.
//   run from the repo root:  scilab-cli -nb -f tests/xcos/linearize.sce -quit
// Cases:
//   tf2        IN_f -> CLR((0.5 s^2 + 3 s + 5)/(2 s^2 + 0.8 s + 8)) -> OUT_f, at x = 0
//   slave      the paper's slave plant (DC motor, eq. 3, with the tissue, eq. 4: the
//              EXPRESSION blocks of tests/xcos/mrac.sce), IN_f -> U, OUT_f 1 = qd, 2 = q,
//              at the state of blocksim's run of diagrams/mrac_master_slave.yaml at t = 10 s
//   sat_in, sat_limit, sat_out
//              IN_f r -> SUMMATION(+r, -y) -> SATURATION(1, -1, zc 1) -> INTEGRAL_m -> y, OUT_f,
//              at x = 0 and r = 0.5 (inside), 1 (on the limit), 1.5 (saturated)
//   rest       steadycos of the slave plant at U = 0.3 (states free, XP all zero)
//   target     steadycos of the slave plant with U free and the angle q fixed at 1
loadXcosLibs(); loadScicos();
here = get_absolute_file_path("linearize.sce");
exec(here + "xcos_helpers.sci", -1);

function [scs_m, n] = expr_blk(scs_m, nin, txt)
    b = EXPRESSION("define");
    b.graphics.exprs = [string(nin); txt; "0"];
    b.model.in = ones(nin, 1); b.model.in2 = ones(nin, 1); b.model.intyp = ones(nin, 1);
    b.model.nzcross = 0; b.model.nmode = 0;
    b.graphics.pin = zeros(nin, 1);
    [scs_m, n] = xh_add(scs_m, b);
endfunction

function scs_m = fan(scs_m, f, fp, targets)
    if size(targets, 1) == 1 then
        scs_m = xh_link(scs_m, f, fp, targets(1, 1), targets(1, 2));
        return
    end
    [scs_m, s] = xh_add(scs_m, xh_split(size(targets, 1)));
    scs_m = xh_link(scs_m, f, fp, s, 1);
    for i = 1:size(targets, 1)
        scs_m = xh_link(scs_m, s, i, targets(i, 1), targets(i, 2));
    end
endfunction

function b = port_blk(gui, k)
    execstr("b = " + gui + "(""define"");");
    b.graphics.exprs = string(k); b.model.ipar = k;
endfunction

function x = cpr_states(scs_m)
    // the initial continuous state in the order lincos and steadycos number the states
    // (their ports renamed as they rename them before compiling)
    for i = 1:length(scs_m.objs)
        o = scs_m.objs(i);
        if typeof(o) == "Block" then
            if o.gui == "IN_f" then o.gui = "INPUTPORT"; end
            if o.gui == "OUT_f" then o.gui = "OUTPUTPORT"; end
            scs_m.objs(i) = o;
        end
    end
    [bllst, connectmat, clkconnect, cor, corinv, ok] = c_pass1(scs_m);
    cpr = c_pass2(bllst, connectmat, clkconnect, cor, corinv);
    x = cpr.state.x;
endfunction

function s = row_json(v)
    v = v(:)';
    if v == [] then s = "[]"; return; end
    s = "[" + strcat(msprintf("%.17g\n", v'), ", ") + "]";
endfunction

function s = mat_json(M)
    if M == [] then s = "[]"; return; end
    rows = [];
    for i = 1:size(M, 1)
        rows = [rows; row_json(M(i, :))];
    end
    s = "[" + strcat(rows, ", ") + "]";
endfunction

function s = lin_json(name, sys, x0, u0)
    s = msprintf("""%s"": {""A"": %s, ""B"": %s, ""C"": %s, ""D"": %s, ""x0"": %s, ""u0"": %s}", ..
                 name, mat_json(sys.A), mat_json(sys.B), mat_json(sys.C), mat_json(sys.D), ..
                 row_json(x0), row_json(u0));
endfunction

// ---- tf2 -------------------------------------------------------------------------------------
scs_m = xh_diagram(1, 0, 0);
[scs_m, i1] = xh_add(scs_m, port_blk("IN_f", 1));
b = CLR("define"); b.graphics.exprs = ["0.5*s^2+3*s+5"; "2*s^2+0.8*s+8"];
[scs_m, tf] = xh_add(scs_m, b);
[scs_m, o1] = xh_add(scs_m, port_blk("OUT_f", 1));
scs_m = xh_link(scs_m, i1, 1, tf, 1);
scs_m = xh_link(scs_m, tf, 1, o1, 1);
sys = lincos(scs_m, [0; 0], 0);
out = lin_json("tf2", sys, [0; 0], 0);

// ---- the slave plant ---------------------------------------------------------------------------
function scs_m = slave(q0, qd0, Qe0)
    scs_m = xh_diagram(1, 0, 0);
    [scs_m, iU] = xh_add(scs_m, port_blk("IN_f", 1));
    tissue = "0.005*(-(30*((0.1*u2/0.2)/(1 + abs(0.1*u2/0.2))) - 30*(0.1*u2/0.2)^3/(1 + (0.1*u2/0.2)^4)))";
    [scs_m, accS] = expr_blk(scs_m, 3, "(u1 + " + tissue + " - 0.1*u2 - 0.01*9.81*0.05*sin(0.1*u3))/0.01");
    [scs_m, qdS] = xh_add(scs_m, xh_integral(qd0, 0, 0, 0, 0));
    [scs_m, qS] = xh_add(scs_m, xh_integral(q0, 0, 0, 0, 0));
    [scs_m, dQe] = expr_blk(scs_m, 3, "(-1*u1 - 0.0001*u2 + 0.01*u3)/0.5");
    [scs_m, Qe] = xh_add(scs_m, xh_integral(Qe0, 0, 0, 0, 0));
    [scs_m, o1] = xh_add(scs_m, port_blk("OUT_f", 1));
    [scs_m, o2] = xh_add(scs_m, port_blk("OUT_f", 2));
    scs_m = fan(scs_m, iU, 1, [dQe 3]);
    scs_m = fan(scs_m, accS, 1, [qdS 1]);
    scs_m = fan(scs_m, qdS, 1, [accS 2; qS 1; dQe 2; o1 1]);
    scs_m = fan(scs_m, qS, 1, [accS 3; o2 1]);
    scs_m = fan(scs_m, dQe, 1, [Qe 1]);
    scs_m = fan(scs_m, Qe, 1, [accS 1; dQe 1]);
endfunction

// blocksim's state of the motor (q, qd, Qe) and its held voltage at t = 10 s of the paper's run
q0 = 1.4245930961269435; qd0 = -2.966618640519322; Qe0 = -0.30303695071796005;
U0 = -31.05052520774811;
scs_m = slave(q0, qd0, Qe0);
x0 = cpr_states(scs_m);
sys = lincos(scs_m, x0, U0);
out = [out; lin_json("slave", sys, x0, U0)];

// ---- the saturation in a loop ---------------------------------------------------------------
scs_m = xh_diagram(1, 0, 0);
[scs_m, ir] = xh_add(scs_m, port_blk("IN_f", 1));
[scs_m, sm] = xh_add(scs_m, xh_sum2(1, -1));
[scs_m, sa] = xh_add(scs_m, xh_saturation(1, -1, 1));
[scs_m, ig] = xh_add(scs_m, xh_integral(0, 0, 0, 1, -1));
[scs_m, o1] = xh_add(scs_m, port_blk("OUT_f", 1));
scs_m = xh_link(scs_m, ir, 1, sm, 1);
scs_m = xh_link(scs_m, sm, 1, sa, 1);
scs_m = xh_link(scs_m, sa, 1, ig, 1);
scs_m = fan(scs_m, ig, 1, [sm 2; o1 1]);
names = ["sat_in", "sat_limit", "sat_out"]; rs = [0.5, 1, 1.5];
for k = 1:3
    sys = lincos(scs_m, 0, rs(k));
    out = [out; lin_json(names(k), sys, 0, rs(k))];
end

// ---- steadycos of the slave plant ---------------------------------------------------------
scs_m = slave(0, 0, 0);
[X, U, Y, XP] = steadycos(scs_m, [], 0.3, [], 1:$, [], 1:$);
out = [out; msprintf("""rest"": {""X"": %s, ""U"": %s, ""Y"": %s, ""XP"": %s}", ..
                     row_json(X), row_json(U), row_json(Y), row_json(XP))];
[X, U, Y, XP] = steadycos(scs_m, [], 0, [0; 1], 1:$, 1, 1);
out = [out; msprintf("""target"": {""X"": %s, ""U"": %s, ""Y"": %s, ""XP"": %s}", ..
                     row_json(X), row_json(U), row_json(Y), row_json(XP))];

fd = mopen(here + "linearize.json", "wt");
mfprintf(fd, "{""source"": ""tests/xcos/linearize.sce: Xcos 6.1.1 lincos and steadycos (lincos: forward differences, step 1e-6 (1 + 1e-4 |x|))"",\n %s}\n", strcat(out, "," + ascii(10) + " "));
mclose(fd);
mprintf("%s\n", strcat(out, ascii(10)));
