#!/usr/bin/env bash
# Runs every test: the Rust workspace tests (model, FMI layer, CLI, builder, and
# the integration tests that load the packed FMU), then the Python tests that
# load it with fmpy, then the fmpy example. Benchmarks are compiled, not run.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
source "$(dirname "${BASH_SOURCE[0]}")/portable.sh" --test
# The adversarial suite (tests/adversarial.rs) adds a valgrind leak run when valgrind
# is installed; try to install it, but never fail the tests for it (offline, no root).
if ! command -v valgrind >/dev/null 2>&1; then
  _sudo=(); [ "$(id -u)" = 0 ] || _sudo=(sudo -n)
  if command -v apt-get >/dev/null 2>&1 && "${_sudo[@]}" true 2>/dev/null; then
    DEBIAN_FRONTEND=noninteractive timeout 300 "${_sudo[@]}" apt-get install -y -qq --no-install-recommends valgrind >/dev/null 2>&1 \
      || echo "==> valgrind could not be installed: the adversarial suite skips its valgrind run"
  fi
fi
echo "==> building the FMU and the CLI"
cargo build --release -q --workspace
cargo run --release -q -p fmu-build -- ${FMU_PLATFORMS:+--platforms "$FMU_PLATFORMS"} --params data/default.toml --out "$CARGO_TARGET_DIR/fmu/QualityRail.fmu"
echo "==> Rust tests"
cargo test --release --workspace
echo "==> benchmarks compile"
cargo bench --workspace --no-run -q
echo "==> Python tests (fmpy)"
python -m pytest -q tests/python
echo "==> fmpy example"
python examples/fmpy_braking.py "$CARGO_TARGET_DIR/fmu/QualityRail.fmu" > /dev/null
echo "all tests passed"
