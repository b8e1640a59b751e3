//! `qualityrail rig --raw` → `qualityrail import` → `qualityrail fit` through the binary,
//! the written campaign read back, mapped column names, and the located refusals (with
//! nothing written).

mod common;

use common::*;
use qualityrail_campaign::read::read_path;
use std::ffi::OsStr;
use std::path::Path;

fn run(args: &[&OsStr]) -> std::process::Output {
    qualityrail(args)
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn import(raw: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args: Vec<&OsStr> = vec![
        "import".as_ref(),
        raw.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ];
    args.extend(extra.iter().map(|a| -> &OsStr { a.as_ref() }));
    run(&args)
}

#[test]
fn rig_raw_import_fit_end_to_end() {
    let dir = scratch("import-end-to-end");
    let (raw, campaign, imported) = (
        dir.join("raw.csv"),
        dir.join("campaign.csv"),
        dir.join("imported.csv"),
    );
    let (radii, params) = (dir.join("radii.json"), dir.join("fitted.toml"));
    let args: Vec<&OsStr> = [
        "rig",
        "--seed",
        "11",
        "--repeats",
        "1",
        "--sample-rate-Hz",
        "200",
    ]
    .iter()
    .map(|a| -> &OsStr { a.as_ref() })
    .chain([
        "--raw".as_ref(),
        raw.as_os_str(),
        "--out".as_ref(),
        campaign.as_os_str(),
    ])
    .collect();
    let out = run(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("true rolling radius 0.49 m in every scenario"),
        "{}",
        stdout(&out)
    );
    let text = std::fs::read_to_string(&raw).unwrap();
    assert!(text.starts_with(
        "run,scenario,time_s,wheel_speed_radps,speed_mps,load_N,wetness,force_N\n\
         dry_18.5kN_4kmh/brake1,dry_18.5kN_4kmh,0.0000,2.2675737,"
    ));

    let out = import(&raw, &imported, &["--radii", radii.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout(&out);
    assert!(report.contains("20 runs, "), "{report}");
    assert!(
        report.contains("rolling radius per run, calibrated from free rolling:"),
        "{report}"
    );
    // The written campaign reads back and equals the rig's own to the slip's 6 decimals.
    let (a, b) = (read_path(&campaign).unwrap(), read_path(&imported).unwrap());
    assert_eq!(a.runs.len(), b.runs.len());
    for (x, y) in a.runs.iter().zip(&b.runs) {
        assert_eq!((&x.name, &x.scenario), (&y.name, &y.scenario));
        assert_eq!((&x.time_s, &x.force_n), (&y.time_s, &y.force_n));
        let worst = x
            .slip
            .iter()
            .zip(&y.slip)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(worst <= 1.5e-6, "{}: {worst}", x.name);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&radii).unwrap()).unwrap();
    let runs = json["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 20);
    for r in runs {
        let radius = r["radius_m"].as_f64().unwrap();
        assert!((radius / 0.49 - 1.0).abs() < 1e-6, "{r}");
        assert_eq!(r["calibrated"], true);
    }

    let truth = default_params_path();
    let out = run(&[
        "fit".as_ref(),
        "--data".as_ref(),
        imported.as_os_str(),
        "--out".as_ref(),
        params.as_os_str(),
        "--truth".as_ref(),
        truth.as_os_str(),
        "--refine".as_ref(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout(&out);
    let worst: f64 = report
        .lines()
        .find_map(|l| l.strip_prefix("largest deviation from the truth: "))
        .and_then(|v| v.trim_end_matches(" %").parse().ok())
        .expect("largest deviation line");
    assert!(worst < 2.0, "{worst} %");
}

#[test]
fn mapped_names_given_radius_and_wetness() {
    let dir = scratch("import-mapped");
    let (raw, out_path) = (dir.join("log.csv"), dir.join("c.csv"));
    std::fs::write(
        &raw,
        "t,omega,v,Fz,Fx\n0,4,2,23000,0\n0.01,3.6,2,23000,-3000\n0.02,0,2,23000,-9000\n",
    )
    .unwrap();
    let out = import(
        &raw,
        &out_path,
        &[
            "--map",
            "time_s=t,wheel_speed_radps=omega,speed_mps=v,load_N=Fz,force_N=Fx",
            "--wetness",
            "1",
            "--radius",
            "0.5",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("rolling radius 0.5 m for every run (--radius, not calibrated)"),
        "{}",
        stdout(&out)
    );
    let c = read_path(&out_path).unwrap();
    assert_eq!(c.runs.len(), 1);
    assert_eq!(c.runs[0].name, "log");
    assert_eq!(c.runs[0].scenario, "wet_23kN_7.2kmh");
    assert_eq!(c.runs[0].slip, vec![0.0, -0.1, -1.0]);
    assert_eq!(c.runs[0].wetness, vec![1.0; 3]);
}

#[test]
fn bad_raw_input_is_refused_with_its_location_and_nothing_written() {
    let dir = scratch("import-bad");
    let raw = dir.join("raw.csv");
    let out_path = dir.join("c.csv");
    const HEADER: &str = "run,time_s,wheel_speed_radps,speed_mps,load_N,wetness,force_N\n";
    // A run that is braked throughout: ramp only, no steady free rolling.
    let mut braked = String::from(HEADER);
    for i in 0..400 {
        let s = -0.3 * i as f64 / 400.0;
        braked.push_str(&format!(
            "b1,{},{},2,20000,0,{}\n",
            i as f64 * 0.005,
            (1.0 + s) * 2.0 / 0.49,
            80_000.0 * s
        ));
    }
    for (text, extra, want) in [
        (
            "run,time_s,speed_mps,load_N,wetness,force_N\na,0,1,1,0,0\n".to_string(),
            vec![],
            "raw.csv:1: missing column 'wheel_speed_radps'".to_string(),
        ),
        (
            "run,time_s,w,speed_mps,load_N,wetness,force_N\na,0,1,1,1,0,0\n".to_string(),
            vec!["--map", "wheel_speed_radps=omega"],
            "raw.csv:1: missing column 'omega' (wheel_speed_radps)".to_string(),
        ),
        (
            format!("{HEADER}a,0,4,2,1000,0,0\na,1,inf,2,1000,0,0\n"),
            vec![],
            "raw.csv:3:3: column 'wheel_speed_radps': inf: raw channels must be finite".to_string(),
        ),
        (
            format!("{HEADER}a,0,4,2,1000,0,0\na,1,4,2,1000,0,0\na,0.5,4,2,1000,0,0\n"),
            vec![],
            "raw.csv:4:2: column 'time_s': 0.5 s does not follow 1 s of line 3 in run 'a'"
                .to_string(),
        ),
        (
            format!("{HEADER}a,0,-4,2,1000,0,0\na,1,-4,2,1000,0,-10\n"),
            vec![],
            "raw.csv:2: run 'a': wheel_speed_radps <= 0 in all 1 samples of smallest |force_N|"
                .to_string(),
        ),
        (
            braked,
            vec![],
            "raw.csv:2: run 'b1': no free rolling: ".to_string(),
        ),
        (
            format!("{HEADER}a,0,4,2,1000,0,0\n"),
            vec!["--map", "slip=s"],
            "--map: \"slip\" is not a raw channel".to_string(),
        ),
        (
            format!("{HEADER}a,0,4,2,1000,0,0\n"),
            vec!["--radius", "0"],
            "--radius: 0 is not a rolling radius > 0 m".to_string(),
        ),
    ] {
        std::fs::write(&raw, text).unwrap();
        let out = import(&raw, &out_path, &extra);
        assert_eq!(out.status.code(), Some(1), "{want}");
        let err = stderr(&out);
        let raw_name = raw.display().to_string();
        let want = want.replace("raw.csv", &raw_name);
        assert!(err.contains(&want), "{want:?} not in {err}");
        assert!(!out_path.exists(), "{want}: output written");
        assert_eq!(files_in(&dir), ["raw.csv"], "{want}");
    }
}
