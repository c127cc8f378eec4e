// Helpers to build scs_m diagrams by script (Scilab 6.1.1), used by cases.sce.
// Blocks are added with add(); data links with lnk(), activation links with elnk();
// fan-out goes through SPLIT_f / CLKSPLIT_f blocks (split(), esplit()), as in a drawn diagram.
loadXcosLibs(); loadScicos();
// a modal message box would hang a headless run: print it instead
funcprot(0);
function messagebox(m, varargin)
  mprintf("xcos message: %s\n", strcat(string(m), " "));
endfunction

function scs_m = new_diagram(tf)
  scs_m = scicos_diagram();
  scs_m.props.tf = tf;
  // [atol rtol ttol deltat scale solver(0 = LSodar) hmax]
  scs_m.props.tol = [1e-10; 1e-10; 1e-10; 100001; 0; 0; 1e-2];
endfunction

function [scs_m, k] = add(scs_m, b, exprs)
  if argn(2) > 2 then b.graphics.exprs = exprs; end
  k = length(scs_m.objs) + 1;
  b.graphics.orig = [60 * k, 0]; b.graphics.sz = [40, 40];
  scs_m.objs(k) = b;
endfunction

function scs_m = lnk(scs_m, a, pa, b, pb)
  k = length(scs_m.objs) + 1;
  scs_m.objs(k) = scicos_link(from=[a pa 0], to=[b pb 1]);
  o = scs_m.objs(a); o.graphics.pout(pa) = k; scs_m.objs(a) = o;
  o = scs_m.objs(b); o.graphics.pin(pb) = k; scs_m.objs(b) = o;
endfunction

function scs_m = elnk(scs_m, a, pa, b, pb)
  k = length(scs_m.objs) + 1;
  scs_m.objs(k) = scicos_link(from=[a pa 0], to=[b pb 1], ct=[5 -1]);
  o = scs_m.objs(a); o.graphics.peout(pa) = k; scs_m.objs(a) = o;
  o = scs_m.objs(b); o.graphics.pein(pb) = k; scs_m.objs(b) = o;
endfunction

// output (a, pa) to every (targets(i, 1), targets(i, 2)), through a chain of SPLIT_f
function scs_m = fan(scs_m, a, pa, targets)
  n = size(targets, 1);
  if n == 1 then scs_m = lnk(scs_m, a, pa, targets(1, 1), targets(1, 2)); return; end
  [scs_m, s] = add(scs_m, SPLIT_f("define"));
  o = scs_m.objs(s); o.model.out = -ones(n, 1); o.graphics.pout = zeros(n, 1); scs_m.objs(s) = o;
  scs_m = lnk(scs_m, a, pa, s, 1);
  for i = 1:n
    scs_m = lnk(scs_m, s, i, targets(i, 1), targets(i, 2));
  end
endfunction

function scs_m = efan(scs_m, a, pa, targets)
  n = size(targets, 1);
  if n == 1 then scs_m = elnk(scs_m, a, pa, targets(1, 1), targets(1, 2)); return; end
  prev = a; pprev = pa;
  for i = 1:n-1
    [scs_m, s] = add(scs_m, CLKSPLIT_f("define"));
    scs_m = elnk(scs_m, prev, pprev, s, 1);
    scs_m = elnk(scs_m, s, 1, targets(i, 1), targets(i, 2));
    prev = s; pprev = 2;
  end
  scs_m = elnk(scs_m, prev, pprev, targets(n, 1), targets(n, 2));
endfunction

function b = clock_c(period, t0)
  b = CLOCK_c("define");
  for i = 1:length(b.model.rpar.objs)
    o = b.model.rpar.objs(i);
    if typeof(o) == "Block" & o.gui == "EVTDLY_c" then
      o.graphics.exprs = [string(period); string(t0)]; o.model.rpar = [period; t0];
      o.model.firing = t0;
      b.model.rpar.objs(i) = o;
    end
  end
endfunction

// TOWS_c "Y" on a CLOCK_c(dt, 0) fed by (a, pa); returns the diagram
function scs_m = record_y(scs_m, a, pa, dt, n)
  [scs_m, t] = add(scs_m, TOWS_c("define"), [string(n); "Y"; "0"]);
  [scs_m, c] = add(scs_m, clock_c(dt, 0));
  scs_m = lnk(scs_m, a, pa, t, 1);
  scs_m = elnk(scs_m, c, 1, t, 1);
endfunction

// export, re-import, simulate; write NAME.zcos, NAME.xcos and NAME.csv (t, then Y's columns),
// and NAME.V.csv (t, v) for each other TOWS_c variable V in `others`
function finish(scs_m, name, others)
  %cpr = list(); needcompile = 4;
  [%scicos_context, ierr] = script2var(scs_m.props.context, struct());
  [scs_m, %cpr, needcompile, ok] = do_eval(scs_m, %cpr, %scicos_context);
  if ~ok then error(name + ": do_eval failed"); end
  xcosDiagramToScilab(name + ".zcos", scs_m);
  xcosDiagramToScilab(name + ".xcos", scs_m);
  importXcosDiagram(name + ".zcos");
  Info = scicos_simulate(scs_m, list(), "nw");
  fd = mopen(name + ".csv", "w");
  hdr = "t";
  for j = 1:size(Y.values, 2); hdr = hdr + ",y" + string(j); end
  mfprintf(fd, "%s\n", hdr);
  for i = 1:size(Y.time, 1)
    mfprintf(fd, "%.17g", Y.time(i));
    for j = 1:size(Y.values, 2); mfprintf(fd, ",%.17g", Y.values(i, j)); end
    mfprintf(fd, "\n");
  end
  mclose(fd);
  if argn(2) > 2 then
    for k = 1:size(others, "*")
      execstr("V = " + others(k) + ";");
      fd = mopen(name + "." + others(k) + ".csv", "w");
      mfprintf(fd, "t,v\n");
      for i = 1:size(V.time, 1); mfprintf(fd, "%.17g,%.17g\n", V.time(i), V.values(i, 1)); end
      mclose(fd);
    end
  end
  mprintf("%s: %d rows, %d columns\n", name, size(Y.time, 1), size(Y.values, 2));
endfunction
