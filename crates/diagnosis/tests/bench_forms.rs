//! The diagnosis bench per measurement profile and effect form: the plan picks the forms
//! `--forms` asks for, the case records its form and held-out flag, the "none above 2×
//! floor" column comes from gap_ratio, the tables aggregate as documented, and the
//! parallel run equals the serial one.

use qualityrail_campaign::rig::Profile;
use qualityrail_campaign::{Effects, Form, FormPool, RigEffect};
use qualityrail_diagnosis::bench::{
    false_claim, is_correct, none_above_floor, plan, run_cases, summaries, table, CaseResult, FormMode, Plan, RigVariant,
};

/// A plan of `effects` with `forms`, seeds 1..=`seeds`, no clean case, on `exact`.
fn plan_of(effects: &[RigEffect], forms: FormMode, seeds: u64) -> Plan {
    Plan {
        variants: vec![RigVariant::default()],
        effects: effects.to_vec(),
        pairs: Vec::new(),
        levels: vec![1.0],
        seeds,
        clean: 0,
        forms,
    }
}

#[test]
fn held_out_mode_uses_the_held_out_form() {
    let cases = plan(&plan_of(&RigEffect::ALL, FormMode::HeldOut, 2));
    assert_eq!(cases.len(), 2 * RigEffect::ALL.len());
    for c in &cases {
        let (e, f) = c.truth[0];
        assert_eq!(f, Form::held_out(e), "{}", c.label());
        assert!(f.is_held_out());
    }
}

#[test]
fn tuning_mode_draws_a_tuning_form_from_the_seed() {
    let cases = plan(&plan_of(&RigEffect::ALL, FormMode::Tuning, 8));
    let mut seen_non_default = false;
    for c in &cases {
        let (e, f) = c.truth[0];
        assert!(Form::tuning_for(e).contains(&f), "{}", c.label());
        let mut fx = Effects::default();
        fx.random_forms(c.seed, FormPool::Tuning);
        assert_eq!(f, fx.form(e), "{}: not the seed's draw", c.label());
        seen_non_default |= !f.is_default();
    }
    assert!(seen_non_default, "8 seeds drew only default forms");
}

#[test]
fn all_mode_runs_every_form_and_default_mode_the_default() {
    let judder = RigEffect::Judder;
    let all: Vec<Form> = plan(&plan_of(&[judder], FormMode::All, 1)).iter().map(|c| c.truth[0].1).collect();
    assert_eq!(all, Form::all_for(judder));
    let default: Vec<Form> = plan(&plan_of(&[judder], FormMode::Default, 3)).iter().map(|c| c.truth[0].1).collect();
    assert_eq!(default, vec![Form::default_for(judder); 3]);
}

#[test]
fn plan_runs_each_profile_pairs_and_clean() {
    let p = Plan {
        variants: vec![RigVariant::default(), RigVariant { profile: Some(Profile::realistic()), ..RigVariant::default() }],
        effects: vec![RigEffect::Thermal],
        pairs: vec![[RigEffect::RelaxationLag, RigEffect::Thermal]],
        levels: vec![1.0, 0.3],
        seeds: 2,
        clean: 3,
        forms: FormMode::HeldOut,
    };
    let cases = plan(&p);
    // per profile: 1 effect × 2 levels × 2 seeds + 1 pair × 2 × 2 + 3 clean
    assert_eq!(cases.len(), 2 * (4 + 4 + 3));
    assert!(cases[..11].iter().all(|c| c.variant.profile.is_none()));
    assert_eq!(cases[11].variant.profile.as_ref().unwrap().name, "realistic");
    let pair = &cases[4];
    assert_eq!(pair.truth, vec![(RigEffect::RelaxationLag, Form::LagLoadLength), (RigEffect::Thermal, Form::ThermalDistance)]);
    assert!(cases[8].truth.is_empty() && cases[8].level == 0.0);
}

#[test]
fn none_above_floor_comes_from_gap_ratio() {
    assert!(none_above_floor("none", 2.01));
    assert!(!none_above_floor("none", 2.0));
    assert!(!none_above_floor("none", 1.2));
    assert!(!none_above_floor("thermal", 5.0));
    assert!(!none_above_floor("unexplained", 5.0));
}

#[test]
fn correctness_of_clean_outside_single_and_pair() {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert!(is_correct(&[], "none", &[]));
    assert!(!is_correct(&[], "thermal", &s(&["thermal"])));
    assert!(is_correct(&[("load_oscillation", false)], "unexplained", &[]));
    assert!(!is_correct(&[("load_oscillation", false)], "judder", &s(&["judder"])));
    assert!(is_correct(&[("judder", true)], "judder", &s(&["judder"])));
    assert!(!is_correct(&[("judder", true)], "none", &[]));
    let pair = [("relaxation_lag", true), ("thermal", true)];
    assert!(is_correct(&pair, "thermal", &s(&["thermal", "relaxation_lag"])));
    assert!(!is_correct(&pair, "thermal", &s(&["thermal"])));
}

/// A synthetic result (no diagnosis run).
fn synthetic(effect: &str, form: &str, held_out: bool, verdict: &str, correct: bool, gap_ratio: f64) -> CaseResult {
    let in_library = !matches!(effect, "clean" | "load_oscillation");
    CaseResult {
        profile: "realistic".into(),
        effect: effect.into(),
        form: form.into(),
        held_out,
        level: 1.0,
        seed: 1,
        verdict: verdict.into(),
        correct,
        localised: true,
        shrink: if correct { 0.8 } else { 0.0 },
        true_candidate_shrink: 0.5,
        true_candidate_shrinks: if in_library { vec![0.5] } else { Vec::new() },
        oracle_shrink: 0.9,
        gaps: [0.02, 0.01, 0.005],
        gap_ratio,
        none_above_floor: none_above_floor(verdict, gap_ratio),
        effects: if matches!(verdict, "none" | "unexplained") { Vec::new() } else { vec![verdict.into()] },
        in_library,
        seconds: 2.0,
        candidates: Vec::new(),
        repeat_scatter: 0.0,
        repeat_allowance: 0.0,
        force_filter_hz: None,
        force_filter_damping: None,
    }
}

#[test]
fn table_and_summary_aggregate_per_form() {
    let rs = vec![
        synthetic("thermal", "saturating", false, "thermal", true, 4.0),
        synthetic("thermal", "saturating", false, "none", false, 3.0),
        synthetic("thermal", "distance_drift", true, "none", false, 1.5),
        synthetic("thermal", "distance_drift", true, "judder", false, 4.0),
        synthetic("clean", "-", false, "none", true, 1.0),
        synthetic("clean", "-", false, "judder", false, 1.1),
        synthetic("load_oscillation", "two_tone", true, "unexplained", true, 6.0),
    ];
    let rows = table(&rs);
    assert_eq!(rows.len(), 4);
    let sat = &rows[0];
    assert_eq!((sat.form.as_str(), sat.held_out, sat.cases), ("saturating", false, 2));
    assert_eq!(sat.accuracy, 0.5);
    assert_eq!(sat.none_above_floor, 1);
    assert_eq!(sat.false_verdicts, 0);
    assert!((sat.mean_shrink - 0.4).abs() < 1e-12);
    assert_eq!(sat.mean_true_candidate_shrinks, vec![0.5]);
    let drift = &rows[1];
    assert!(drift.held_out);
    assert_eq!(drift.none_above_floor, 0, "gap_ratio 1.5 is below 2× the floor");
    assert_eq!(drift.false_verdicts, 1, "judder is a false claim for thermal");
    assert_eq!(rows[2].false_verdicts, 1);
    assert!(false_claim(&rs[5]) && !false_claim(&rs[4]) && !false_claim(&rs[6]));

    let s = &summaries(&rs)[0];
    assert_eq!(s.profile, "realistic");
    assert_eq!((s.clean_cases, s.clean_none_rate), (2, Some(0.5)));
    assert_eq!((s.outside_cases, s.outside_no_claim_rate), (1, Some(1.0)));
    assert_eq!(s.library.len(), 1);
    let t = &s.library[0];
    assert_eq!((t.tuning_cases, t.tuning_accuracy), (2, Some(0.5)));
    assert_eq!((t.held_out_cases, t.held_out_accuracy), (2, Some(0.0)));
    assert_eq!(s.library_cases, 4);
    assert!((s.mean_shrink.unwrap() - 0.2).abs() < 1e-12);
    assert_eq!((t.above_floor_cases, t.above_floor_accuracy), (4, Some(0.25)));

    // A miss within the floor counts against top-1, not against top-1 above the floor.
    let mut more = rs.clone();
    more.push(synthetic("thermal", "saturating", false, "none", false, 0.9));
    let t = summaries(&more)[0].library[0].clone();
    assert_eq!((t.tuning_cases, t.tuning_accuracy), (3, Some(1.0 / 3.0)));
    assert_eq!((t.above_floor_cases, t.above_floor_accuracy), (4, Some(0.25)));
}

/// Two real cases (a held-out judder form and a clean campaign): the form name and the
/// held-out flag are recorded, and two threads give exactly the serial results.
#[test]
fn parallel_run_equals_serial_and_records_the_form() {
    let mut p = plan_of(&[RigEffect::Judder], FormMode::HeldOut, 1);
    p.clean = 1;
    let cases = plan(&p);
    assert_eq!(cases.len(), 2);
    let serial = run_cases(&cases, 1, &|_| {}).unwrap();
    let parallel = run_cases(&cases, 2, &|_| {}).unwrap();
    let json = |rs: &[CaseResult]| {
        rs.iter()
            .map(|r| serde_json::to_value(CaseResult { seconds: 0.0, ..r.clone() }).unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(json(&serial), json(&parallel));
    let j = &serial[0];
    assert_eq!((j.profile.as_str(), j.effect.as_str(), j.form.as_str(), j.held_out), ("exact", "judder", "speed_tuned", true));
    assert_eq!(j.none_above_floor, none_above_floor(&j.verdict, j.gap_ratio));
    let c = &serial[1];
    assert_eq!((c.effect.as_str(), c.form.as_str(), c.held_out, c.in_library), ("clean", "-", false, false));
}
