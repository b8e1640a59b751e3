//! `qualityrail rig`, `fit` and `validate` through the binary: determinism, the
//! end-to-end path on a small campaign, and the located errors on malformed campaigns.

mod common;

use common::*;
use qualityrail_model::Params;
use std::ffi::OsStr;
use std::path::Path;

fn run(args: &[&OsStr]) -> std::process::Output {
    qualityrail(args)
}

/// A small rig campaign (1 repeat, 200 Hz) at `path`.
fn small_rig(path: &Path, seed: &str, extra: &[&str]) -> std::process::Output {
    let mut args: Vec<&OsStr> = vec!["rig".as_ref(), "--out".as_ref(), path.as_os_str()];
    let options = ["--seed", seed, "--repeats", "1", "--sample-rate-Hz", "200"];
    for a in options.iter().chain(extra) {
        args.push(a.as_ref());
    }
    run(&args)
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn rig_is_deterministic_per_seed() {
    let dir = scratch("rig-seed");
    let (a, b, c) = (dir.join("a.csv"), dir.join("b.csv"), dir.join("c.csv"));
    let out = small_rig(&a, "3", &["--drive"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("20 scenarios, 40 runs"),
        "{}",
        stdout(&out)
    );
    assert!(small_rig(&b, "3", &["--drive"]).status.success());
    assert!(small_rig(&c, "4", &["--drive"]).status.success());
    let (a, b, c) = (
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        std::fs::read(&c).unwrap(),
    );
    assert_eq!(a, b, "same seed, same file");
    assert_ne!(a, c, "another seed, other noise");
    let text = String::from_utf8(a).unwrap();
    assert!(text.starts_with("run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N\ndry_18.5kN_4kmh/brake1,dry_18.5kN_4kmh,0.0000,0.000000,18500,"));
    assert!(text.contains("\nval_wet_23kN_5kmh/drive1,val_wet_23kN_5kmh,"));
}

#[test]
fn bad_rig_options_are_refused() {
    let dir = scratch("rig-bad");
    let path = dir.join("c.csv");
    for (extra, expected) in [
        (vec!["--effect", "squeal=1"], "unknown effect 'squeal' (valid: rolling_resistance, relaxation_lag, judder, thermal, sliding_velocity, asymmetry, load_oscillation, channel_delay)"),
        (vec!["--effect", "judder=-2"], "--effect: effect 'judder=-2': level -2 must be a finite number >= 0"),
        (vec!["--noise-N=-5"], "--noise-N: -5 is not a noise level >= 0 N"),
    ] {
        let out = small_rig(&path, "1", &extra);
        assert_eq!(out.status.code(), Some(1));
        assert!(stderr(&out).contains(expected), "{expected:?} not in {}", stderr(&out));
    }
    assert!(
        files_in(&dir).is_empty(),
        "left behind: {:?}",
        files_in(&dir)
    );
}

#[test]
fn rig_fit_validate_end_to_end() {
    let dir = scratch("end-to-end");
    let data = dir.join("campaign.csv");
    let params = dir.join("fitted.toml");
    let plots = dir.join("plots");
    assert!(small_rig(&data, "11", &[]).status.success());

    let truth = default_params_path();
    let out = run(&[
        "fit".as_ref(),
        "--data".as_ref(),
        data.as_os_str(),
        "--out".as_ref(),
        params.as_os_str(),
        "--truth".as_ref(),
        truth.as_os_str(),
        "--compare-mf".as_ref(),
        "--refine".as_ref(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout(&out);
    for expected in [
        "held out (not used in the fit): val_dry_28kN_15kmh, val_wet_23kN_5kmh",
        "Step 1: defining points per scenario",
        "Step 2: load and speed laws",
        "Step 3: direct least-squares refinement",
        "| val_dry_28kN_15kmh | held out |",
        "| scenario            | used     | QUALITYRAIL RMSE (N) | RMSE / peak | Magic Formula RMSE (N) | RMSE / peak |",
        "| coefficients fitted |",
    ] {
        assert!(report.contains(expected), "{expected:?} not in\n{report}");
    }
    let worst: f64 = report
        .lines()
        .find_map(|l| l.strip_prefix("largest deviation from the truth: "))
        .and_then(|v| v.trim_end_matches(" %").parse().ok())
        .expect("largest deviation line");
    assert!(worst < 2.0, "{worst} %");
    let fitted = Params::from_file(&params).expect("the written file loads");
    let text = std::fs::read_to_string(&params).unwrap();
    assert!(
        text.starts_with("# QUALITYRAIL parameters fitted by `qualityrail fit` to "),
        "{text}"
    );
    assert!((fitted.dry.y1.at_reference / 0.6 - 1.0).abs() < 0.02);

    let out = run(&[
        "validate".as_ref(),
        "--params".as_ref(),
        params.as_os_str(),
        "--data".as_ref(),
        data.as_os_str(),
        "--plots".as_ref(),
        plots.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout(&out);
    assert!(report.contains("noise level estimated from"), "{report}");
    for name in ["val_dry_28kN_15kmh", "val_wet_23kN_5kmh"] {
        let line = report
            .lines()
            .find(|l| l.starts_with(&format!("| {name}")))
            .expect("a row per validation test");
        let ratio: f64 = line
            .trim_end_matches(" |")
            .rsplit("| ")
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        assert!(ratio < 1.2, "{name}: RMSE / noise {ratio}");
    }
    assert_eq!(
        files_in(&plots),
        ["dry_15kmh.png", "parity.png", "wet_5kmh.png"]
    );
    for f in files_in(&plots) {
        let bytes = std::fs::read(plots.join(&f)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f}");
        assert!(bytes.len() > 20_000, "{f}: {} bytes", bytes.len());
    }

    // Explicit scenarios; unknown ones are listed.
    let out = run(&[
        "validate".as_ref(),
        "--params".as_ref(),
        params.as_os_str(),
        "--data".as_ref(),
        data.as_os_str(),
        "--plots".as_ref(),
        plots.as_os_str(),
        "--scenarios".as_ref(),
        "wet_18.5kN_4kmh,nope".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("no scenario 'nope' in the data (it has: dry_18.5kN_4kmh,"),
        "{}",
        stderr(&out)
    );

    // --holdout none fits on everything.
    let out = run(&[
        "fit".as_ref(),
        "--data".as_ref(),
        data.as_os_str(),
        "--out".as_ref(),
        params.as_os_str(),
        "--holdout".as_ref(),
        "none".as_ref(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("held out (not used in the fit): none"));
}

#[test]
fn malformed_campaigns_give_located_errors() {
    let dir = scratch("malformed");
    let header = "run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N\n";
    let row = |run: &str, scenario: &str, t: f64, slip: f64| {
        format!(
            "{run},{scenario},{t},{slip},25500,2.3333,0,{}\n",
            slip * 10000.0
        )
    };
    let mut one_scenario = header.to_string();
    for i in 0..200 {
        one_scenario.push_str(&row(
            "r1",
            "dry_25.5kN_8.4kmh",
            i as f64 * 0.01,
            -(i as f64) / 199.0,
        ));
    }
    let cases = [
        ("missing.csv", "run,scenario,time_s,slip,load_N,wetness,force_N\nr,s,0,0,1,0,0\n".to_string(), "missing.csv:1: missing column 'speed_mps' (the header has: run, scenario, time_s, slip, load_N, wetness, force_N;"),
        ("text.csv", format!("{header}{}r1,s,0.02,abc,25500,2.3333,0,0\n", row("r1", "s", 0.01, 0.0)), "text.csv:3:4: column 'slip': \"abc\" is not a number"),
        ("empty.csv", String::new(), "empty.csv:1: empty file"),
        ("blank.csv", "\n  \n".to_string(), "blank.csv:1: empty file"),
        ("header.csv", header.to_string(), "header.csv:1: no data rows (the file has only a header)"),
        ("short.csv", format!("{header}r1,s,0,0,25500,2.3333,0\n"), "short.csv:2: the row has 7 fields but the header has 8"),
        ("one.csv", one_scenario, "one.csv: only one scenario ('dry_25.5kN_8.4kmh', 1 runs, 200 samples, from line 2)"),
    ];
    for (name, text, expected) in cases {
        let data = dir.join(name);
        std::fs::write(&data, text).unwrap();
        let params = dir.join("out.toml");
        let out = run(&[
            "fit".as_ref(),
            "--data".as_ref(),
            data.as_os_str(),
            "--out".as_ref(),
            params.as_os_str(),
        ]);
        assert_eq!(out.status.code(), Some(1), "{name}");
        assert!(
            stderr(&out).contains(expected),
            "{name}: {expected:?} not in {:?}",
            stderr(&out)
        );
        assert!(!params.exists(), "{name}: no output on error");
    }
}

/// `fit` of a small rig campaign (seed 2) with `row` appended to its file (in scratch
/// folder `name`): the output, and the appended row's line number.
fn fit_with_row_appended(name: &str, row: &str) -> (std::process::Output, u64) {
    let dir = scratch(name);
    let data = dir.join("campaign.csv");
    assert!(small_rig(&data, "2", &[]).status.success());
    let mut text = std::fs::read_to_string(&data).unwrap();
    let line = text.lines().count() as u64 + 1;
    text.push_str(row);
    std::fs::write(&data, text).unwrap();
    let params = dir.join("p.toml");
    let out = run(&[
        "fit".as_ref(),
        "--data".as_ref(),
        data.as_os_str(),
        "--out".as_ref(),
        params.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    (out, line)
}

#[test]
fn skipped_rows_are_reported() {
    let (out, _) = fit_with_row_appended("skipped", "dry_18.5kN_4kmh/brake1,dry_18.5kN_4kmh,99,NaN,18500,1.1111111111111112,0,0\n");
    assert!(
        stderr(&out).contains("1 row left out on purpose (non-finite values), the first at line"),
        "{}",
        stderr(&out)
    );
    assert!(
        stdout(&out).contains("; 1 rows left out (non-finite values)"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn rows_out_of_time_order_are_reported() {
    // A second recording appended under a run's name, its time base from 0 again.
    let (out, line) = fit_with_row_appended("time_order", "dry_18.5kN_4kmh/brake1,dry_18.5kN_4kmh,0,0,18500,1.1111111111111112,0,0\n");
    let expected = format!(
        "1 run is not in time order in the file: 'dry_18.5kN_4kmh/brake1' (1 row earlier than a row above); \
         the first at line {line}"
    );
    assert!(stderr(&out).contains(&expected), "{expected:?} not in {}", stderr(&out));
}

/// `text` with the slip column (4th) of every row of run `run` (or of every run for
/// `None`) set to 0: a dead slip sensor.
fn zero_slip(text: &str, run: Option<&str>) -> String {
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for line in lines {
        let mut fields: Vec<&str> = line.split(',').collect();
        if run.is_none_or(|r| fields[0] == r) {
            fields[3] = "0";
        }
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// A run whose slip channel is dead (0 throughout a braking) is left out of the fit and
/// the diagnosis with a note naming the run and its first line, on standard error, in
/// the fitted file and in the diagnosis JSON; a campaign whose every run is dead is an
/// error that writes nothing.
#[test]
fn a_run_with_a_dead_slip_channel_is_left_out_with_a_note() {
    let dir = scratch("dead-channel");
    let data = dir.join("campaign.csv");
    assert!(small_rig(&data, "2", &[]).status.success());
    let text = std::fs::read_to_string(&data).unwrap();
    let dead = "dry_18.5kN_8.4kmh/brake1";
    let first_line = text.lines().position(|l| l.starts_with(&format!("{dead},"))).unwrap() + 1;
    let expected = format!("run '{dead}' (from line {first_line}) left out: its slip channel is constant (0)");
    std::fs::write(&data, zero_slip(&text, Some(dead))).unwrap();

    let params = dir.join("p.toml");
    let out = run(&["fit".as_ref(), "--data".as_ref(), data.as_os_str(), "--out".as_ref(), params.as_os_str()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains(&expected), "{}", stderr(&out));
    assert!(stdout(&out).contains(" samples in 19 runs, 19 scenarios"), "{}", stdout(&out));
    let fitted = std::fs::read_to_string(&params).unwrap();
    assert!(fitted.contains(&format!("# Note: {}: {expected}", data.display())), "{fitted}");

    let json = dir.join("d.json");
    let out = run(&["diagnose".as_ref(), "--data".as_ref(), data.as_os_str(), "--json".as_ref(), json.as_os_str(), "--candidates".as_ref(), "rolling_resistance".as_ref()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let notes: Vec<&str> = d["notes"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    assert!(notes[0].contains(&expected), "{notes:?}");

    std::fs::write(&data, zero_slip(&text, None)).unwrap();
    let (params, json) = (dir.join("none.toml"), dir.join("none.json"));
    let out = run(&["fit".as_ref(), "--data".as_ref(), data.as_os_str(), "--out".as_ref(), params.as_os_str()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("every one of the 20 runs has a dead channel"), "{}", stderr(&out));
    let out = run(&["diagnose".as_ref(), "--data".as_ref(), data.as_os_str(), "--json".as_ref(), json.as_os_str()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(!params.exists() && !json.exists(), "no output on error");
}

/// A force column clipped at −14 kN (a recorder range below the brakings' force) and a
/// run whose recording stops for half a second each get a note from `fit` (and every
/// command that reads a campaign); the campaign as recorded gets neither.
#[test]
fn a_clipped_force_and_a_gap_in_time_are_noted() {
    let dir = scratch("clipped");
    let data = dir.join("campaign.csv");
    assert!(small_rig(&data, "2", &[]).status.success());
    let params = dir.join("p.toml");
    let fit = |data: &Path| {
        let out = run(&["fit".as_ref(), "--data".as_ref(), data.as_os_str(), "--out".as_ref(), params.as_os_str()]);
        assert!(out.status.success(), "{}", stderr(&out));
        stderr(&out)
    };
    let clean = fit(&data);
    assert!(!clean.contains("looks clipped") && !clean.contains("gap in time"), "{clean}");
    let text = std::fs::read_to_string(&data).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    let gap_run = "dry_25.5kN_8.4kmh/brake1";
    for line in lines {
        let mut fields: Vec<String> = line.split(',').map(str::to_string).collect();
        let force: f64 = fields[7].parse().unwrap();
        fields[7] = format!("{}", force.max(-14_000.0));
        let t: f64 = fields[2].parse().unwrap();
        if fields[0] == gap_run && (2.0..2.5).contains(&t) {
            continue;
        }
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    let altered = dir.join("altered.csv");
    std::fs::write(&altered, out).unwrap();
    let noted = fit(&altered);
    assert!(noted.contains("force_N looks clipped: ") && noted.contains("sit at exactly -14000 N, the column's smallest value"), "{noted}");
    assert!(noted.contains(&format!("1 run has a gap in time (a step over 10 sample steps and 0.05 s): '{gap_run}' (0.505 s from time_s 1.995)")), "{noted}");
}

/// The largest deviation from the truth (%) that a `fit --truth` report prints.
fn largest_deviation(report: &str) -> f64 {
    report
        .lines()
        .find_map(|l| l.strip_prefix("largest deviation from the truth: "))
        .and_then(|v| v.trim_end_matches(" %").parse().ok())
        .expect("largest deviation line")
}

/// A slip channel recorded 6 ms late (synthetic, `realistic` recorder): the fit measures
/// the skew against a first fit, says so, and fits the aligned channels, closer to the
/// truth than the channels as recorded (`--no-align`).
#[test]
fn fit_undoes_a_channel_skew_and_says_so() {
    let dir = scratch("fit-skew");
    let data = dir.join("campaign.csv");
    let params = dir.join("fitted.toml");
    assert!(small_rig(&data, "5", &["--profile", "realistic", "--skew-ms", "6"]).status.success());
    let truth = default_params_path();
    let fit = |extra: &[&str]| {
        let mut args: Vec<&OsStr> = vec!["fit".as_ref(), "--data".as_ref(), data.as_os_str(), "--out".as_ref(), params.as_os_str(), "--truth".as_ref(), truth.as_os_str(), "--refine".as_ref()];
        args.extend(extra.iter().map(OsStr::new));
        let out = run(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        stdout(&out)
    };
    let aligned = fit(&[]);
    let skew: f64 = aligned
        .split("channel skew: the force channel runs ")
        .nth(1)
        .and_then(|rest| rest.split(" ms").next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no channel-skew note in\n{aligned}"));
    assert!((skew + 6.0).abs() < 0.5, "measured {skew} ms for a slip channel 6 ms late");
    let recorded = fit(&["--no-align"]);
    assert!(!recorded.contains("channel skew"), "{recorded}");
    let (a, r) = (largest_deviation(&aligned), largest_deviation(&recorded));
    // Measured: 1.10 % aligned, 1.82 % as recorded (3.69 % before the refinement was made
    // robust, which keeps the skewed ramps' samples from pulling the laws).
    assert!(a < 0.75 * r && a < 1.5, "largest deviation {a} % aligned, {r} % as recorded");
}
