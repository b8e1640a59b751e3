//! The recording's channel skew measured against a fitted model (`skew`, used by
//! `qualityrail fit`): found on rig campaigns whose slip channel is recorded late or early,
//! and small on one recorded without a skew; aligned by it, the fit's peak slip moves
//! towards the truth. Synthetic campaigns from our own rig.

use qualityrail_campaign::rig::{simulate, test_matrix, Profile, RigConfig};
use qualityrail_campaign::{scenario, Campaign};
use qualityrail_diagnosis::skew::{aligned, channel_skew};
use qualityrail_fit::{default_holdout, fit_campaign, FitOptions};
use qualityrail_model::Params;

/// A campaign of the rig with `profile`, seed `seed`, its skew overridden by `skew_s` (s).
fn campaign(profile: Profile, skew_s: f64, seed: u64) -> Campaign {
    let mut config = RigConfig { seed, ..profile.apply(RigConfig::default()) };
    config.measurement.skew_s = skew_s;
    simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap()
}

/// The fitted laws' largest relative error in x1 (1) against the default set, over the
/// campaign's scenarios.
fn worst_x1(c: &Campaign, p: &Params) -> f64 {
    let (fit, truth) = (qualityrail_model::Model::new(p.clone()).unwrap(), qualityrail_model::Model::new(Params::default_tyre()).unwrap());
    scenario::group(c)
        .iter()
        .map(|s| {
            let (a, b) = (fit.points(s.load_n, s.speed_mps, s.wetness), truth.points(s.load_n, s.speed_mps, s.wetness));
            (a.x1 / b.x1 - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

/// The skew measured against the fit of `c`, and the fit's options.
fn measured(c: &Campaign) -> (f64, Params, FitOptions) {
    let options = FitOptions { holdout: default_holdout(&scenario::group(c)), refine: true, ..Default::default() };
    let fit = fit_campaign(c, &Params::default_tyre(), &options, &mut |_, _, _| {}).unwrap();
    (channel_skew(c, &fit.params, &options.holdout).unwrap(), fit.params, options)
}

#[test]
fn a_late_slip_channel_is_measured_and_undone() {
    // The rig records the slip 6 ms late: the force runs 6 ms ahead.
    let c = campaign(Profile::realistic(), 0.006, 2);
    let (skew, first, options) = measured(&c);
    assert!((skew + 0.006).abs() < 0.0005, "measured {skew} s for a slip channel 6 ms late");
    let again = fit_campaign(&aligned(&c, skew), &Params::default_tyre(), &options, &mut |_, _, _| {}).unwrap();
    let (before, after) = (worst_x1(&c, &first), worst_x1(&c, &again.params));
    assert!(after < 0.6 * before, "worst x1 error {before} as recorded, {after} aligned");
}

/// A slip channel recorded early is measured less sharply at 200 Hz: 1.6–4.1 ms for 3 ms
/// on four campaigns (against the truth itself too), while a late one comes out within
/// 0.5 ms; such a skew also biases the fit little (the wheel crosses the peak within a
/// few samples, and an early slip channel puts the falling force past the peak rather
/// than at it). The aligned fit stays within 1 % of the truth's x1.
#[test]
fn an_early_slip_channel_is_measured_with_its_sign_and_the_fit_stays_within_one_percent() {
    let c = campaign(Profile::realistic(), -0.003, 4);
    let (skew, _, options) = measured(&c);
    assert!(skew > 0.4 * 0.003 && skew < 1.5 * 0.003, "measured {skew} s for a slip channel 3 ms early");
    let again = fit_campaign(&aligned(&c, skew), &Params::default_tyre(), &options, &mut |_, _, _| {}).unwrap();
    let after = worst_x1(&c, &again.params);
    assert!(after < 0.01, "worst x1 error {after} aligned by {skew} s");
}

#[test]
fn a_recording_without_a_skew_shows_less_than_a_quarter_of_a_sample() {
    let c = campaign(Profile::realistic(), 0.0, 3);
    let (skew, _, _) = measured(&c);
    assert!(skew.abs() < 0.25 / 200.0, "measured {skew} s without a skew (200 Hz)");
}

#[test]
fn the_sample_step_is_that_of_the_first_run_with_two_samples() {
    use qualityrail_diagnosis::skew::sample_step;
    let mut c = campaign(Profile::realistic(), 0.0, 1);
    assert!((sample_step(&c).unwrap() - 0.005).abs() < 1e-12, "200 Hz");
    for run in c.runs.iter_mut() {
        run.time_s.truncate(1);
    }
    assert_eq!(sample_step(&c), None, "no run has two samples");
}
