// Helpers for the palette cases (case_ev_*.sce, ...), after lib.sce: Xcos's composite
// blocks keep their dialog in an inner block, which set_inner fills (do_eval then
// re-evaluates it, as Xcos does when a file is opened).
function b = set_inner(b, gui, exprs)
  for i = 1:length(b.model.rpar.objs)
    o = b.model.rpar.objs(i);
    if typeof(o) == "Block" & o.gui == gui then
      o.graphics.exprs = exprs;
      b.model.rpar.objs(i) = o;
    end
  end
endfunction

// TOWS_c "Y" on the event output (c, pc) of a block already in the diagram, recording
// output (a, pa); the event is shared through a CLKSPLIT_f when `split` > 0 (its other
// output then goes to (split, 1))
function scs_m = record_on(scs_m, a, pa, c, pc, n)
  [scs_m, t] = add(scs_m, TOWS_c("define"), [string(n); "Y"; "0"]);
  scs_m = lnk(scs_m, a, pa, t, 1);
  scs_m = elnk(scs_m, c, pc, t, 1);
endfunction

// a MUX of n inputs
function b = mux(n)
  b = MUX("define"); b.graphics.exprs = string(n);
  b.model.in = -[1:n]'; b.model.ipar = n; b.graphics.pin = zeros(n, 1);
endfunction
