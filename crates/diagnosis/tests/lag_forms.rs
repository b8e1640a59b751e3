//! The relaxation-lag candidate covers both forms of the physics: a force lag and a lag
//! of the slip the curve sees. Its joint fit has a minimum near each; started only as a
//! force lag it stayed there on a slip-lag campaign (force lag 0.154 m, slip lag 0 for the
//! rig's 0.108 m slip lag on one exact-rig campaign), so it also starts as a slip lag and
//! keeps the lower cost. Synthetic campaigns from our own rig (`exact` profile).

use std::collections::HashMap;

use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
use qualityrail_campaign::{Effects, Form, RigEffect, Run};
use qualityrail_diagnosis::candidates::{fit, Candidate};
use qualityrail_model::Params;

/// The lag candidate fitted to a two-speed campaign whose tyre lags as `form`, from the
/// truth's own laws; returns (truth's lag length, fitted force lag, fitted slip lag) (m).
fn fitted_lags(form: &str) -> (f64, f64, f64) {
    let mut effects = Effects::default();
    effects.set(RigEffect::RelaxationLag, 1.0);
    effects.set_form(RigEffect::RelaxationLag, Form::from_name(RigEffect::RelaxationLag, form).unwrap()).unwrap();
    let config = RigConfig { effects, seed: 3, repeats: 1, ..RigConfig::default() };
    let specs: Vec<_> = test_matrix().into_iter().filter(|s| s.speed_mps > 2.0 && s.load_n < 30_000.0).collect();
    let truth = Params::default_tyre();
    let campaign = simulate(&truth, &config, &specs).unwrap();
    let sigma = config.effects.drawn(config.seed).parameters(RigEffect::RelaxationLag)[0];
    let runs: Vec<&Run> = campaign.runs.iter().collect();
    let p = fit(Candidate::RelaxationLag, &truth, &runs, 50.0, &HashMap::new()).unwrap();
    (sigma, p.dynamics.relaxation_length_m, p.effects.relaxation_lag.length_m)
}

#[test]
fn a_slip_lag_is_fitted_as_a_slip_lag() {
    let (sigma, force, slip) = fitted_lags("slip_lag");
    assert!((slip / sigma - 1.0).abs() < 0.05, "slip lag {slip} m for the rig's {sigma} m (force lag {force} m)");
    assert!(force < 0.01, "force lag {force} m (slip lag {slip} m)");
}

#[test]
fn a_force_lag_is_still_fitted_as_a_force_lag() {
    let (sigma, force, slip) = fitted_lags("force_lag");
    // The model holds each sample's inputs over the next step, a half-sample delay the
    // fitted force lag absorbs (0.142 m for 0.15 m here), so 8 %.
    assert!((force / sigma - 1.0).abs() < 0.08, "force lag {force} m for the rig's {sigma} m (slip lag {slip} m)");
    assert!(slip < 0.01, "slip lag {slip} m (force lag {force} m)");
}
