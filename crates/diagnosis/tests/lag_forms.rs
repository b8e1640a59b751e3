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

/// A slip lag with tread damping (force c·(2·y1/x1)·Fz·(s − s′) beside the curve at the
/// lagged slip s′): spikes at every lock-up that neither plain form follows. The campaign's
/// forces are the model's own with σ 0.14 m and c 0.06 along the exact rig's slips, plus the
/// rig's 50 N of force noise (the independent generator's lag, where the plain forms left
/// `unexplained` with shrinks 0.25–0.34). The diagnosis names the lag with the damping
/// fitted from its third start.
#[test]
fn a_slip_lag_with_tread_damping_is_named_with_its_damping() {
    use qualityrail_diagnosis::series::predict;
    use qualityrail_diagnosis::{diagnose, Options};
    use qualityrail_model::Model;
    let truth = Params::default_tyre();
    let config = RigConfig { seed: 4, ..RigConfig::default() };
    let mut c = simulate(&truth, &config, &test_matrix()).unwrap();
    // The rig's own force noise: the recorded force less that of the same campaign recorded
    // without it (the same slips: the noise is drawn at the recorder).
    let quiet = simulate(&truth, &RigConfig { force_noise_n: 0.0, ..config }, &test_matrix()).unwrap();
    let mut damped = truth.clone();
    damped.effects.relaxation_lag.length_m = 0.14;
    damped.effects.relaxation_lag.damping = 0.06;
    let model = Model::new(damped).unwrap();
    for (run, still) in c.runs.iter_mut().zip(&quiet.runs) {
        assert_eq!(run.slip, still.slip);
        let pred = predict(&model, run);
        run.force_n = pred.smooth_n.iter().zip(run.force_n.iter().zip(&still.force_n)).map(|(f, (a, b))| f + (a - b)).collect();
    }
    let d = diagnose(&c, &Options::default(), &mut |_, _, _| {}).unwrap();
    assert_eq!(d.verdict, "relaxation_lag", "{:?}", d.candidates.iter().map(|c| (c.effect, c.shrink)).collect::<Vec<_>>());
    assert!(d.shrink >= 0.8, "shrink {}", d.shrink);
    let lag = &d.candidates[0];
    let c = lag.params["effects.relaxation_lag.damping"];
    assert!((0.03..0.09).contains(&c), "damping {c} for 0.06");
}
