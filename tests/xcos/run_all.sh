#!/bin/sh
# Regenerate every Xcos reference CSV in tests/xcos/ (needs Debian's scilab + scilab-full-bin, 6.1.1).
# Run from anywhere; each script writes <case>.csv next to itself.
set -e
cd "$(dirname "$0")/../.."
for c in skeleton clock_edges samphold_unitdelay_order integrator_of_held delay_of_step saturation_zc integral_limits integral_reinit; do
    echo "== $c"
    scilab-cli -nb -f "tests/xcos/$c.sce" -quit
done
for dt in 1e-3 1e-4; do                  # the paper's diagram (tests/test_mrac_xcos.py)
    echo "== mrac dt=$dt"
    MRAC_DT=$dt scilab-cli -nb -f tests/xcos/mrac.sce -quit < /dev/null
done
