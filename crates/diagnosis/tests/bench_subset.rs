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
