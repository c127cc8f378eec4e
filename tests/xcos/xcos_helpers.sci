// Helpers for the Xcos reference scripts in this folder (Scilab 6.1.1, scicos built in script,
// no Java).  Load with:  exec(get_absolute_file_path("<case>.sce") + "xcos_helpers.sci", -1);
//
// Every block constructor sets graphics.exprs AND the model fields together:
// scicos_simulate re-evaluates exprs and overwrites the model, so both must agree.
// Blocks are added with xh_add (returns the object index), links with xh_link / xh_elink,
// which also fill pin/pout/pein/peout of both ends.

function scs_m = xh_diagram(tf, solver, hmax)
    // solver: 0 = LSodar, 1..4 CVODE, ...; hmax: max step size (0 = none)
    scs_m = scicos_diagram();
    scs_m.props.tf  = tf;
    scs_m.props.tol = [1e-6; 1e-6; 1e-10; 100001; 0; solver; hmax];
endfunction

function [scs_m, n] = xh_add(scs_m, b)
    n = length(scs_m.objs) + 1;
    scs_m.objs(n) = b;
endfunction

function scs_m = xh_link(scs_m, f, fp, t, tp)
    // regular (data) link: output port fp of object f -> input port tp of object t
    n = length(scs_m.objs) + 1;
    scs_m.objs(n) = scicos_link(from=[f fp 0], to=[t tp 1], ct=[1 1]);
    b = scs_m.objs(f); b.graphics.pout(fp) = n; scs_m.objs(f) = b;
    b = scs_m.objs(t); b.graphics.pin(tp)  = n; scs_m.objs(t) = b;
endfunction

function scs_m = xh_elink(scs_m, f, fp, t, tp)
    // activation link: event output fp of f -> event input tp of t
    n = length(scs_m.objs) + 1;
    scs_m.objs(n) = scicos_link(from=[f fp 0], to=[t tp 1], ct=[5 -1]);
    b = scs_m.objs(f); b.graphics.peout(fp) = n; scs_m.objs(f) = b;
    b = scs_m.objs(t); b.graphics.pein(tp)  = n; scs_m.objs(t) = b;
endfunction

// ---------------------------------------------------------------- blocks
function b = xh_clock(dt, t0)
    // CLOCK_c (superblock): parameters live in the inner EVTDLY_c
    b = CLOCK_c("define");
    for i = 1:length(b.model.rpar.objs)
        o = b.model.rpar.objs(i);
        if typeof(o) == "Block" & o.gui == "EVTDLY_c" then
            o.graphics.exprs = [msprintf("%.17g", dt); msprintf("%.17g", t0)];
            o.model.rpar = [dt; t0]; o.model.firing = t0;
            b.model.rpar.objs(i) = o;
        end
    end
endfunction

function b = xh_step(tstep, v0, v1)
    // STEP_FUNCTION (superblock): parameters live in the inner STEP block
    b = STEP_FUNCTION("define");
    for i = 1:length(b.model.rpar.objs)
        o = b.model.rpar.objs(i);
        if typeof(o) == "Block" & o.gui == "STEP" then
            o.graphics.exprs = [msprintf("%.17g", tstep); msprintf("%.17g", v0); msprintf("%.17g", v1)];
            o.model.rpar = [v0; v1]; o.model.firing = tstep;
            b.model.rpar.objs(i) = o;
        end
    end
endfunction

function b = xh_gensin(M, F, P, sM, sF, sP)
    // GENSIN_f: M*sin(F*t + P); sM/sF/sP = the expressions as typed in the dialog
    b = GENSIN_f("define");
    b.graphics.exprs = [sM; sF; sP]; b.model.rpar = [M; F; P];
endfunction

function b = xh_time()
    b = TIME_f("define");
endfunction

function b = xh_const(c)
    b = CONST_m("define");
    b.graphics.exprs = msprintf("%.17g", c); b.model.rpar = c;
endfunction

function b = xh_samphold()
    b = SAMPHOLD_m("define");
endfunction

function b = xh_dollar(z0)
    // DOLLAR_m, unit delay with its own event input (inherit = 0)
    b = DOLLAR_m("define");
    b.graphics.exprs = [msprintf("%.17g", z0); "0"]; b.model.dstate = z0;
endfunction

function b = xh_delay(T, u0, N)
    b = TIME_DELAY("define");
    b.graphics.exprs = [msprintf("%.17g", T); msprintf("%.17g", u0); string(N)];
    b.model.rpar = [T; u0]; b.model.ipar = N;
endfunction

function b = xh_integral(x0, reinit, satur, maxp, lowp)
    b = INTEGRAL_m("define");
    b.graphics.exprs = [msprintf("%.17g", x0); string(reinit); string(satur); ..
                        msprintf("%.17g", maxp); msprintf("%.17g", lowp)];
    b.model.state = x0;
    if satur <> 0 then
        b.model.rpar = [maxp; lowp]; b.model.nzcross = 1; b.model.nmode = 1;
    else
        b.model.rpar = []; b.model.nzcross = 0; b.model.nmode = 0;
    end
    if reinit <> 0 then
        b.model.in = [1; 1]; b.model.in2 = [1; 1]; b.model.intyp = [1; 1];
        b.model.evtin = 1;
        b.graphics.pin = [0; 0]; b.graphics.pein = 0;
    end
endfunction

function b = xh_saturation(up, lo, zc)
    b = SATURATION("define");
    b.graphics.exprs = [msprintf("%.17g", up); msprintf("%.17g", lo); string(zc)];
    b.model.rpar = [up; lo];
    if zc <> 0 then
        b.model.nzcross = 2; b.model.nmode = 1;
    else
        b.model.nzcross = 0; b.model.nmode = 0;
    end
endfunction

function b = xh_sum2(s1, s2)
    // SUMMATION with two inputs and signs [s1; s2]
    b = SUMMATION("define");
    b.graphics.exprs = sci2exp([s1; s2]); b.model.ipar = [s1; s2];
endfunction

function b = xh_mux(n)
    b = MUX("define");
    b.graphics.exprs = string(n); b.model.in = -[1:n]'; b.model.ipar = n;
    b.graphics.pin = zeros(n, 1);
endfunction

function b = xh_split(n)
    // data split with n outputs
    b = SPLIT_f("define");
    b.model.out = -ones(n, 1); b.graphics.pout = zeros(n, 1);
endfunction

function b = xh_clksplit()
    b = CLKSPLIT_f("define");
endfunction

function b = xh_tows(N, name)
    // TOWS_c, own event input (inherit = 0), buffer N samples, workspace variable `name`
    b = TOWS_c("define");
    b.graphics.exprs = [string(N); name; "0"];
    b.model.ipar = [N; length(name); ascii(name)'];
endfunction

// ---------------------------------------------------------------- output
function xh_write(M, path, header)
    // full double precision; header (a string) is written as a "# ..." comment line
    fd = mopen(path, "wt");
    mfprintf(fd, "# %s\n", header);
    fmt = strcat(repmat("%.17g", 1, size(M, 2)), ",") + "\n";
    mfprintf(fd, fmt, M);
    mclose(fd);
endfunction
