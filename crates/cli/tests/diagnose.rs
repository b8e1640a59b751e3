//! The diagnosis loop closes: `diagnose --augmented` → `qualityrail eval` on the held-out
//! scenarios reproduces the reported "after" RMSE and gap, for rolling_resistance,
//! relaxation_lag and sliding_velocity.

mod common;

use std::process::Command;

use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
use qualityrail_campaign::{write, Effect, Effects, Run};
use qualityrail_diagnosis::noise::{NoiseModel, RunWeights};
use qualityrail_diagnosis::metric::{pooled_gap_sq, units};
use qualityrail_diagnosis::series::Prediction;
use qualityrail_model::Params;

fn qualityrail(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_qualityrail")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn csv_text(c: &qualityrail_campaign::Campaign) -> String {
    let mut v = Vec::new();
    write::write_campaign(&mut v, c).unwrap();
    String::from_utf8(v).unwrap()
}

fn close_loop(effect: Effect, seed: u64) {
    let dir = common::scratch(&format!("diagnose_{}", effect.name()));
    let mut fx = Effects::default();
    fx.set(effect, 1.0);
    let config = RigConfig { seed, effects: fx, ..RigConfig::default() };
    let campaign = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
    let data = dir.join("campaign.csv");
    std::fs::write(&data, csv_text(&campaign)).unwrap();
    let (json, aug) = (dir.join("d.json"), dir.join("augmented.toml"));
    qualityrail(&["diagnose", "--data", data.to_str().unwrap(), "--json", json.to_str().unwrap(), "--augmented", aug.to_str().unwrap()]);
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(d["verdict"], effect.name(), "{d}");
    // The held-out runs alone, through `qualityrail eval` with the augmented file.
    let holdout: Vec<String> = d["holdout"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
    // As the diagnosis saw them: read back from the CSV (its rounding moves the free-rolling
    // noise estimates that the gap's noise subtraction uses).
    let read = qualityrail_campaign::read::read_path(&data).unwrap();
    let held = qualityrail_campaign::Campaign {
        runs: read.runs.iter().filter(|r| holdout.contains(&r.scenario)).cloned().collect(),
        ..read.clone()
    };
    let input = dir.join("held.csv");
    std::fs::write(&input, csv_text(&held).replacen("force_N", "measured_N", 1)).unwrap();
    let output = dir.join("eval.csv");
    qualityrail(&["eval", "--params", aug.to_str().unwrap(), "--input", input.to_str().unwrap(), "--output", output.to_str().unwrap()]);
    let mut reader = csv::Reader::from_path(&output).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let (run_c, model_c) = (col("run"), col("force_N"));
    let mut model: std::collections::HashMap<String, Vec<f64>> = Default::default();
    for rec in reader.records() {
        let rec = rec.unwrap();
        model.entry(rec[run_c].to_string()).or_default().push(rec[model_c].parse().unwrap());
    }
    // Each run's force noise as the diagnosis models it: measured in every run's free
    // rolling, pooled as a law of the load over the whole campaign (the slip is exact here,
    // so every whitening gain is 1).
    let noise = NoiseModel::estimate(&read.runs.iter().collect::<Vec<_>>()).unwrap();
    let sigma_of = |run: &Run| noise.force_sigma(run, qualityrail_fit::noise::estimate_run(run).unwrap().force_sigma_n);
    let (mut sq, mut n, mut all) = (0.0, 0usize, Vec::new());
    for run in &held.runs {
        let m = &model[&run.name];
        for (f, p) in run.force_n.iter().zip(m) {
            sq += (f - p).powi(2);
            n += 1;
        }
        let pred = Prediction { smooth_n: m.clone(), oscillation_n: vec![0.0; run.len()] };
        all.extend(units(run as &Run, &pred, &RunWeights::white(sigma_of(run), run.len())));
    }
    let rmse = (sq / n as f64).sqrt();
    let gap = pooled_gap_sq(&all).sqrt();
    let (rmse_rep, gap_rep) = (d["rmse_after_n"].as_f64().unwrap(), d["gap_after_n"].as_f64().unwrap());
    assert!((rmse - rmse_rep).abs() < 1e-3 * rmse_rep, "{}: eval RMSE {rmse} vs reported {rmse_rep}", effect.name());
    assert!((gap - gap_rep).abs() < 2e-3 * gap_rep, "{}: eval gap {gap} vs reported {gap_rep}", effect.name());
    assert!(d["shrink"].as_f64().unwrap() > 0.5, "{d}");
}

#[test]
fn loop_closes_for_rolling_resistance() {
    close_loop(Effect::RollingResistance, 11);
}

#[test]
fn loop_closes_for_relaxation_lag() {
    close_loop(Effect::RelaxationLag, 12);
}

#[test]
fn loop_closes_for_sliding_velocity() {
    close_loop(Effect::SlidingVelocity, 13);
}

/// A campaign with the speeds in km/h in the m/s column: the diagnosis's note on the
/// scenarios outside the validity ranges reaches the terminal (standard error), not
/// only the JSON, beside the verdict.
#[test]
fn the_diagnosis_notes_are_printed() {
    let dir = common::scratch("diagnose_notes");
    let mut campaign = simulate(&Params::default_tyre(), &RigConfig { seed: 1, ..RigConfig::default() }, &test_matrix()).unwrap();
    for run in &mut campaign.runs {
        run.speed_mps.iter_mut().for_each(|v| *v *= 3.6);
    }
    let data = dir.join("campaign.csv");
    std::fs::write(&data, csv_text(&campaign)).unwrap();
    let json = dir.join("d.json");
    let out = Command::new(env!("CARGO_BIN_EXE_qualityrail"))
        .args(["diagnose", "--data", data.to_str().unwrap(), "--json", json.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let range = d["notes"].as_array().unwrap().iter().filter_map(|n| n.as_str()).find(|n| n.contains("outside the validity ranges")).expect("a range note in the JSON");
    assert!(stderr.contains(&format!("note: {range}\n")), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("verdict: "));
}

/// A clean campaign of the exact rig: the lag candidate's fit, which starts with the lag on
/// (log-scaled lengths of 5 and 2 cm) and cannot reach none within its iterations, keeps
/// the refitted base instead of a lag that fits worse than none — its lengths 0 in the
/// JSON, and its note says so. The verdict is `none`.
#[test]
fn a_candidate_that_fits_worse_than_none_is_off_and_says_so() {
    let dir = common::scratch("diagnose_kept_refit");
    let campaign = simulate(&Params::default_tyre(), &RigConfig { seed: 1, ..RigConfig::default() }, &test_matrix()).unwrap();
    let data = dir.join("campaign.csv");
    std::fs::write(&data, csv_text(&campaign)).unwrap();
    let json = dir.join("d.json");
    qualityrail(&["diagnose", "--data", data.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(d["verdict"], "none", "{d}");
    let lag = d["candidates"].as_array().unwrap().iter().find(|c| c["effect"] == "relaxation_lag").unwrap();
    assert!(lag["note"].as_str().is_some_and(|n| n.starts_with("its fit found no values of its parameters that fit the calibration runs better")), "{lag}");
    for name in ["dynamics.relaxation_length_m", "effects.relaxation_lag.length_m"] {
        assert_eq!(lag["params"][name].as_f64(), Some(0.0), "{name}: {lag}");
    }
    assert_eq!(lag["t_over_refit"].as_f64(), Some(0.0), "{lag}");
}

/// The report shows the residual the diagnosis scores. On a campaign whose slip channel
/// carries a rolling-radius offset (ε up to ±0.002 per scenario, `realistic` otherwise, slip
/// noise 0.001), the model at the recorded slip puts ε times the curve's initial slope
/// (≈ 8·Fz per unit slip, ≈ 200 N RMS over the held-out scenarios) into free rolling, where
/// the diagnosis, which undoes the offset, sees the noise alone: the report's RMS low-band
/// residual in free rolling is within 2× what it says the noise alone gives (the raw
/// campaign's, shown before: 8.7×). Force spikes the diagnosis leaves out are left out of
/// it too.
#[test]
fn the_report_shows_the_residual_as_scored_with_the_slip_offset_undone() {
    let dir = common::scratch("diagnose_report_offset");
    let data = dir.join("campaign.csv");
    let path = |p: &std::path::Path| p.to_str().unwrap().to_string();
    qualityrail(&["rig", "--profile", "realistic", "--slip-offset", "0.002", "--slip-noise", "0.001", "--skew-ms", "0", "--seed", "3", "--out", &path(&data)]);
    let (json, report) = (dir.join("d.json"), dir.join("report"));
    qualityrail(&["diagnose", "--data", &path(&data), "--json", &path(&json), "--report", &path(&report), "--candidates", "rolling_resistance"]);
    let d: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(d["slip_offset_max"].as_f64().unwrap() > 0.0015, "{}", d["slip_offset_max"]);
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let noise: f64 = md.split("the noise alone gives ≈ ").nth(1).and_then(|s| s.split(' ').next()).and_then(|s| s.parse().ok()).expect("the noise's low-band RMS in the report");
    let row = md.lines().find(|l| l.starts_with("| free_rolling ")).expect("the free-rolling row");
    let base: f64 = row.split('|').nth(3).unwrap().trim().parse().unwrap();
    assert!(base < 2.0 * noise, "free rolling {base} N against the noise's {noise} N:\n{md}");

    // Ten force samples of the held-out validation runs' free rolling off by 15 kN: the
    // diagnosis leaves them out, and so does the report's free-rolling residual (drawn as
    // its neighbours' mean there), within 5 % of the clean campaign's.
    let text = std::fs::read_to_string(&data).unwrap();
    let mut spiked = 0;
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(k, line)| {
            let f: Vec<&str> = line.split(',').collect();
            if spiked < 10 && k % 31 == 0 && f[0].starts_with("val_dry") && f[2].parse::<f64>().is_ok_and(|t| (0.05..0.6).contains(&t)) {
                spiked += 1;
                let force: f64 = f[7].parse().unwrap();
                return format!("{},{}", f[..7].join(","), force + 15_000.0);
            }
            line.to_string()
        })
        .collect();
    assert_eq!(spiked, 10);
    let spiked_data = dir.join("spiked.csv");
    std::fs::write(&spiked_data, lines.join("\n") + "\n").unwrap();
    let report2 = dir.join("report_spiked");
    qualityrail(&["diagnose", "--data", &path(&spiked_data), "--json", &path(&dir.join("d2.json")), "--report", &path(&report2), "--candidates", "rolling_resistance"]);
    let md2 = std::fs::read_to_string(report2.join("report.md")).unwrap();
    let row2 = md2.lines().find(|l| l.starts_with("| free_rolling ")).expect("the free-rolling row");
    let with_spikes: f64 = row2.split('|').nth(3).unwrap().trim().parse().unwrap();
    assert!((with_spikes / base - 1.0).abs() < 0.05, "free rolling {with_spikes} N with the spikes against {base} N:\n{md2}");
}
