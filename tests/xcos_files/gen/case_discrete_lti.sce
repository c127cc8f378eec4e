// discrete linear systems: DLSS and DLR on a clock between the recording ticks, fed a sine
exec("gen/lib.sce", -1);
scs_m = new_diagram(2.005);
[scs_m, sn] = add(scs_m, GENSIN_f("define"), ["1"; "3"; "0.2"]);
[scs_m, ck] = add(scs_m, clock_c(0.05, 0.005));
[scs_m, ds] = add(scs_m, DLSS("define"), ["[0.5 0.1; 0 0.8]"; "[1; 0.5]"; "[1 0]"; "0.2"; "[0; 1]"]);
[scs_m, dr] = add(scs_m, DLR("define"), ["0.5+z"; "z^2-0.3*z+0.1"]);
[scs_m, m] = add(scs_m, MUX("define"), ["2"]);
scs_m = fan(scs_m, sn, 1, [ds 1; dr 1]);
scs_m = efan(scs_m, ck, 1, [ds 1; dr 1]);
scs_m = lnk(scs_m, ds, 1, m, 1); scs_m = lnk(scs_m, dr, 1, m, 2);
scs_m = record_y(scs_m, m, 1, 0.01, 1000);
finish(scs_m, "discrete_lti");
