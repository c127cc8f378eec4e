#!/bin/sh
# Regenerate the Xcos files and Xcos's output for them (Scilab 6.1.1 from Debian:
# apt-get install -y scilab scilab-full-bin xvfb). Run from this folder; writes ../NAME.{zcos,xcos,csv}.
set -e
cd "$(dirname "$0")"
for f in case_*.sce; do
  ( cd .. && timeout 300 xvfb-run -a scilab-adv-cli -nb -f "gen/$f" -quit < /dev/null 2>&1 \
      | grep -v '^Picked up _JAVA_OPTIONS' | grep -v '^xcos message: No continuous-time state' ) || exit 1
done
