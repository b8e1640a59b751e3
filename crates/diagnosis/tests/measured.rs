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

/// The measurement profile `data/profiles/<name>.toml`.
fn profile_file(name: &str) -> Profile {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../data/profiles/{name}.toml"));
    Profile::load(&path).unwrap()
}

#[test]
fn clean_realistic_campaign_is_within_the_floor() {
    let r = run_case_on(None, 0.0, 3, &realistic()).unwrap();
    assert_eq!(r.verdict, "none", "gaps {:?}, candidates {:?}", r.gaps, r.candidates);
}

/// The `realistic` recorder averages every channel over one sample period, and the curve
/// of an averaged slip is not the averaged force: the force's fast transients (lock-up,
/// release) come out smoothed against the model's at the recorded slip. The diagnosis fits
/// the force channel's response and scores with it (`recorder`); the exact recorder, which
/// samples the state as it is, gets none.
#[test]
fn an_averaging_recorder_gets_a_force_channel_response_and_an_exact_one_none() {
    let r = run_case_on(None, 0.0, 3, &realistic()).unwrap();
    let fc = r.force_filter_hz.expect("a force channel response on the averaging recorder");
    assert!((0.2 * 200.0 - 1e-6..=0.4 * 200.0 + 1e-6).contains(&fc), "{fc} Hz");
    assert_eq!(r.verdict, "none");
    let exact = run_case_on(None, 0.0, 3, &RigVariant::default()).unwrap();
    assert_eq!(exact.force_filter_hz, None, "the exact recorder's force is the model's");
    assert_eq!(exact.verdict, "none");
}

#[test]
fn relaxation_lag_is_named_on_a_realistic_campaign() {
    let r = run_case_on(Some(Effect::RelaxationLag), 1.0, 3, &realistic()).unwrap();
    assert!(r.correct, "verdict {} ({:?})", r.verdict, r.candidates);
    assert!(r.shrink >= 0.6, "shrink {}", r.shrink);
}

/// On the `harsh` recorder the force and slip channels are 8 ms apart: the channel delay
/// alone explains about a third of a rolling-resistance campaign's gap and the rolling
/// resistance alone a fifth, so neither was named (`unexplained`). Paired, the channels are
/// aligned by the fitted delay and the rolling resistance fitted on the aligned runs: the
/// tyre's effect is the verdict, named first, the recording's delay second.
#[test]
fn under_a_channel_skew_the_tyre_effect_is_named_with_the_delay() {
    let harsh = RigVariant { profile: Some(Profile::harsh()), ..RigVariant::default() };
    let r = run_case_on(Some(Effect::RollingResistance), 1.0, 1, &harsh).unwrap();
    assert_eq!(r.verdict, "rolling_resistance", "{:?}", r.candidates);
    assert_eq!(r.effects, ["rolling_resistance", "channel_delay"]);
    assert!(r.shrink >= 0.5, "shrink {}", r.shrink);
}

/// A campaign whose forces the base laws cannot follow (a load-dependent relaxation lag,
/// rig seed 9): the chosen wet laws made an invalid set even with wet y2 constant (its
/// tangent point needs y2 < 2·y1/x1 at the validity corner), and the base fit failed;
/// the fit's assembly now simplifies wet y1 as well, and the lag is named.
#[test]
fn a_base_fit_with_an_invalid_tangent_point_falls_back_and_the_lag_is_named() {
    use qualityrail_campaign::{Form, RigEffect};
    use qualityrail_diagnosis::bench::run_truth;
    let form = Form::from_name(RigEffect::RelaxationLag, "load_length").unwrap();
    let r = run_truth(&[(RigEffect::RelaxationLag, form)], 1.0, 9, &realistic()).unwrap();
    assert_eq!(r.verdict, "relaxation_lag", "{:?}", r.candidates);
}

/// A thermal effect whose friction saturates with the sliding work (rig seed 6): on the
/// held-out runs it explains 44 % of the gap's excess over the noise floor, the rest being
/// the recording's 0.3 % model-form deviation that no effect removes; what it leaves is
/// within the candidates' floor (noise with the model-form allowance). That was `none` (the
/// shrink under 50 %, the base gap within twice the floor) and is the thermal effect now
/// (here with the recording's 2 ms channel delay beside it, the pair then explaining more).
#[test]
fn an_effect_that_leaves_only_the_form_allowance_is_named() {
    use qualityrail_campaign::{Form, RigEffect};
    use qualityrail_diagnosis::bench::run_truth;
    let form = Form::from_name(RigEffect::Thermal, "saturating").unwrap();
    let r = run_truth(&[(RigEffect::Thermal, form)], 1.0, 6, &realistic()).unwrap();
    assert_eq!(r.verdict, "thermal", "gaps {:?}, candidates {:?}", r.gaps, r.candidates);
    let alone = r.candidates.iter().find(|c| c.0 == "thermal").expect("thermal is a candidate");
    assert!(alone.1 < 0.5, "thermal alone shrinks by {}: the case no longer tests the rule", alone.1);
}

/// A sliding-velocity effect on a torque-ramped rig: the wheel runs from the peak to lock
/// within a few samples (1.3 % of the wet samples between |s| 0.3 and 0.9) and at lock the
/// laws' speed dependence of y2 takes the effect up, so the diagnosis cannot name it; it
/// says why in a note. A slip-prescribed rig holds the slip there (a third of the samples)
/// and gets no such note.
#[test]
fn a_campaign_that_cannot_show_a_sliding_velocity_effect_says_so() {
    use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
    use qualityrail_campaign::{Effects, RigEffect};
    use qualityrail_diagnosis::diagnose::sliding_region_note;
    use qualityrail_diagnosis::{diagnose, Options};
    let campaign = |slip_prescribed_share: f64| {
        let mut profile = Profile::realistic();
        profile.measurement.slip_prescribed_share = slip_prescribed_share;
        let mut effects = Effects::default();
        effects.set(RigEffect::SlidingVelocity, 1.0);
        let config = RigConfig { seed: 2, effects, ..profile.apply(RigConfig::default()) };
        simulate(&qualityrail_model::Params::default_tyre(), &config, &test_matrix()).unwrap()
    };
    let (torque_rig, slip_rig) = (campaign(0.0), campaign(1.0));
    let note = sliding_region_note(&torque_rig.runs.iter().collect::<Vec<_>>()).expect("a note on the torque rig");
    assert!(note.contains("% of the wet samples"), "{note}");
    assert_eq!(sliding_region_note(&slip_rig.runs.iter().collect::<Vec<_>>()), None);
    let d = diagnose(&torque_rig, &Options::default(), &mut |_, _, _| {}).unwrap();
    assert_ne!(d.verdict, "sliding_velocity", "the case no longer shows the limit");
    assert!(d.notes.iter().any(|n| n == &note), "{:?}", d.notes);
}

/// A slip lag on a recorder with half the runs slip-prescribed (`recorder-mid`, seed 3):
/// the lag candidate removes 93 % of a gap 30× the floor, but a few braking units carry
/// nearly all of it and the paired t on the gap² differences was 2.6 — `unexplained`. On
/// the units' log gap² (every unit's relative improvement alike) it is 77, and the lag is
/// named.
#[test]
fn a_gap_carried_by_a_few_braking_units_still_names_its_effect() {
    use qualityrail_campaign::{Form, RigEffect};
    use qualityrail_diagnosis::bench::run_truth;
    let mid = RigVariant { profile: Some(profile_file("recorder-mid")), ..RigVariant::default() };
    let form = Form::from_name(RigEffect::RelaxationLag, "slip_lag").unwrap();
    let r = run_truth(&[(RigEffect::RelaxationLag, form)], 1.0, 3, &mid).unwrap();
    assert_eq!(r.verdict, "relaxation_lag", "gaps {:?}, candidates {:?}", r.gaps, r.candidates);
    let lag = r.candidates.iter().find(|c| c.0 == "relaxation_lag").unwrap();
    assert!(lag.2 < 3.0, "t {} on the differences: the case no longer tests the rule", lag.2);
}

/// The delay before the lag as the second effect: on the `recorder-fast` recorder (slip
/// channel 3 ms early, every run slip-prescribed; here at 500 Hz, seed 1) a short relaxation
/// lag (σ ≈ 3.5 mm) stood for the skew beside a rolling resistance and was named with it;
/// the rolling resistance fitted on the channels aligned by the delay takes the gap within
/// the floor and the lag adds nothing significant there, so the pair is the tyre's rolling
/// resistance and the recording's delay.
#[test]
fn a_short_lag_standing_for_a_skew_gives_way_to_the_delay_as_the_second_effect() {
    let fast = RigVariant { profile: Some(profile_file("recorder-fast")), sample_rate_hz: Some(500.0), ..RigVariant::default() };
    let r = run_case_on(Some(Effect::RollingResistance), 1.0, 1, &fast).unwrap();
    assert_eq!(r.effects, ["rolling_resistance", "channel_delay"], "{:?}", r.candidates);
}

/// The analysis rate: a clean campaign of `recorder-fast` at its own 1000 Hz is diagnosed
/// on block means of 2 samples (500 Hz) and is `none` (at every sample a short lag stood
/// for the recorder's 3 ms skew and gave way to `channel_delay`, on all 5 bench seeds); the
/// bench's oracle is scored on the same block means as the diagnosis's weights (it indexed
/// past them at first), so its shrink is a number.
#[test]
fn a_1000_hz_clean_campaign_is_diagnosed_at_500_hz() {
    let fast = RigVariant { profile: Some(profile_file("recorder-fast")), ..RigVariant::default() };
    let r = run_case_on(None, 0.0, 1, &fast).unwrap();
    assert_eq!(r.verdict, "none", "gaps {:?}, candidates {:?}", r.gaps, r.candidates);
    assert!(r.oracle_shrink.is_finite() && r.oracle_shrink > 0.5, "oracle shrink {}", r.oracle_shrink);
}

/// A load channel that wanders (1 % RMS, 3 s correlation time; the true load does not)
/// puts each run's model force off by a scale the force noise does not explain: the
/// repeats' spread at lock is measured and the verdict's floor carries it as the repeat
/// allowance, and the clean campaign stays `none`; without the drift the repeats agree
/// to within the noise and there is no allowance.
#[test]
fn a_wandering_load_channel_is_in_the_floor() {
    let mut drifting = Profile::realistic();
    drifting.measurement.load_drift = 0.01;
    let variant = RigVariant { profile: Some(drifting), ..RigVariant::default() };
    let r = run_case_on(None, 0.0, 1, &variant).unwrap();
    assert_eq!(r.verdict, "none", "gaps {:?}, candidates {:?}", r.gaps, r.candidates);
    assert!(r.repeat_scatter > 0.002 && r.repeat_scatter < 0.012, "repeat scatter {}", r.repeat_scatter);
    let plain = run_case_on(None, 0.0, 1, &realistic()).unwrap();
    assert_eq!(plain.repeat_scatter, 0.0, "a recorder without drift: the repeats agree");
    assert_eq!(plain.repeat_allowance, 0.0);
    assert!(r.repeat_allowance > 0.001, "repeat allowance {}", r.repeat_allowance);
    // The allowance is in the verdict's floor only: the noise floor is the same.
    assert!((r.gaps[2] / plain.gaps[2] - 1.0).abs() < 0.05, "noise floors {} and {}", r.gaps[2], plain.gaps[2]);
}

/// Bad input: without free rolling the noise cannot be measured from the data; the
/// diagnosis says so in its notes rather than trusting a floor silently, and a constant
/// force channel is refused with a message.
#[test]
fn missing_free_rolling_is_a_note_and_a_constant_force_an_error() {
    use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
    use qualityrail_diagnosis::{diagnose, Options};
    use qualityrail_model::Params;
    let specs: Vec<_> = test_matrix().into_iter().filter(|s| s.speed_mps > 2.0).collect();
    let full = simulate(&Params::default_tyre(), &RigConfig { repeats: 2, ..RigConfig::default() }, &specs).unwrap();
    let mut no_free = full.clone();
    for run in no_free.runs.iter_mut() {
        let keep: Vec<usize> = (0..run.len()).filter(|&i| run.slip[i].abs() >= 0.02).collect();
        for col in [&mut run.time_s, &mut run.slip, &mut run.load_n, &mut run.speed_mps, &mut run.wetness, &mut run.force_n] {
            *col = keep.iter().map(|&i| col[i]).collect();
        }
    }
    let d = diagnose(&no_free, &Options::default(), &mut |_, _, _| {}).unwrap();
    assert!(d.notes.iter().any(|n| n.contains("free rolling")), "{:?}", d.notes);
    let mut flat = full;
    for run in flat.runs.iter_mut() {
        run.force_n.iter_mut().for_each(|f| *f = 0.0);
    }
    let e = diagnose(&flat, &Options::default(), &mut |_, _, _| {}).unwrap_err();
    assert!(e.contains("cannot estimate the measurement noise"), "{e}");
}

/// The base fit is the fit command's fit of the runs as recorded, which estimates the
/// slip noise from their free rolling. It was run on the runs with their offsets undone and
/// their free-rolling slip pinned to 0, where it found no slip noise and fitted with the
/// ordinary fit's errors-in-variables bias; its note on the runs that borrow their
/// scenario's noise then named other runs than the diagnosis's own.
#[test]
fn the_base_fit_is_the_fit_of_the_runs_as_recorded() {
    use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
    use qualityrail_diagnosis::candidates::Candidate;
    use qualityrail_diagnosis::{diagnose, Options};
    use qualityrail_fit::{fit_campaign, FitOptions};
    use qualityrail_model::Params;
    let config = RigConfig { seed: 2, ..Profile::realistic().apply(RigConfig::default()) };
    let mut c = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
    // One run with too little free rolling of its own: it borrows its scenario's noise.
    let run = &mut c.runs[4];
    let keep: Vec<usize> = (0..run.len()).filter(|&i| run.slip[i].abs() >= 0.02 || run.time_s[i] > run.time_s[0] + 0.3 && run.time_s[i] < run.time_s[0] + 0.5).collect();
    for col in [&mut run.time_s, &mut run.slip, &mut run.load_n, &mut run.speed_mps, &mut run.wetness, &mut run.force_n] {
        *col = keep.iter().map(|&i| col[i]).collect();
    }
    let options = Options { candidates: vec![Candidate::RollingResistance], ..Options::default() };
    let d = diagnose(&c, &options, &mut |_, _, _| {}).unwrap();
    let fit_options = FitOptions { holdout: d.holdout.clone(), refine: true, plain_refinement: true, ..Default::default() };
    let fit = fit_campaign(&c, &Params::default_tyre(), &fit_options, &mut |_, _, _| {}).unwrap();
    assert!(d.base.as_ref() == Some(&fit.params), "the diagnosis's base fit differs from the fit of the recorded runs");
    let borrowed: Vec<&String> = d.notes.iter().filter(|n| n.contains("too little free rolling of their own")).collect();
    assert_eq!(borrowed.len(), 1, "{:?}", d.notes);
    assert!(borrowed[0].starts_with("1 of "), "{}", borrowed[0]);
}

/// A single effect's own fit that ends in a local minimum does not make a pair: on the
/// `issue10-like` profile (seed 2, force lag) the lag's own fit from the refit's laws cost
/// 1.44·10⁹ on the calibration runs, the lag + thermal pair's set with thermal off
/// 5.11·10⁸, and thermal was named beside the lag as a second effect that is not there.
/// The lag now takes the pair's set with thermal off, and is named alone.
#[test]
fn a_pair_is_not_credited_with_a_better_minimum_of_its_first_effect() {
    use qualityrail_campaign::{Form, RigEffect};
    use qualityrail_diagnosis::bench::run_truth;
    let issue10 = RigVariant { profile: Some(profile_file("issue10-like")), ..RigVariant::default() };
    let form = Form::from_name(RigEffect::RelaxationLag, "force_lag").unwrap();
    let r = run_truth(&[(RigEffect::RelaxationLag, form)], 1.0, 2, &issue10).unwrap();
    assert_eq!(r.effects, ["relaxation_lag"], "{:?}", r.candidates);
    // 0.82 since the high band is pooled in cells (0.85 was the bound before).
    assert!(r.shrink > 0.8, "shrink {}", r.shrink);
}

/// A thermal change that settles within one braking: the rig's saturating thermal with its
/// energy scale pinned at 30 kJ (a lock-up slides about that much), friction 15 % lower
/// once settled, on the `realistic` recorder. The candidate's drifting law 1/(1 + k·W) left
/// such campaigns `unexplained` or `none` (the independent generator's thermal, E0 15–50
/// kJ: shrinks 0.19–0.32); with the saturation fitted from a settling start it is named.
#[test]
fn a_thermal_change_that_settles_within_a_braking_is_named() {
    use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
    use qualityrail_campaign::{Effects, Form, RigEffect};
    use qualityrail_diagnosis::{diagnose, Options};
    use qualityrail_model::Params;
    let mut effects = Effects::default();
    effects.set(RigEffect::Thermal, 1.0);
    effects.set_form(RigEffect::Thermal, Form::from_name(RigEffect::Thermal, "saturating").unwrap()).unwrap();
    effects.set_parameter(RigEffect::Thermal, "k", -0.15).unwrap();
    effects.set_parameter(RigEffect::Thermal, "energy0", 3e4).unwrap();
    let config = RigConfig { seed: 2, effects, ..Profile::realistic().apply(RigConfig::default()) };
    let c = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
    let d = diagnose(&c, &Options::default(), &mut |_, _, _| {}).unwrap();
    assert_eq!(d.verdict, "thermal", "{:?}", d.candidates.iter().map(|c| (c.effect, c.shrink)).collect::<Vec<_>>());
    assert!(d.shrink >= 0.6, "shrink {}", d.shrink);
    let thermal = d.candidates.iter().find(|c| c.effect.name() == "thermal").unwrap();
    let saturation = thermal.params["effects.thermal.saturation"];
    assert!(saturation < 0.5, "saturation {saturation}: the drifting law was kept");
}

/// The gap (N) of `model` over `runs` (held-out runs of `d`), its units pooled as the
/// diagnosis pools them, with `d`'s predictions (`Diagnosis::predictions`) and weights.
fn gap_as_handed_out(d: &qualityrail_diagnosis::Diagnosis, runs: &[qualityrail_campaign::Run], model: &qualityrail_model::Model) -> f64 {
    use qualityrail_diagnosis::metric::{pool, pooled_gap_sq, units};
    let refs: Vec<&qualityrail_campaign::Run> = runs.iter().collect();
    let preds = d.predictions(model, &refs);
    let all = refs.iter().zip(&preds).flat_map(|(run, p)| units(run, p, &d.weights_of(run))).collect();
    pooled_gap_sq(&pool(all)).sqrt()
}

/// The held-out runs and predictions the diagnosis hands out (`Diagnosis::held_runs`,
/// `Diagnosis::predictions`; what the report plots) are those its gaps were measured on.
/// On the `harsh` recorder (slip offsets, an 8 ms skew) a rolling-resistance campaign is
/// named with the delay: pooled over the held-out runs, the base model's predictions
/// reproduce the base gap, and the verdict's model on `held_runs_after` (aligned by the
/// named delay) the gap after; the runs as recorded give another base gap (their slip
/// offsets not undone). On `realistic` (a force channel response taken) a clean
/// campaign's base gap is reproduced too.
#[test]
fn the_held_out_runs_and_predictions_handed_out_reproduce_the_gaps() {
    use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
    use qualityrail_campaign::{Effects, Run};
    use qualityrail_model::{Model, Params};
    let diagnosed = |profile: Profile, effect: Option<Effect>, seed: u64| {
        let mut effects = Effects::default();
        if let Some(e) = effect {
            effects.set(e, 1.0);
        }
        let config = RigConfig { seed, effects, ..profile.apply(RigConfig::default()) };
        let campaign = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
        let d = qualityrail_diagnosis::diagnose(&campaign, &Default::default(), &mut |_, _, _| {}).unwrap();
        (campaign, d)
    };
    let (campaign, d) = diagnosed(Profile::harsh(), Some(Effect::RollingResistance), 1);
    assert_eq!(d.effects, ["rolling_resistance", "channel_delay"], "{:?}", d.candidates);
    assert!(d.verdict_delay_s().is_some_and(|s| s.abs() > 0.004), "{:?}", d.verdict_delay_s());
    assert!(d.slip_offset_max > 1e-3, "{}", d.slip_offset_max);
    let base = Model::new(d.base.clone().unwrap()).unwrap();
    let before = gap_as_handed_out(&d, &d.held_runs, &base);
    assert!((before / d.gap_before_n - 1.0).abs() < 1e-12, "{before} N against {} N", d.gap_before_n);
    let after = gap_as_handed_out(&d, &d.held_runs_after(), &Model::new(d.augmented().unwrap().clone()).unwrap());
    assert!((after / d.gap_after_n - 1.0).abs() < 1e-12, "{after} N against {} N", d.gap_after_n);
    let recorded: Vec<Run> = d.held_runs.iter().map(|h| campaign.runs.iter().find(|r| r.name == h.name).unwrap().clone()).collect();
    let as_recorded = gap_as_handed_out(&d, &recorded, &base);
    assert!((as_recorded / d.gap_before_n - 1.0).abs() > 0.05, "the recorded runs' gap {as_recorded} N against {} N", d.gap_before_n);

    let (_, d) = diagnosed(Profile::realistic(), None, 3);
    assert!(d.force_filter_hz.is_some(), "a force channel response on realistic");
    let before = gap_as_handed_out(&d, &d.held_runs, &Model::new(d.base.clone().unwrap()).unwrap());
    assert!((before / d.gap_before_n - 1.0).abs() < 1e-12, "{before} N against {} N", d.gap_before_n);
}

/// Twenty single force samples corrupted by ±15 kN (a recorder's glitches, one in every
/// 11,600 samples) in a clean `realistic` campaign: without the spikes' samples left out
/// they made it `unexplained` (gap/floor 0.86 → 1.71, seed 5, at other positions); with
/// them left out it is `none` within 2 % of the clean campaign's gap (5 % over it while the
/// force noise at held locks still took the spikes in), and a note counts them. The clean
/// campaign itself has none to leave out.
#[test]
fn isolated_force_spikes_are_left_out_and_named_in_a_note() {
    use qualityrail_campaign::rig::{simulate, test_matrix, RigConfig};
    use qualityrail_model::Params;
    let config = RigConfig { seed: 5, ..Profile::realistic().apply(RigConfig::default()) };
    let clean = simulate(&Params::default_tyre(), &config, &test_matrix()).unwrap();
    let mut spiked = clean.clone();
    let total: usize = spiked.runs.iter().map(|r| r.len()).sum();
    let every = total / 20;
    let (mut k, mut injected) = (0usize, 0usize);
    for run in &mut spiked.runs {
        let n = run.len();
        for (i, f) in run.force_n.iter_mut().enumerate() {
            if (k + i) % every == every / 2 && i > 0 && i + 1 < n {
                *f += if (k + i) / every % 2 == 0 { 15_000.0 } else { -15_000.0 };
                injected += 1;
            }
        }
        k += n;
    }
    let diagnosed = |c: &qualityrail_campaign::Campaign| qualityrail_diagnosis::diagnose(c, &Default::default(), &mut |_, _, _| {}).unwrap();
    let (a, b) = (diagnosed(&clean), diagnosed(&spiked));
    let spike_note = |d: &qualityrail_diagnosis::Diagnosis| d.notes.iter().find(|n| n.contains("isolated force spike")).cloned();
    assert_eq!(spike_note(&a), None, "{:?}", a.notes);
    assert_eq!(a.verdict, "none");
    let note = spike_note(&b).expect("a note on the spikes");
    let found: usize = note.split(' ').next().unwrap().parse().unwrap();
    assert_eq!(found, injected, "{note}");
    assert_eq!(b.verdict, "none", "gap/floor {}", b.gap_ratio);
    assert!((b.gap_before_n / a.gap_before_n - 1.0).abs() < 0.02, "gap {} N against {} N; {injected} injected: {note}", b.gap_before_n, a.gap_before_n);
}
