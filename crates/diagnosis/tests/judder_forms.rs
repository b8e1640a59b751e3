//! Judder as "narrow-band random" usually means it: a Gaussian process (a resonator
//! driven by noise), whose envelope wanders (Rayleigh-distributed), on a dry and on a wet
//! rail. Our rig's judder forms keep a constant envelope and stay on the dry rail; the
//! independent generator's did neither, and the diagnosis missed it (shrink 0.15). This
//! campaign takes the exact rig's slips and force noise and adds such a judder with its
//! frequency drawn per run; the diagnosis names judder and fits the wet rail's share
//! (shrink 0.75; 0.68 without the random-oscillation allowance).
//! Synthetic data from our own rig (`exact` profile) with a hand-made oscillation.

use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
use qualityrail_diagnosis::metric::Normal;
use qualityrail_diagnosis::{diagnose, Options};
use qualityrail_model::{Model, Params};

#[test]
fn a_random_envelope_judder_on_both_rails_is_named_with_its_wet_share() {
    use std::f64::consts::PI;
    let truth = Params::default_tyre();
    let model = Model::new(truth.clone()).unwrap();
    let mut c = simulate(&truth, &RigConfig { seed: 5, ..RigConfig::default() }, &test_matrix()).unwrap();
    let mut rng = Normal::new(5);
    // Standard deviation per unit load past the onset: 0.03 dry, 0.021 wet (k = 0.7).
    let (dry_std, wet_ratio) = (0.03, 0.7);
    for run in &mut c.runs {
        let dt = run.time_s[1] - run.time_s[0];
        let f = 11.0 + 4.0 * (rng.sample() * 0.5).tanh().abs();
        let beta = PI * 2.0; // 2 Hz wide
        let (rot_re, rot_im) = ((-beta * dt).exp() * (2.0 * PI * f * dt).cos(), (-beta * dt).exp() * (2.0 * PI * f * dt).sin());
        let q = (1.0 - (-2.0 * beta * dt).exp()).sqrt();
        let (mut zr, mut zi) = (rng.sample() / 2f64.sqrt(), rng.sample() / 2f64.sqrt());
        for i in 0..run.len() {
            let (r, im) = (zr * rot_re - zi * rot_im, zr * rot_im + zi * rot_re);
            zr = r + q * rng.sample() / 2f64.sqrt();
            zi = im + q * rng.sample() / 2f64.sqrt();
            let x1 = model.points(run.load_n[i], run.speed_mps[i], run.wetness[i]).x1;
            let onset = ((run.slip[i].abs().min(1.0) - x1) / 0.2).clamp(0.0, 1.0);
            let w = run.wetness[i].clamp(0.0, 1.0);
            let std = dry_std * (1.0 - w + wet_ratio * w);
            run.force_n[i] += std * run.load_n[i] * onset * 2f64.sqrt() * zr;
        }
    }
    let d = diagnose(&c, &Options::default(), &mut |_, _, _| {}).unwrap();
    let shrinks: Vec<_> = d.candidates.iter().map(|c| (c.effect, c.shrink)).collect();
    assert_eq!(d.verdict, "judder", "{shrinks:?}");
    assert!(d.shrink >= 0.7, "shrink {} ({shrinks:?})", d.shrink);
    let j = &d.candidates[0];
    // The shrink counts the random-oscillation allowance as removed; without it (the gaps
    // as they are) it is lower.
    let excess = |g: f64| (g * g - d.noise_floor_n * d.noise_floor_n).max(0.0).sqrt();
    let plain = 1.0 - excess(j.gap_after_n) / excess(d.gap_before_n);
    assert!(j.random_allowance > 0.0 && j.shrink > plain + 0.05, "shrink {} against {plain} without the allowance {}", j.shrink, j.random_allowance);
    let k = j.params["effects.judder.wet_factor"];
    assert!((0.5..0.9).contains(&k), "wet factor {k} for 0.7");
    // The tone's amplitude a has power a²/2: √2 × the oscillation's standard deviation.
    let a = j.params["effects.judder.amplitude"];
    assert!((a / (2f64.sqrt() * dry_std) - 1.0).abs() < 0.2, "amplitude {a} for {}", 2f64.sqrt() * dry_std);
}

/// An unmeasured load oscillation of a few Hz (`load_oscillation@single`, outside the
/// library) puts most of its force into the high band (87 % of a 6 Hz amplitude passes):
/// its power is no judder's. With judder fitted on both rails, a judder above 8 Hz took it
/// for its own (realistic, seeds 4, 5 and 9 of 10: `judder`, shrinks 0.56–0.68). The
/// strongest high-band frequency past the peak must be a line at or above 8 Hz, not the tail
/// of a slower oscillation; seed 9 (shrink 0.68 then) names no library effect.
#[test]
fn a_load_oscillation_of_a_few_hz_is_not_taken_for_judder() {
    use qualityrail_campaign::rig::Profile;
    use qualityrail_campaign::{Form, RigEffect};
    use qualityrail_diagnosis::bench::{run_truth, RigVariant};
    let realistic = RigVariant { profile: Some(Profile::realistic()), ..RigVariant::default() };
    let form = Form::from_name(RigEffect::LoadOscillation, "single").unwrap();
    let r = run_truth(&[(RigEffect::LoadOscillation, form)], 1.0, 9, &realistic).unwrap();
    // The gap is far above the floor (ratio ≈ 10): `unexplained`, not `none`.
    assert_eq!(r.verdict, "unexplained", "{:?}", r.candidates);
    // Judder is not fitted at all (an unscored candidate keeps the base's figures: shrink
    // exactly 0); it had 0.68 before.
    let judder = r.candidates.iter().find(|c| c.0 == "judder").expect("judder tried");
    assert!(judder.1 == 0.0 && !judder.3, "judder {judder:?}");
}
