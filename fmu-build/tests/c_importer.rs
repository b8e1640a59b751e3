//! The C-importer benchmark (`benches/c_importer/step_bench.c`, issue #11) cannot rot:
//! it compiles with the system C compiler without warnings and runs a few steps of every
//! case on the QualityRail library cargo built for this test run, every call answering
//! fmi2OK. Nothing is asserted about the times (that is the benchmark's business:
//! `cargo bench -p fmu-build --bench c_importer`).

use std::path::PathBuf;
use std::process::Command;

use fmu_build::{loader, workspace_root, DEFAULT_PARAMS};

const SOURCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/c_importer/step_bench.c");

/// The qualityrail-fmu cdylib cargo built next to this test executable.
fn dependency_cdylib() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let so = exe
        .parent()
        .unwrap()
        .join(format!("{}qualityrail_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX));
    assert!(so.is_file(), "{} not found: cargo no longer puts the cdylib of a dependency there; adapt this test", so.display());
    so
}

fn vrs(names: &[&str]) -> String {
    let iface = qualityrail_fmu::interface();
    names
        .iter()
        .map(|n| iface.variables.iter().find(|v| v.name == *n).unwrap().value_reference.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
#[cfg(target_os = "linux")]
fn step_bench_compiles_and_runs_a_few_steps() {
    let tmp = tempfile::tempdir().unwrap();
    let exe = tmp.path().join("step_bench");
    let out = Command::new("cc")
        .args(["-O2", "-std=c11", "-D_GNU_SOURCE", "-Wall", "-Wextra"])
        .arg(SOURCE)
        .arg("-o")
        .arg(&exe)
        .args(["-ldl", "-lm"])
        .output()
        .expect("running cc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "cc failed on {SOURCE}:\n{stderr}");
    assert!(!stderr.contains("warning:"), "compiler warnings in {SOURCE}:\n{stderr}");

    // The library with the default parameter file as its resources.
    let resources = tmp.path().join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    let params = std::fs::read(workspace_root().join(DEFAULT_PARAMS)).unwrap();
    std::fs::write(resources.join(qualityrail_fmu::PARAMS_RESOURCE), &params).unwrap();
    let guid = qualityrail_fmu::guid_for(&params);
    let uri = loader::file_uri(&resources).unwrap();
    let so = dependency_cdylib();
    let spec = |label: &str, inputs: &str| {
        format!(
            "{label}|{}|{guid}|{uri}|{}|{}|{inputs}",
            so.display(),
            vrs(&["slip", "load", "speed", "wetness"]),
            vrs(&["force", "mu", "slip_stiffness", "x1", "y1", "y2"])
        )
    };
    let run = Command::new(&exe).args(["3000", "2", &spec("tyre", "tyre"), &spec("ones", "ones")]).output().expect("running step_bench");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "step_bench failed ({}):\n{stdout}\n{}", run.status, String::from_utf8_lossy(&run.stderr));
    for label in ["tyre", "ones"] {
        for case in ["set4_step_get6_vary", "set4_step_get6_held", "step_only"] {
            let line = stdout
                .lines()
                .find(|l| l.starts_with(&format!("RESULT label={label} case={case} ")))
                .unwrap_or_else(|| panic!("no result for {label} {case} in:\n{stdout}"));
            let ns: f64 = line.split("ns_median=").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
            assert!(ns.is_finite() && ns > 0.0, "{line}");
        }
        let sum: f64 = stdout
            .lines()
            .find_map(|l| l.strip_prefix(&format!("CHECKSUM label={label} sum=")))
            .unwrap_or_else(|| panic!("no checksum for {label}"))
            .parse()
            .unwrap();
        assert!(sum.is_finite() && sum != 0.0, "the outputs were read: {sum}");
    }
}
