//! The parameter set with every effect on, shared by the tests that need one (the model
//! crate's, the FMU's cache tests and the adversarial importer's); included by `#[path]`.

use qualityrail_model::Params;

/// The default set with every `[effects.*]` table on and a force lag (validated).
pub fn all_effects() -> Params {
    let mut p = Params::default_tyre();
    p.dynamics.relaxation_length_m = 0.4;
    let e = &mut p.effects;
    e.rolling_resistance.coefficient = 0.01;
    e.rolling_resistance.speed_coefficient_spm = 0.002;
    e.relaxation_lag.length_m = 0.3;
    e.judder.amplitude = 0.05;
    e.thermal.sensitivity_per_mj = 2.0;
    e.thermal.cooling_time_s = 20.0;
    e.sliding_velocity.drop_dry = 0.2;
    e.sliding_velocity.drop_wet = 0.3;
    e.asymmetry.peak_slip = 0.1;
    e.asymmetry.peak_friction = 0.05;
    e.asymmetry.locked_friction = 0.05;
    assert_eq!(e.active().len(), 6, "every effect on");
    p.validate().expect("valid parameter set");
    p
}
