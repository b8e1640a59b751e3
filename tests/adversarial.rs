//! The adversarial suite (issue #12): compiles tests/adversarial/adversarial.c with the
//! system C compiler (with `-fsanitize=address,undefined` where it works), and runs it
//! on the packed FMU's binary: the cases, every function with a NULL
//! component, the FMI 2.0 call-order matrix, a seeded fuzz of ≥ 10⁶ steps with the
//! default parameters and as many with every effect on, and instantiate/free cycles
//! with FMU states left unfreed (LeakSanitizer at exit; valgrind where installed).
//!
//! Needs target/fmu/QualityRail.fmu (scripts/test.sh packs it first; QUALITYRAIL_FMU
//! overrides the path) and `cc`. ADVERSARIAL_SEED and ADVERSARIAL_STEPS (fuzzed steps
//! per parameter set) override the defaults; a failing case prints the seed and the
//! call sequence that reproduces it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use qualityrail_model::Params;

mod common;
#[path = "../crates/model/tests/common/all_effects.rs"]
mod all_effects;
use all_effects::all_effects;
use common::{fmu_path, url_of};

const SOURCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/adversarial/adversarial.c");
const DEFAULT_SEED: u64 = 0x5eed_0012_adf0_0d01;
const DEFAULT_STEPS: u64 = 1_000_000;
const TIMEOUT: Duration = Duration::from_secs(600);

/// The default set with every `[effects.*]` table on and a force lag, as a parameter file.
fn all_effects_toml() -> String {
    let p = all_effects();
    let text = p.to_toml_string();
    Params::from_toml_str(&text, "all effects").expect("valid parameter set");
    text
}

/// Run `cmd`, killing it after [`TIMEOUT`]; (exit code, stdout, stderr).
fn run(mut cmd: Command) -> (Option<i32>, String, String) {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    let out = child.stdout.take().unwrap();
    let err = child.stderr.take().unwrap();
    let read = |mut r: Box<dyn std::io::Read + Send>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            let mut bytes = Vec::new();
            r.read_to_end(&mut bytes).ok();
            s.push_str(&String::from_utf8_lossy(&bytes));
            s
        })
    };
    let (o, e) = (read(Box::new(out)), read(Box::new(err)));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status.code();
        }
        if start.elapsed() > TIMEOUT {
            child.kill().ok();
            child.wait().ok();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    (status, o.join().unwrap(), e.join().unwrap())
}

/// Compile the importer; `sanitize`: with ASan + UBSan. `None` if the compiler cannot.
fn compile(out: &Path, sanitize: bool) -> Option<PathBuf> {
    let exe = out.join(if sanitize { "adversarial-san" } else { "adversarial" });
    let mut cmd = Command::new("cc");
    cmd.args(["-std=c11", "-D_GNU_SOURCE", "-O1", "-g", "-Wall", "-Wextra", "-Wno-unused-parameter"]);
    if sanitize {
        cmd.args(["-fsanitize=address,undefined", "-fno-omit-frame-pointer", "-fno-sanitize-recover=undefined"]);
    }
    cmd.arg(SOURCE).arg("-o").arg(&exe).args(["-ldl", "-lm"]);
    let (code, o, e) = run(cmd);
    if code != Some(0) {
        assert!(sanitize, "cc failed to compile {SOURCE}:\n{o}\n{e}");
        eprintln!("adversarial: cc cannot build with -fsanitize=address,undefined here ({e}); without sanitizers");
        return None;
    }
    assert!(!e.contains("warning:"), "compiler warnings in {SOURCE}:\n{e}");
    if sanitize {
        // Probe: some systems compile but cannot run sanitized programs (e.g. ptrace limits).
        let (code, _, e) = run(Command::new(&exe));
        if code != Some(2) {
            eprintln!("adversarial: the sanitized build does not run here ({e}); without sanitizers");
            return None;
        }
    }
    Some(exe)
}

fn summary_value(summary: &str, key: &str) -> i64 {
    summary
        .split_whitespace()
        .find_map(|kv| kv.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("{key} missing in {summary}"))
        .parse()
        .unwrap()
}

#[test]
fn adversarial_importer_finds_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let keep = std::env::var_os("ADVERSARIAL_KEEP").is_some();
    let dir = if keep { DirGuard::Kept(tmp.keep()) } else { DirGuard::Temp(tmp) };
    let fmu = dir.path().join("fmu");
    let file = std::fs::File::open(fmu_path()).unwrap();
    zip::ZipArchive::new(file).unwrap().extract(&fmu).unwrap();
    let md = std::fs::read_to_string(fmu.join("modelDescription.xml")).unwrap();
    let guid = md.split("guid=\"").nth(1).unwrap().split('"').next().unwrap().to_string();
    let packed = std::fs::read(fmu.join("resources").join(qualityrail_fmu::PARAMS_RESOURCE)).unwrap();
    assert_eq!(
        qualityrail_fmu::guid_for(&packed),
        guid,
        "the packed FMU was built from other sources than this test: repack it (scripts/test.sh)"
    );
    let so = fmu.join("binaries/linux64/QualityRail.so");
    // "Effects on": the same binary with a parameter file that turns every effect on
    // (so another GUID).
    let effects = dir.path().join("effects-resources");
    std::fs::create_dir_all(&effects).unwrap();
    let text = all_effects_toml();
    std::fs::write(effects.join(qualityrail_fmu::PARAMS_RESOURCE), &text).unwrap();
    let effects_guid = qualityrail_fmu::guid_for(text.as_bytes());
    let vrs: Vec<String> = ["slip", "load", "speed", "wetness", "force", "mu", "slip_stiffness", "x1", "y1", "y2", "x0"]
        .iter()
        .map(|n| {
            let v = qualityrail_fmu::interface().variables.iter().find(|v| v.name == *n).unwrap();
            format!("{n}={}", v.value_reference)
        })
        .collect();
    let seed = std::env::var("ADVERSARIAL_SEED")
        .ok()
        .map(|s| u64::from_str_radix(s.trim_start_matches("0x"), 16).expect("ADVERSARIAL_SEED in hex"))
        .unwrap_or(DEFAULT_SEED);
    let steps: u64 = std::env::var("ADVERSARIAL_STEPS").ok().map(|s| s.parse().unwrap()).unwrap_or(DEFAULT_STEPS);
    let args = |mode: &str| -> Vec<String> {
        vec![
            mode.to_string(),
            so.display().to_string(),
            url_of(&fmu.join("resources")),
            guid.clone(),
            url_of(&effects),
            effects_guid.clone(),
            "{00000000-0000-0000-0000-000000000000}".to_string(),
            format!("{seed:#x}"),
            steps.to_string(),
            vrs.join(","),
        ]
    };

    // The suite, sanitized where the compiler can.
    let sanitized = compile(dir.path(), true);
    let exe = sanitized.clone().or_else(|| compile(dir.path(), false)).unwrap();
    if std::env::var_os("ADVERSARIAL_KEEP").is_some() {
        // Keep the unpacked FMU and the binaries to rerun the importer by hand.
        println!("adversarial: {} {}", exe.display(), args("suite").iter().map(|a| format!("'{a}'")).collect::<Vec<_>>().join(" "));
    }
    let mut cmd = Command::new(&exe);
    cmd.args(args("suite"))
        .env("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1:exitcode=86")
        .env("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1");
    let start = Instant::now();
    let (code, out, err) = run(cmd);
    let elapsed = start.elapsed();
    let failures: Vec<&str> = out.lines().filter(|l| !l.starts_with("CASE ")).collect();
    let report = failures.join("\n");
    let summary = out.lines().find(|l| l.starts_with("SUMMARY ")).unwrap_or_else(|| {
        panic!("the importer stopped without a summary (exit {code:?}, a crash?) after:\n{}\n{err}", tail(&out))
    });
    println!("{report}\nadversarial: {} in {:.1} s", if sanitized.is_some() { "ASan+UBSan" } else { "no sanitizers" }, elapsed.as_secs_f64());
    assert!(!err.contains("ERROR: AddressSanitizer") && !err.contains("ERROR: LeakSanitizer"), "sanitizer report:\n{err}");
    assert!(!err.contains("runtime error:"), "UBSan report:\n{err}");
    assert_eq!(code, Some(0), "exit {code:?}:\n{report}\n{err}");
    assert_eq!(summary_value(summary, "failures"), 0, "{report}");
    assert_eq!(summary_value(summary, "nonfinite_ok"), 0);
    assert_eq!(summary_value(summary, "errors_without_message"), 0);
    assert_eq!(summary_value(summary, "unexpected_errors"), 0);
    assert_eq!(summary_value(summary, "guard_errors"), 0, "the model's bounds keep every output finite");
    for key in ["fuzz_steps_default", "fuzz_steps_effects"] {
        assert!(summary_value(summary, key) as u64 >= steps, "{key}: {summary}");
    }

    // A leak run under valgrind (the plain build; valgrind and ASan do not mix).
    if Command::new("valgrind").arg("--version").output().is_err() {
        println!("adversarial: valgrind is not installed: the valgrind leak run is skipped (LeakSanitizer ran)");
        return;
    }
    let plain = if sanitized.is_some() { compile(dir.path(), false).unwrap() } else { exe };
    let mut cmd = Command::new("valgrind");
    cmd.args([
        "--leak-check=full",
        "--show-leak-kinds=definite,indirect",
        "--errors-for-leak-kinds=definite,indirect",
        "--error-exitcode=99",
    ])
    .arg(&plain)
    .args(args("leaks"));
    let (code, out, err) = run(cmd);
    let lost: Vec<&str> = err.lines().filter(|l| l.contains("lost:") || l.contains("ERROR SUMMARY") || l.contains("All heap blocks")).collect();
    println!("valgrind leak run: {}", lost.join(" | "));
    assert_eq!(code, Some(0), "valgrind reports errors or leaks:\n{err}\n{}", tail(&out));
    assert!(err.contains("ERROR SUMMARY: 0 errors"), "{err}");
    for kind in ["definitely lost:", "indirectly lost:"] {
        if let Some(line) = err.lines().find(|l| l.contains(kind)) {
            assert!(line.contains(&format!("{kind} 0 bytes")), "{line}");
        }
    }
}

/// The working directory: removed at the end unless ADVERSARIAL_KEEP is set.
enum DirGuard {
    Temp(tempfile::TempDir),
    Kept(PathBuf),
}

impl DirGuard {
    fn path(&self) -> &Path {
        match self {
            DirGuard::Temp(t) => t.path(),
            DirGuard::Kept(p) => p,
        }
    }
}

fn tail(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(40)..].join("\n")
}
