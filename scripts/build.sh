#!/usr/bin/env bash
# Builds target/fmu/QualityRail.fmu from the bundled (assumed) default parameters
# and runs the main job on them: traction-curve plots, `qualityrail eval` on the
# sample input, the fmpy examples (a braking; the shunting co-simulation) and a
# diagnosis of a synthetic rig campaign whose effect the base model lacks.
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
source "$(dirname "${BASH_SOURCE[0]}")/portable.sh"
mkdir -p out
echo "==> building the FMU"
cargo run --release -q -p fmu-build -- ${FMU_PLATFORMS:+--platforms "$FMU_PLATFORMS"} --params data/default.toml --out "$CARGO_TARGET_DIR/fmu/QualityRail.fmu"
echo "==> building the qualityrail CLI"
cargo build --release -q -p qualityrail-cli
QR="$CARGO_TARGET_DIR/release/qualityrail"
echo "==> traction curves -> out/curves.png"
"$QR" plot --params data/default.toml --out out/curves.png
echo "==> qualityrail eval data/sample_input.csv -> out/sample_forces.csv"
"$QR" eval --params data/default.toml --input data/sample_input.csv --output out/sample_forces.csv
echo "==> fmpy co-simulation example"
python examples/fmpy_braking.py "$CARGO_TARGET_DIR/fmu/QualityRail.fmu"
echo "==> fmpy shunting example (one FMU instance per road axle) -> out/shunting_*.png, out/shunting_capacity.csv"
python examples/shunting.py "$CARGO_TARGET_DIR/fmu/QualityRail.fmu" --out out
echo "==> diagnosis demo: a synthetic rig campaign with a relaxation lag the base model lacks -> out/diagnosis/"
mkdir -p out/diagnosis
"$QR" rig --effect relaxation_lag=1 --seed 1 --out out/diagnosis_campaign.csv
"$QR" diagnose --data out/diagnosis_campaign.csv --json out/diagnosis/diagnosis.json --report out/diagnosis --augmented out/diagnosis/augmented.toml
