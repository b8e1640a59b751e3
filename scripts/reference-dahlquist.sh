#!/usr/bin/env bash
# Builds the Dahlquist model of the Modelica Reference-FMUs (FMI 2.0, Co-Simulation)
# as a plain shared library with -O3, for the C-importer benchmark's comparison
# (fmu-build/benches/c_importer.rs, REFERENCE_DAHLQUIST_SO). Nothing of the
# Reference-FMUs is kept in this repository: give it a checkout of theirs,
#   git clone https://github.com/modelica/Reference-FMUs
# and a directory outside the repository for the result.
#
# Usage: scripts/reference-dahlquist.sh REFERENCE_FMUS_CHECKOUT OUT_DIR
# Prints the path of OUT_DIR/Dahlquist.so. Needs only cc (no CMake): it compiles what
# their CMakeLists.txt compiles for FMI_VERSION=2 (fmi2Functions.c, model.c and
# cosimulation.c in one translation unit, with DISABLE_PREFIX).
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 REFERENCE_FMUS_CHECKOUT OUT_DIR" >&2
  exit 2
fi
SRC="$(cd "$1" && pwd)"
OUT="$2"
for f in include/fmi2Functions.h src/fmi2Functions.c src/cosimulation.c Dahlquist/model.c Dahlquist/config.h; do
  [ -f "$SRC/$f" ] || { echo "$SRC/$f not found: not a Reference-FMUs checkout" >&2; exit 1; }
done
mkdir -p "$OUT"
ALL="$OUT/Dahlquist_all.c"
printf '#define FMI_VERSION 2\n#include "fmi2Functions.c"\n#include "model.c"\n#include "cosimulation.c"\n' > "$ALL"
cc -O3 -shared -fPIC -DDISABLE_PREFIX -I"$SRC/include" -I"$SRC/Dahlquist" -I"$SRC/src" \
  "$ALL" -o "$OUT/Dahlquist.so" -static-libgcc
echo "$OUT/Dahlquist.so"
