//! One co-simulation step through a plain C importer (issue #11): no crate of ours
//! between the master and the FMU. Compiles `benches/c_importer/step_bench.c` with the
//! system C compiler (`cc -O2`) and runs it, pinned to one core with `taskset` where
//! that is installed, on
//!
//! * `QualityRail`: the packed tyre FMU `target/fmu/QualityRail.fmu` (unpacked here;
//!   `QUALITYRAIL_FMU` overrides the path), inputs slip, load, speed, wetness, outputs
//!   force, mu, slip_stiffness, x1, y1, y2;
//! * `empty`: the FMI layer's empty model (`fmi2_export::empty`, built here as the
//!   `empty_fmu` example of fmi2-export), inputs u0..u3, outputs y0..y5: the layer's own
//!   cost;
//! * `Dahlquist`, only when `REFERENCE_DAHLQUIST_SO` names a Dahlquist binary built
//!   locally from the Modelica Reference-FMUs (`scripts/reference-dahlquist.sh` builds
//!   one from a checkout; nothing of theirs is in this repository), for a comparison in
//!   the same run: set k, x, k, x (= 1), step, get time, x, der(x), k, x, der(x).
//!
//! For each it prints ns per step (CPU time of the benchmarking thread; fastest, median
//! and slowest of the rounds, the rounds of all FMUs interleaved) for
//! `set4_step_get6_vary` (every input changes every step), `set4_step_get6_held` (only
//! the slip changes; load, speed and wetness are set to the same values: the usual case
//! inside one communication step of a master) and `step_only`, and the ratios to
//! Dahlquist when it ran. Not a test: nothing is asserted about the times.
//!
//! Run (after `cargo run --release -p fmu-build`, which packs QualityRail.fmu, and
//! `source scripts/env.sh`, which provides libclang for fmu-build's dev-dependencies):
//! `cargo bench -p fmu-build --bench c_importer`
//! Environment: `C_BENCH_STEPS` (steps per round, default 2000000), `C_BENCH_ROUNDS`
//! (default 7), `C_BENCH_CPU` (the core to pin to, default the last one),
//! `REFERENCE_DAHLQUIST_SO`, `REFERENCE_DAHLQUIST_GUID` (default the Reference-FMUs'
//! instantiation token of Dahlquist).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_build::{cargo_build, loader, workspace_root};

const SOURCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/c_importer/step_bench.c");
const DAHLQUIST_GUID: &str = "{221063D2-EF4A-45FE-B954-B5BFEEA9A59B}";
const CASES: [&str; 3] = ["set4_step_get6_vary", "set4_step_get6_held", "step_only"];

fn env_or(name: &str, default: &str) -> String {
    std::env::var(name).unwrap_or_else(|_| default.to_string())
}

fn vr(name: &str) -> u32 {
    qualityrail_fmu::interface()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

fn vrs(names: &[&str]) -> String {
    names.iter().map(|n| vr(n).to_string()).collect::<Vec<_>>().join(",")
}

/// Unpacks QualityRail.fmu into `dir`: (binary, GUID, resource URI).
fn unpack_qualityrail(dir: &Path) -> (PathBuf, String, String) {
    let fmu = std::env::var_os("QUALITYRAIL_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target/fmu/QualityRail.fmu"));
    let file = std::fs::File::open(&fmu)
        .unwrap_or_else(|e| panic!("{}: {e}; run `cargo run --release -p fmu-build` first, which packs it", fmu.display()));
    zip::ZipArchive::new(file).expect("an FMU archive").extract(dir).expect("unpacking the FMU");
    let md = std::fs::read_to_string(dir.join("modelDescription.xml")).expect("modelDescription.xml");
    let (guid, id) = loader::read_identity(&md).expect("guid and modelIdentifier");
    let uri = loader::file_uri(&dir.join("resources")).expect("resource URI");
    (loader::Fmu::binary_path(dir, &id), guid, uri)
}

/// Builds the `empty_fmu` example of fmi2-export in release; its library.
fn build_empty() -> PathBuf {
    let manifest = workspace_root().join("Cargo.toml");
    let layout = cargo_build::metadata(&manifest).unwrap_or_else(|e| panic!("{e}"));
    let status = Command::new(cargo_build::cargo_program())
        .args(["build", "--release", "-q", "-p", "fmi2-export", "--example", "empty_fmu", "--manifest-path"])
        .arg(&manifest)
        .status()
        .expect("running cargo build");
    assert!(status.success(), "building the empty_fmu example failed ({status})");
    cargo_build::cdylib_path(&layout.target_directory.join("release"), "examples", "empty_fmu")
}

fn main() {
    let tmp = tempfile::tempdir().expect("a temporary directory");
    let exe = tmp.path().join("step_bench");
    let cc = Command::new("cc")
        .args(["-O2", "-std=c11", "-D_GNU_SOURCE", "-Wall", "-Wextra"])
        .arg(SOURCE)
        .arg("-o")
        .arg(&exe)
        .args(["-ldl", "-lm"])
        .status()
        .expect("running cc (the system C compiler)");
    assert!(cc.success(), "cc failed to compile {SOURCE}");

    let qr_dir = tmp.path().join("QualityRail");
    let (qr_so, qr_guid, qr_uri) = unpack_qualityrail(&qr_dir);
    let empty_so = build_empty();
    let empty_vr = |from: u32| (from..from + if from == 0 { 4 } else { 6 }).map(|v| v.to_string()).collect::<Vec<_>>().join(",");
    let mut specs = vec![
        format!(
            "QualityRail|{}|{qr_guid}|{qr_uri}|{}|{}|tyre",
            qr_so.display(),
            vrs(&["slip", "load", "speed", "wetness"]),
            vrs(&["force", "mu", "slip_stiffness", "x1", "y1", "y2"])
        ),
        format!("empty|{}|{}|-|{}|{}|tyre", empty_so.display(), fmi2_export::empty::GUID, empty_vr(0), empty_vr(fmi2_export::empty::N_IN)),
    ];
    if let Ok(so) = std::env::var("REFERENCE_DAHLQUIST_SO") {
        // Dahlquist: time (0), x (1), der(x) (2), k (3); k and x set to 1 every step (so x
        // never decays into subnormal numbers, which would measure the FPU's slow path).
        let guid = env_or("REFERENCE_DAHLQUIST_GUID", DAHLQUIST_GUID);
        specs.push(format!("Dahlquist|{so}|{guid}|-|1,3,1,3|0,1,2,3,1,2|ones"));
    }

    let steps = env_or("C_BENCH_STEPS", "2000000");
    let rounds = env_or("C_BENCH_ROUNDS", "7");
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cpu = env_or("C_BENCH_CPU", &(cpus - 1).to_string());
    let taskset = Command::new("taskset").arg("--version").output().is_ok_and(|o| o.status.success());
    let mut cmd = if taskset {
        let mut c = Command::new("taskset");
        c.args(["-c", &cpu]).arg(&exe);
        c
    } else {
        eprintln!("c_importer: taskset is not installed: the benchmark is not pinned to one core");
        Command::new(&exe)
    };
    cmd.args([&steps, &rounds]).args(&specs);
    println!("c_importer: {steps} steps x {rounds} rounds{}", if taskset { format!(", pinned to core {cpu}") } else { String::new() });
    let out = cmd.output().expect("running the C importer");
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprint!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "the C importer failed ({}):\n{stdout}", out.status);

    // label -> case -> (min, median, max)
    let mut results: BTreeMap<String, BTreeMap<String, [f64; 3]>> = BTreeMap::new();
    for line in stdout.lines().filter(|l| l.starts_with("RESULT ")) {
        let field = |key: &str| {
            line.split_whitespace().find_map(|kv| kv.strip_prefix(&format!("{key}="))).unwrap_or_else(|| panic!("{key} in {line}"))
        };
        let ns = |key: &str| field(key).parse::<f64>().expect("a number");
        results
            .entry(field("label").to_string())
            .or_default()
            .insert(field("case").to_string(), [ns("ns_min"), ns("ns_median"), ns("ns_max")]);
    }
    let order = ["QualityRail", "empty", "Dahlquist"];
    println!("{:<13} {:>34} {:>34} {:>34}", "ns per step", CASES[0], CASES[1], CASES[2]);
    for label in order.iter().filter(|l| results.contains_key(**l)) {
        let row: Vec<String> = CASES
            .iter()
            .map(|c| {
                let [lo, med, hi] = results[*label][*c];
                let ratio = results
                    .get("Dahlquist")
                    .filter(|_| *label != "Dahlquist")
                    .map(|d| format!(" ({:.2}x)", lo / d[*c][0]))
                    .unwrap_or_default();
                format!("{lo:.1} / {med:.1} / {hi:.1}{ratio}")
            })
            .collect();
        println!("{label:<13} {:>34} {:>34} {:>34}", row[0], row[1], row[2]);
    }
    println!("(fastest / median / slowest round; in brackets the fastest round over Dahlquist's fastest)");
}
