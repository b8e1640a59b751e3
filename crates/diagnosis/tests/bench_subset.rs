//! A fast subset of `qualityrail bench-diagnosis` (one seed each): a clean campaign gives
//! `none`, an effect outside the library gives no library effect, and library effects not
//! covered by the CLI loop test are named, localised and shrink the held-out gap by at
//! least 60 % and 80 % of the oracle's shrink (the nominal targets).
//! (rolling_resistance, relaxation_lag and sliding_velocity are checked end to end by
//! crates/cli/tests/diagnose.rs.)

use qualityrail_campaign::Effect;
use qualityrail_diagnosis::bench::run_case;

fn check_library(effect: Effect, seed: u64) {
    let r = run_case(Some(effect), 1.0, seed).unwrap();
    assert!(r.correct, "{}: verdict {} ({:?})", effect.name(), r.verdict, r.candidates);
    assert!(r.localised, "{}: WHERE misses the injected region", effect.name());
    assert!(r.shrink >= 0.6, "{}: shrink {}", effect.name(), r.shrink);
    assert!(r.shrink >= 0.8 * r.oracle_shrink, "{}: shrink {} vs oracle {}", effect.name(), r.shrink, r.oracle_shrink);
}

#[test]
fn clean_campaign_gives_none() {
    let r = run_case(None, 0.0, 21).unwrap();
    assert_eq!(r.verdict, "none", "{:?}", r.candidates);
}

#[test]
fn load_oscillation_is_not_claimed_by_a_library_effect() {
    let r = run_case(Some(Effect::LoadOscillation), 1.0, 22).unwrap();
    assert!(r.verdict == "unexplained" || r.verdict == "none", "verdict {} ({:?})", r.verdict, r.candidates);
}

#[test]
fn judder_is_named() {
    check_library(Effect::Judder, 23);
}

#[test]
fn thermal_is_named() {
    check_library(Effect::Thermal, 24);
}

#[test]
fn asymmetry_is_named() {
    check_library(Effect::Asymmetry, 25);
}

/// A measured (noisy, 1 % RMS) load column, as a real load cell gives: the fit groups the
/// samples to 0.1 % and the joint fit chains its Jacobian per sample where a run's load
/// strays more than 2 % from its median; the lag is still named and the gap shrinks.
#[test]
fn a_noisy_load_column_still_names_the_lag() {
    use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
    use qualityrail_campaign::Effects;
    use qualityrail_diagnosis::metric::Normal;
    use qualityrail_diagnosis::{diagnose, Options};
    let mut fx = Effects::default();
    fx.set(Effect::RelaxationLag, 1.0);
    let config = RigConfig { seed: 26, effects: fx, ..RigConfig::default() };
    let mut campaign = simulate(&qualityrail_model::Params::default_tyre(), &config, &test_matrix()).unwrap();
    let mut rng = Normal::new(26);
    for run in &mut campaign.runs {
        for l in run.load_n.iter_mut() {
            *l *= 1.0 + 0.01 * rng.sample();
        }
    }
    let d = diagnose(&campaign, &Options::default(), &mut |_, _, _| {}).unwrap();
    assert_eq!(d.verdict, "relaxation_lag", "{:?}", d.candidates.iter().map(|c| (c.effect, c.shrink)).collect::<Vec<_>>());
    assert!(d.shrink >= 0.6, "shrink {}", d.shrink);
}
