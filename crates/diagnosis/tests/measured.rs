//! The diagnosis on campaigns recorded the way a real rig records them (the rig's
//! `realistic` profile: noisy slip with a radius offset, load-proportional force noise,
//! 200 Hz, a small model-form deviation; synthetic): a clean campaign is within the
//! floor, and an effect is still named with most of its gap explained.

use qualityrail_campaign::rig::Profile;
use qualityrail_campaign::Effect;
use qualityrail_diagnosis::bench::{run_case_on, RigVariant};

fn realistic() -> RigVariant {
    RigVariant { profile: Some(Profile::realistic()), ..RigVariant::default() }
}

#[test]
fn clean_realistic_campaign_is_within_the_floor() {
    let r = run_case_on(None, 0.0, 3, &realistic()).unwrap();
    assert_eq!(r.verdict, "none", "gaps {:?}, candidates {:?}", r.gaps, r.candidates);
}

#[test]
fn relaxation_lag_is_named_on_a_realistic_campaign() {
    let r = run_case_on(Some(Effect::RelaxationLag), 1.0, 3, &realistic()).unwrap();
    assert!(r.correct, "verdict {} ({:?})", r.verdict, r.candidates);
    assert!(r.shrink >= 0.6, "shrink {}", r.shrink);
}
