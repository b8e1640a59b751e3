//! Campaigns from raw channels, end to end: the rig writes the wheel speed instead of the
//! slip (`rig --raw`), the rolling radius of every run is calibrated from its free
//! rolling and the slip computed with the model's kinematic slip (`import`), through the
//! file formats, and the fit recovers the truth as it does from the rig's own campaign.
//!
//! Measured (seed 1 exact, seed 5 realistic, 2 repeats, 40 runs): calibrated radius off
//! the rig's true R/(1 + ε) by ≤ 1e-8 (exact) and ≤ 3.8e-4 (realistic; each run's
//! standard error ≈ 1.6e-4 from ≈ 4 s of free rolling with 0.36 % scatter of V/ω); the
//! fitted x1, y1, y2 within 0.08 % (exact) and 0.8 % (realistic) of the truth, as close
//! as the fit of the rig's own campaign.

use qualityrail_campaign::raw::{read_raw_bytes, to_campaign, write_raw, RawOptions};
use qualityrail_campaign::read::read_bytes;
use qualityrail_campaign::rig::{raw_radius_m, simulate_with_raw, test_matrix, Profile, RigConfig};
use qualityrail_campaign::write::write_campaign;
use qualityrail_campaign::{scenario, Campaign};
use qualityrail_fit::calibration::calibrate_all;
use qualityrail_fit::params::Coordinate;
use qualityrail_fit::{default_holdout, fit_campaign, FitOptions};
use qualityrail_model::{Model, Params};

/// The rig's campaign, and the campaign imported from its raw channels (both through
/// their CSV files), with the worst relative error of the calibrated radii against the
/// rig's true ones.
fn rig_and_import(config: &RigConfig) -> (Campaign, Campaign, f64) {
    let (campaign, raw) =
        simulate_with_raw(&Params::default_tyre(), config, &test_matrix()).unwrap();
    let mut text = Vec::new();
    write_raw(&mut text, &raw).unwrap();
    let raw = read_raw_bytes(&text, "raw.csv", &RawOptions::default()).unwrap();
    let calibrations = calibrate_all(&raw).unwrap();
    let mut worst_radius = 0.0f64;
    for (run, c) in raw.runs.iter().zip(&calibrations) {
        let truth = raw_radius_m(config, run.scenario.as_deref().unwrap());
        let error = c.radius_m / truth - 1.0;
        if std::env::var("IMPORT_DEBUG").is_ok() {
            eprintln!("{} R {:.6} true {truth:.6} error {error:+.2e} spread {:.1e} se {:.1e} free {:.2} s", run.name, c.radius_m, c.spread, c.standard_error, c.free_s);
        }
        worst_radius = worst_radius.max(error.abs());
    }
    let radii: Vec<f64> = calibrations.iter().map(|c| c.radius_m).collect();
    let imported = to_campaign(&raw, &radii);
    let mut text = Vec::new();
    write_campaign(&mut text, &imported).unwrap();
    let imported = read_bytes(&text, "imported.csv").unwrap();
    let mut text = Vec::new();
    write_campaign(&mut text, &campaign).unwrap();
    let campaign = read_bytes(&text, "campaign.csv").unwrap();
    (campaign, imported, worst_radius)
}

/// The fitted points x1, y1, y2 of every scenario of `campaign` (validation tests held out).
fn fitted_points(campaign: &Campaign) -> Vec<[f64; 3]> {
    let groups = scenario::group(campaign);
    let options = FitOptions {
        holdout: default_holdout(&groups),
        refine: true,
        ..Default::default()
    };
    let fit = fit_campaign(
        campaign,
        &Params::default_tyre(),
        &options,
        &mut |_, _, _| {},
    )
    .unwrap();
    let model = Model::new(fit.params).unwrap();
    groups
        .iter()
        .map(|g| {
            let p = model.points(g.load_n, g.speed_mps, g.wetness);
            Coordinate::ALL.map(|c| c.of(&p))
        })
        .collect()
}

/// Largest relative deviation of `got` from `want`, per coordinate.
fn worst(got: &[[f64; 3]], want: &[[f64; 3]]) -> [f64; 3] {
    let mut out = [0.0f64; 3];
    for (g, w) in got.iter().zip(want) {
        for k in 0..3 {
            out[k] = out[k].max((g[k] / w[k] - 1.0).abs());
        }
    }
    out
}

fn truth_points(campaign: &Campaign) -> Vec<[f64; 3]> {
    let truth = Model::new(Params::default_tyre()).unwrap();
    scenario::group(campaign)
        .iter()
        .map(|g| {
            let p = truth.points(g.load_n, g.speed_mps, g.wetness);
            Coordinate::ALL.map(|c| c.of(&p))
        })
        .collect()
}

#[test]
fn exact_rig_raw_import_fit_recovers_the_truth() {
    let config = RigConfig {
        repeats: 2,
        ..RigConfig::default()
    };
    let (campaign, imported, radius) = rig_and_import(&config);
    assert!(
        radius < 2e-5,
        "calibrated radius off by {radius:.2e} (relative)"
    );
    let worst_slip = campaign
        .runs
        .iter()
        .zip(&imported.runs)
        .flat_map(|(a, b)| a.slip.iter().zip(&b.slip).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    let truth = truth_points(&campaign);
    let direct = fitted_points(&campaign);
    let via_raw = fitted_points(&imported);
    let (d, r, between) = (
        worst(&direct, &truth),
        worst(&via_raw, &truth),
        worst(&via_raw, &direct),
    );
    eprintln!("exact: radius {radius:.2e}, slip {worst_slip:.2e}; vs truth: direct {d:?}, import {r:?}; import vs direct {between:?}");
    assert!(
        worst_slip < 3e-5,
        "imported slip differs from the rig's by {worst_slip:.2e}"
    );
    for k in 0..3 {
        assert!(
            r[k] < 0.01,
            "{}: import → fit off the truth by {:.3} %",
            Coordinate::ALL[k].name(),
            100.0 * r[k]
        );
        assert!(
            between[k] < 1e-5,
            "{}: import → fit off the direct fit by {:.4} %",
            Coordinate::ALL[k].name(),
            100.0 * between[k]
        );
    }
}

#[test]
fn realistic_rig_raw_import_fit_recovers_the_truth() {
    let config = RigConfig {
        repeats: 2,
        seed: 5,
        ..Profile::realistic().apply(RigConfig::default())
    };
    let (campaign, imported, radius) = rig_and_import(&config);
    let truth = truth_points(&campaign);
    let direct = fitted_points(&campaign);
    let via_raw = fitted_points(&imported);
    let (d, r) = (worst(&direct, &truth), worst(&via_raw, &truth));
    eprintln!("realistic: radius {radius:.2e}; vs truth: direct {d:?}, import {r:?}");
    assert!(
        radius < 5e-4,
        "calibrated radius off by {radius:.2e} (relative)"
    );
    for k in 0..3 {
        assert!(
            r[k] < 0.01,
            "{}: import → fit off the truth by {:.3} % (direct {:.3} %)",
            Coordinate::ALL[k].name(),
            100.0 * r[k],
            100.0 * d[k]
        );
    }
}
