//! The fit on virtual-rig campaigns: recovering the truth, predicting held-out
//! scenarios within the noise, not touching held-out data, and clear refusals.

use qualityrail_campaign::effects::{Effect, Effects};
use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig, ScenarioSpec};
use qualityrail_campaign::{scenario, Campaign};
use qualityrail_fit::metrics::{model_forces, noise_estimate, scenario_error};
use qualityrail_fit::params::Coordinate;
use qualityrail_fit::{default_holdout, fit_campaign, magic, Fit, FitOptions};
use qualityrail_model::{Model, Params};

fn truth() -> Params {
    Params::default_tyre()
}

fn fit(campaign: &Campaign, holdout: Vec<String>, refine: bool) -> Fit {
    fit_campaign(
        campaign,
        &truth(),
        &FitOptions { holdout, refine, ..Default::default() },
        &mut |_, _, _| {},
    )
    .expect("fit")
}

/// Largest relative deviation of the fitted points (step 1) and surfaces from the truth
/// over `campaign`'s scenarios.
fn worst_deviation(campaign: &Campaign, fit: &Fit) -> (f64, f64) {
    let truth = Model::new(truth()).unwrap();
    let fitted = Model::new(fit.params.clone()).unwrap();
    let (mut points, mut surfaces) = (0.0f64, 0.0f64);
    for g in scenario::group(campaign) {
        let want = truth.points(g.load_n, g.speed_mps, g.wetness);
        let got = fitted.points(g.load_n, g.speed_mps, g.wetness);
        for c in Coordinate::ALL {
            surfaces = surfaces.max((c.of(&got) / c.of(&want) - 1.0).abs());
            if let Some(s) = fit.scenarios.iter().find(|s| s.name == g.name) {
                points = points.max((c.of(&s.extracted.points) / c.of(&want) - 1.0).abs());
            }
        }
    }
    (points, surfaces)
}

/// The one full-size check: the documented campaign (20 scenarios, 3 repeats, 500 Hz,
/// 50 N noise), fitted with the validation tests held out.
#[test]
fn full_campaign_recovers_the_truth_and_predicts_the_validation_tests() {
    let config = RigConfig::default();
    let campaign = simulate(&truth(), &config, &test_matrix()).unwrap();
    let groups = scenario::group(&campaign);
    let holdout = default_holdout(&groups);
    assert_eq!(holdout, ["val_dry_28kN_15kmh", "val_wet_23kN_5kmh"]);
    let fit = fit(&campaign, holdout.clone(), false);
    assert_eq!(fit.scenarios.len(), 18);

    let (points, surfaces) = worst_deviation(&campaign, &fit);
    assert!(
        points < 0.02,
        "step-1 points deviate from the truth by up to {:.3} %",
        100.0 * points
    );
    assert!(
        surfaces < 0.02,
        "fitted x1, y1, y2 deviate from the truth by up to {:.3} %",
        100.0 * surfaces
    );

    let model = Model::new(fit.params.clone()).unwrap();
    let mf = magic::fit_campaign(&campaign, &fit);
    for name in &holdout {
        let g = groups.iter().find(|g| &g.name == name).unwrap();
        let e = scenario_error(&campaign, g, &|run| model_forces(&model, run));
        assert!(
            e.rmse_n <= 1.2 * config.force_noise_n,
            "{name}: held-out RMSE {:.1} N > 1.2 × noise {} N",
            e.rmse_n,
            config.force_noise_n
        );
        let m = scenario_error(&campaign, g, &|run| {
            (0..run.len())
                .map(|i| mf.force(run.slip[i], run.load_n[i], run.wetness[i]))
                .collect()
        });
        assert!(
            m.rmse_n > e.rmse_n,
            "{name}: the Magic Formula ({:.1} N) is not expected to beat QUALITYRAIL ({:.1} N)",
            m.rmse_n,
            e.rmse_n
        );
    }
    let noise = noise_estimate(&campaign, &groups.iter().collect::<Vec<_>>()).unwrap();
    assert!(
        (noise.rms_n / config.force_noise_n - 1.0).abs() < 0.05,
        "noise estimate {:.1} N",
        noise.rms_n
    );
}

/// A smaller campaign (1 repeat, 250 Hz) on which the properties below still hold.
fn small(effects: Effects, seed: u64) -> (Campaign, RigConfig) {
    let config = RigConfig {
        repeats: 1,
        sample_rate_hz: 250.0,
        effects,
        seed,
        ..RigConfig::default()
    };
    (simulate(&truth(), &config, &test_matrix()).unwrap(), config)
}

#[test]
fn small_campaign_still_recovers_the_truth_with_refinement() {
    let (campaign, config) = small(Effects::default(), 7);
    let holdout = default_holdout(&scenario::group(&campaign));
    let plain = fit(&campaign, holdout.clone(), false);
    let refined = fit(&campaign, holdout, true);
    assert_eq!(refined.refinements.len(), 2);
    for r in &refined.refinements {
        assert!(r.rmse_after_n <= r.rmse_before_n, "{r:?}");
        assert!(r.rmse_after_n < 1.05 * config.force_noise_n, "{r:?}");
    }
    for f in [&plain, &refined] {
        let (points, surfaces) = worst_deviation(&campaign, f);
        assert!(points < 0.02 && surfaces < 0.02, "{points} {surfaces}");
        f.params.validate().unwrap();
    }
}

#[test]
fn held_out_scenarios_are_not_used() {
    let (mut campaign, _) = small(Effects::default(), 3);
    let holdout = vec![
        "dry_25.5kN_8.4kmh".to_string(),
        "val_wet_23kN_5kmh".to_string(),
    ];
    let before = fit(&campaign, holdout.clone(), true);
    let all = fit(&campaign, Vec::new(), true);
    assert_ne!(all.params, before.params, "using them does change the fit");
    assert!(before.scenarios.iter().all(|s| !holdout.contains(&s.name)));
    assert_eq!(before.held_out, holdout);
    // Garbage in the held-out scenarios changes nothing.
    for run in campaign
        .runs
        .iter_mut()
        .filter(|r| holdout.contains(&r.scenario))
    {
        run.force_n.iter_mut().for_each(|f| *f = -*f * 3.0 + 1234.0);
    }
    let after = fit(&campaign, holdout, true);
    assert_eq!(before.params, after.params);
}

#[test]
fn robust_against_judder_oscillation() {
    let mut effects = Effects::default();
    effects.set(Effect::Judder, 1.0);
    let (campaign, _) = small(effects, 5);
    let f = fit(
        &campaign,
        default_holdout(&scenario::group(&campaign)),
        false,
    );
    let (points, surfaces) = worst_deviation(&campaign, &f);
    assert!(
        points < 0.02 && surfaces < 0.02,
        "judder moved the points by {points}, the surfaces by {surfaces}"
    );
}

#[test]
fn refusals_are_clear() {
    let config = RigConfig {
        repeats: 1,
        sample_rate_hz: 100.0,
        ..RigConfig::default()
    };
    let one = simulate(
        &truth(),
        &config,
        &[ScenarioSpec::new(25_500.0, 8.4, 0.0, false)],
    )
    .unwrap();
    let e = fit_campaign(&one, &truth(), &FitOptions::default(), &mut |_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("only one scenario ('dry_25.5kN_8.4kmh', 1 runs"),
        "{e}"
    );

    let two = simulate(
        &truth(),
        &config,
        &[
            ScenarioSpec::new(25_500.0, 8.4, 0.0, false),
            ScenarioSpec::new(25_500.0, 8.4, 1.0, false),
        ],
    )
    .unwrap();
    let e = fit_campaign(&two, &truth(), &FitOptions::default(), &mut |_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("only one dry scenario ('dry_25.5kN_8.4kmh') in the fit"),
        "{e}"
    );

    let options = FitOptions {
        holdout: vec!["dry_99kN_1kmh".into()],
        refine: false,
        ..Default::default()
    };
    let e = fit_campaign(&two, &truth(), &options, &mut |_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("no scenario 'dry_99kN_1kmh' in the data (it has: dry_25.5kN_8.4kmh, wet_25.5kN_8.4kmh)"), "{e}");

    let options = FitOptions {
        holdout: vec!["dry_25.5kN_8.4kmh".into(), "wet_25.5kN_8.4kmh".into()],
        refine: false,
        ..Default::default()
    };
    let e = fit_campaign(&two, &truth(), &options, &mut |_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("every scenario is held out"), "{e}");
}

#[test]
fn a_condition_without_data_keeps_the_template() {
    let config = RigConfig {
        repeats: 1,
        sample_rate_hz: 100.0,
        ..RigConfig::default()
    };
    let dry: Vec<ScenarioSpec> = test_matrix()
        .into_iter()
        .filter(|s| s.wetness == 0.0 && !s.name.starts_with("val_"))
        .collect();
    let campaign = simulate(&truth(), &config, &dry).unwrap();
    let mut template = truth();
    template.wet.y2.at_reference = 0.25;
    let f = fit_campaign(
        &campaign,
        &template,
        &FitOptions::default(),
        &mut |_, _, _| {},
    )
    .unwrap();
    assert_eq!(f.params.wet, template.wet);
    assert!(
        f.notes.iter().any(|n| n.contains("no wet scenarios")),
        "{:?}",
        f.notes
    );
    assert_eq!(
        f.coefficients(),
        f.laws
            .iter()
            .map(|l| l.choice.forms.coefficients())
            .sum::<usize>()
    );
}
