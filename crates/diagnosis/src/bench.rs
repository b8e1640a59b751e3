//! The check on rig campaigns whose effect is withheld: for every effect at a level and a
//! seed, the virtual rig makes a campaign with that effect (driving runs added for
//! asymmetry, which only driving data can show), the base model is fitted on the
//! calibration scenarios and the diagnosis runs on the default held-out scenarios. Clean
//! campaigns must give `none`; `load_oscillation` (outside the library) must not give a
//! library effect.
//!
//! The oracle ("refitting with the true effect's form") is the rig's own truth without
//! noise: its held-out gap is the best any refit of the true form can reach, so
//! `oracle_shrink` bounds the achievable shrink from above. With a measurement profile
//! the oracle is the same rig run with every noise off ([`Measurement::without_noise`] and
//! no constant force noise): it keeps what is truth- or recorder-side and deterministic —
//! the form deviation, the anti-alias filter and decimation, the skew, the slip offset,
//! the rig type and ramp shapes — so its force channel is exactly the recorded force
//! without noise.

use std::time::Instant;

use qualityrail_campaign::rig::{simulate, test_matrix, Measurement, Profile, RigConfig};
use qualityrail_campaign::scenario;
use qualityrail_campaign::{effects, Effect, Effects, Form, FormPool, RigEffect, Run};
use qualityrail_model::Params;
use serde::Serialize;

use crate::candidates::Candidate;
use crate::diagnose::{diagnose, Diagnosis, Options};
use crate::metric::{pooled_gap_sq, units};
use crate::phases::Phase;
use crate::rate;
use crate::series::Prediction;

/// One bench case's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    /// The measurement profile's name (`exact` for the default rig).
    pub profile: String,
    /// The injected effect's name, `clean`, or two names joined by `+` for a pair.
    pub effect: String,
    /// The truth effect's form name ([`Form::name`]), `-` on clean, two joined by `+` for
    /// a pair.
    pub form: String,
    /// Whether the truth's form is its effect's held-out form ([`Form::is_held_out`]; for
    /// a pair: either form).
    pub held_out: bool,
    /// Its level (1).
    pub level: f64,
    /// The rig seed.
    pub seed: u64,
    /// The verdict.
    pub verdict: String,
    /// Whether the verdict is right (the effect; `none` on clean; no library effect for
    /// an effect outside the library).
    pub correct: bool,
    /// Whether WHERE overlaps the injected region (true when not applicable).
    pub localised: bool,
    /// Held-out shrink of the verdict (1).
    pub shrink: f64,
    /// Held-out shrink of the true effect's candidate, whatever the verdict (1).
    pub true_candidate_shrink: f64,
    /// Held-out shrink of the noiseless truth (1), the oracle.
    pub oracle_shrink: f64,
    /// Held-out shrink of each true effect's candidate (1), in the order of `effect`'s
    /// names (one for a single effect, two for a pair, none on clean or when the effect
    /// has no candidate).
    pub true_candidate_shrinks: Vec<f64>,
    /// Gaps (1): before, after, floor.
    pub gaps: [f64; 3],
    /// The base gap over the verdict's floor ([`Diagnosis::gap_ratio`], 1).
    pub gap_ratio: f64,
    /// Whether the verdict is `none` while `gap_ratio` exceeds
    /// [`NONE_ABOVE_FLOOR_RATIO`] ([`none_above_floor`]): a missed gap.
    pub none_above_floor: bool,
    /// The effects named, ranked ([`Diagnosis::effects`]).
    pub effects: Vec<String>,
    /// Whether every true effect is a library effect ([`in_library`]); false on clean.
    pub in_library: bool,
    /// Seconds of the diagnosis.
    pub seconds: f64,
    /// Every candidate, best first: (effect, shrink, t statistic, significant).
    pub candidates: Vec<(String, f64, f64, bool)>,
    /// The runs' force-scale spread between repeats carried by the floor
    /// ([`Diagnosis::repeat_scatter_rel`], 1): 0 when the repeats agree to within the noise.
    pub repeat_scatter: f64,
    /// The repeat allowance that spread gives the verdict's floor
    /// ([`Diagnosis::repeat_allowance`], 1, of the peak force).
    pub repeat_allowance: f64,
    /// The natural frequency (a Butterworth's cut-off) of the force channel's response the
    /// held-out scores were made with ([`Diagnosis::force_filter_hz`], Hz), `None`
    /// unfiltered.
    pub force_filter_hz: Option<f64>,
    /// Its damping ratio ([`Diagnosis::force_filter_damping`], 1), `None` unfiltered.
    pub force_filter_damping: Option<f64>,
}

/// Whether `d`'s WHERE overlaps the region `effect` acts in.
pub fn localised(effect: Option<Effect>, d: &Diagnosis) -> bool {
    let w = &d.where_;
    match effect {
        None => true,
        Some(Effect::LoadOscillation) => w
            .frequency_hz
            .is_some_and(|f| (f - effects::LOAD_OSCILLATION_FREQUENCY_HZ).abs() < 0.5),
        Some(Effect::RollingResistance) => w.any && w.slip_min < 0.03,
        Some(Effect::RelaxationLag) => {
            w.any && (w.phases.contains(&Phase::Ramp) || w.phases.contains(&Phase::Release))
        }
        Some(Effect::Judder) => {
            w.any
                && w.condition != "wet"
                && w.slip_max > 0.3
                && w.frequency_hz.is_some_and(|f| (f - effects::JUDDER_FREQUENCY_HZ).abs() < 3.0)
        }
        Some(Effect::Thermal) => w.any && w.slip_max > 0.2,
        Some(Effect::SlidingVelocity) => w.any && w.condition != "dry" && w.slip_max > 0.3,
        Some(Effect::Asymmetry) => w.any && w.direction != "braking",
    }
}

/// How the bench's rig differs from the default rig (to check that the diagnosis does
/// not lean on one rig's fingerprints).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RigVariant {
    /// Measurement profile (sample rate, constant force noise, [`Measurement`]); `None` =
    /// the default rig (`exact`).
    pub profile: Option<Profile>,
    /// Sample rate (Hz), overriding the profile's; `None` = the profile's.
    pub sample_rate_hz: Option<f64>,
    /// Constant force noise RMS (N), overriding the profile's; `None` = the profile's.
    pub force_noise_n: Option<f64>,
    /// Driving runs in every campaign, not only in the asymmetry cases.
    pub drive_always: bool,
    /// The diagnosis on every sample as recorded ([`Options::full_rate`]), not on block
    /// means above the analysis rate.
    pub full_rate: bool,
}

/// The oracle's rig: `config` with every noise off (constant and load-proportional force
/// noise, slip, speed and load noise) and everything else kept, so that its force
/// channel is the data's recorded force without the noise.
pub fn oracle_config(config: &RigConfig) -> RigConfig {
    RigConfig {
        force_noise_n: 0.0,
        measurement: Measurement::without_noise(&config.measurement),
        ..config.clone()
    }
}

/// Runs one case: `effect` (None = clean) at `level` with rig seed `seed` on the default
/// rig.
pub fn run_case(effect: Option<Effect>, level: f64, seed: u64) -> Result<CaseResult, String> {
    run_case_on(effect, level, seed, &RigVariant::default())
}

/// Runs one case on the rig changed by `variant` (the effect in its default form).
pub fn run_case_on(effect: Option<Effect>, level: f64, seed: u64, variant: &RigVariant) -> Result<CaseResult, String> {
    let truth: Vec<(RigEffect, Form)> = effect.map(|e| (RigEffect::from(e), Form::default_for(e))).into_iter().collect();
    run_truth(&truth, level, seed, variant)
}

/// Ratio of the base gap to the floor ([`Diagnosis::gap_ratio`], 1) above which a `none`
/// verdict counts as a missed gap in the bench's "none above 2× floor" column.
pub const NONE_ABOVE_FLOOR_RATIO: f64 = 2.0;

/// Whether `verdict` is `none` while the base gap is more than [`NONE_ABOVE_FLOOR_RATIO`]
/// times the floor (`gap_ratio`, 1).
pub fn none_above_floor(verdict: &str, gap_ratio: f64) -> bool {
    verdict == "none" && gap_ratio > NONE_ABOVE_FLOOR_RATIO
}

/// Whether the diagnosis library has a candidate for `effect`, checked at run time by
/// name ([`Candidate::from_name`]), so that `channel_delay` counts as a library effect
/// exactly when the library has its candidate.
pub fn in_library(effect: RigEffect) -> bool {
    Candidate::from_name(effect.name()).is_some()
}

/// Whether a diagnosis with `verdict` and ranked `effects` is right for the truth
/// `truth` (effect names, empty = clean; `library` says for each whether it is a library
/// effect): clean → `none`; any effect outside the library → no library claim (`none`
/// or `unexplained`); one library effect → the verdict is it (top-1); two library
/// effects → both are in `effects` (top-2).
pub fn is_correct(truth: &[(&str, bool)], verdict: &str, effects: &[String]) -> bool {
    match truth {
        [] => verdict == "none",
        t if t.iter().any(|(_, lib)| !lib) => verdict == "none" || verdict == "unexplained",
        [(name, _)] => verdict == *name,
        t => t.iter().all(|(name, _)| effects.iter().any(|e| e == name)),
    }
}

/// Whether `d`'s WHERE overlaps the region `effect` in `form` acts in. As [`localised`]
/// for the default forms, except: a judder form whose frequency is not fixed at 18 Hz
/// (`random_frequency`, `gaussian`, `speed_tuned`) is localised by any frequency in 8–30 Hz; a
/// `load_oscillation` form other than the 2.5 Hz bounce by a frequency in 1–6 Hz;
/// `channel_delay` like the relaxation lag (ramp or release transients).
pub fn localised_form(effect: RigEffect, form: Form, d: &Diagnosis) -> bool {
    let w = &d.where_;
    match (effect, form) {
        (RigEffect::ChannelDelay, _) => {
            w.any && (w.phases.contains(&Phase::Ramp) || w.phases.contains(&Phase::Release))
        }
        (RigEffect::Judder, Form::JudderRandomFrequency | Form::JudderGaussian | Form::JudderSpeedTuned) => {
            w.any
                && w.condition != "wet"
                && w.slip_max > 0.3
                && w.frequency_hz.is_some_and(|f| (8.0..=30.0).contains(&f))
        }
        (RigEffect::LoadOscillation, f) if f != Form::LoadBounce => {
            w.frequency_hz.is_some_and(|f| (1.0..=6.0).contains(&f))
        }
        (e, _) => localised(e.effect(), d),
    }
}

/// Runs one case whose truth has the effects `truth` (each in its form; empty = clean),
/// every one at `level` (1), with rig seed `seed` on the rig changed by `variant`.
/// Driving runs are added when asymmetry is among them (or `variant.drive_always`). The
/// form's parameters are drawn from the seed by the rig, as in any campaign.
pub fn run_truth(truth: &[(RigEffect, Form)], level: f64, seed: u64, variant: &RigVariant) -> Result<CaseResult, String> {
    let mut fx = Effects::default();
    for &(e, form) in truth {
        fx.set(e, level);
        fx.set_form(e, form)?;
    }
    let default = match &variant.profile {
        Some(p) => p.apply(RigConfig::default()),
        None => RigConfig::default(),
    };
    let config = RigConfig {
        seed,
        effects: fx,
        drive: variant.drive_always || truth.iter().any(|(e, _)| *e == RigEffect::Asymmetry),
        sample_rate_hz: variant.sample_rate_hz.unwrap_or(default.sample_rate_hz),
        force_noise_n: variant.force_noise_n.unwrap_or(default.force_noise_n),
        ..default
    };
    let params = Params::default_tyre();
    let specs = test_matrix();
    let campaign = simulate(&params, &config, &specs).map_err(|e| e.to_string())?;
    let start = Instant::now();
    let options = Options { full_rate: variant.full_rate, ..Options::default() };
    let d = match diagnose(&campaign, &options, &mut |_, _, _| {}) {
        Ok(d) => d,
        Err(e) => return Ok(failed_case(truth, level, seed, variant, &e, start.elapsed().as_secs_f64())),
    };
    let seconds = start.elapsed().as_secs_f64();
    // Oracle: the noiseless truth on the held-out runs, recorded as the data were.
    let clean = simulate(&params, &oracle_config(&config), &specs).map_err(|e| e.to_string())?;
    // Both at the rate the diagnosis worked at, whose weights they are scored with.
    let campaign = rate::with_block(&campaign, d.analysis_block);
    let clean = rate::with_block(&clean, d.analysis_block);
    let groups = scenario::group(&campaign);
    let held = scenario::select(&groups, &d.holdout, "bench").map_err(|e| e.to_string())?;
    let runs: Vec<(&Run, &Run)> = held
        .iter()
        .flat_map(|&i| groups[i].runs.iter().map(|&r| (&campaign.runs[r], &clean.runs[r])))
        .collect();
    let mut all = Vec::new();
    for (data, truth_run) in &runs {
        // A perfect model fed the recorded slip: the noiseless force moved by the slip's
        // recording error through the curve's slope (as the diagnosis's whitening and
        // floor assume; pinned free rolling has slope 0 there), so that the oracle is
        // scored on the same footing as every model.
        let w = d.weights_of(data);
        let smooth_n = (0..data.len())
            .map(|i| truth_run.force_n[i] + w.slope_n[i] * (data.slip[i] - truth_run.slip[i]))
            .collect();
        let pred = Prediction { smooth_n, oscillation_n: vec![0.0; data.len()] };
        all.extend(units(data, &pred, &w));
    }
    let oracle_gap = pooled_gap_sq(&all).sqrt();
    let floor = d.noise_floor_n;
    let ex = |g: f64| (g * g - floor * floor).max(0.0).sqrt();
    let ex_before = ex(d.gap_before_n);
    let oracle_shrink = if ex_before > 0.0 { 1.0 - ex(oracle_gap) / ex_before } else { 0.0 };
    let join = |names: Vec<&str>, none: &str| if names.is_empty() { none.to_string() } else { names.join("+") };
    let names: Vec<(&str, bool)> = truth.iter().map(|(e, _)| (e.name(), in_library(*e))).collect();
    let correct = is_correct(&names, &d.verdict, &d.effects);
    let true_candidate_shrinks: Vec<f64> = truth
        .iter()
        .filter_map(|(e, _)| d.candidates.iter().find(|c| c.effect.name() == e.name()).map(|c| c.shrink))
        .collect();
    let localised = truth.iter().all(|&(e, f)| localised_form(e, f, &d));
    Ok(CaseResult {
        profile: variant.profile.as_ref().map_or_else(|| "exact".to_string(), |p| p.name.clone()),
        effect: join(truth.iter().map(|(e, _)| e.name()).collect(), "clean"),
        form: join(truth.iter().map(|(_, f)| f.name()).collect(), "-"),
        held_out: truth.iter().any(|(_, f)| f.is_held_out()),
        localised,
        level,
        seed,
        verdict: d.verdict.clone(),
        correct,
        shrink: d.shrink,
        true_candidate_shrink: true_candidate_shrinks.first().copied().unwrap_or(0.0),
        true_candidate_shrinks,
        oracle_shrink,
        gaps: [d.gap_before, d.gap_after, d.noise_floor],
        gap_ratio: d.gap_ratio,
        none_above_floor: none_above_floor(&d.verdict, d.gap_ratio),
        effects: d.effects.clone(),
        in_library: !truth.is_empty() && names.iter().all(|(_, lib)| *lib),
        seconds,
        candidates: d
            .candidates
            .iter()
            .map(|c| (c.effect.name().to_string(), c.shrink, c.t_statistic, c.significant))
            .collect(),
        repeat_scatter: d.repeat_scatter_rel,
        repeat_allowance: d.repeat_allowance,
        force_filter_hz: d.force_filter_hz,
        force_filter_damping: d.force_filter_damping,
    })
}

/// The result of a case whose diagnosis failed: verdict `error: …`, never correct, so a
/// failing diagnosis counts against the bench instead of stopping it.
fn failed_case(truth: &[(RigEffect, Form)], level: f64, seed: u64, variant: &RigVariant, error: &str, seconds: f64) -> CaseResult {
    let join = |names: Vec<&str>, none: &str| if names.is_empty() { none.to_string() } else { names.join("+") };
    CaseResult {
        profile: variant.profile.as_ref().map_or_else(|| "exact".to_string(), |p| p.name.clone()),
        effect: join(truth.iter().map(|(e, _)| e.name()).collect(), "clean"),
        form: join(truth.iter().map(|(_, f)| f.name()).collect(), "-"),
        held_out: truth.iter().any(|(_, f)| f.is_held_out()),
        localised: false,
        level,
        seed,
        verdict: format!("error: {error}"),
        correct: false,
        shrink: 0.0,
        true_candidate_shrink: 0.0,
        true_candidate_shrinks: Vec::new(),
        oracle_shrink: 0.0,
        gaps: [f64::NAN; 3],
        gap_ratio: f64::NAN,
        none_above_floor: false,
        effects: Vec::new(),
        in_library: !truth.is_empty() && truth.iter().all(|(e, _)| in_library(*e)),
        seconds,
        candidates: Vec::new(),
        repeat_scatter: f64::NAN,
        repeat_allowance: f64::NAN,
        force_filter_hz: None,
        force_filter_damping: None,
    }
}

/// How the bench chooses the truth effect's form (`--forms`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FormMode {
    /// The default form ([`Form::default_for`], today's rig).
    Default,
    /// One of the tuning forms ([`Form::tuning_for`]: all but the held-out one), drawn
    /// from the case's seed ([`Effects::random_forms`] with [`FormPool::Tuning`]).
    Tuning,
    /// The held-out form ([`Form::held_out`]).
    HeldOut,
    /// Every form of the effect, one case each.
    All,
}

impl FormMode {
    /// Every mode, in the order of the valid names.
    pub const ALL: [FormMode; 4] = [FormMode::Default, FormMode::Tuning, FormMode::HeldOut, FormMode::All];

    /// The name on the command line: `default`, `tuning`, `held_out` or `all`.
    pub fn name(self) -> &'static str {
        match self {
            FormMode::Default => "default",
            FormMode::Tuning => "tuning",
            FormMode::HeldOut => "held_out",
            FormMode::All => "all",
        }
    }

    /// The mode called `name` (as [`FormMode::name`]).
    pub fn from_name(name: &str) -> Option<FormMode> {
        FormMode::ALL.into_iter().find(|m| m.name() == name.trim())
    }

    /// The forms of `effect` one seed's cases use: one form, or every form for `All`.
    pub fn forms(self, effect: RigEffect, seed: u64) -> Vec<Form> {
        match self {
            FormMode::Default => vec![Form::default_for(effect)],
            FormMode::HeldOut => vec![Form::held_out(effect)],
            FormMode::All => Form::all_for(effect),
            FormMode::Tuning => {
                let mut fx = Effects::default();
                fx.random_forms(seed, FormPool::Tuning);
                vec![fx.form(effect)]
            }
        }
    }
}

/// One bench case: the inputs of [`run_truth`].
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// The rig (measurement profile and overrides).
    pub variant: RigVariant,
    /// The true effects and their forms; empty = clean.
    pub truth: Vec<(RigEffect, Form)>,
    /// Level of every true effect (1; 0 on clean).
    pub level: f64,
    /// The rig seed.
    pub seed: u64,
}

impl Case {
    /// Runs the case ([`run_truth`]); deterministic from its fields.
    pub fn run(&self) -> Result<CaseResult, String> {
        run_truth(&self.truth, self.level, self.seed, &self.variant)
    }

    /// A short label for progress and errors, e.g. `realistic judder@late_onset 1 #3`.
    pub fn label(&self) -> String {
        let profile = self.variant.profile.as_ref().map_or("exact", |p| p.name.as_str());
        if self.truth.is_empty() {
            return format!("{profile} clean #{}", self.seed);
        }
        let truth: Vec<String> = self.truth.iter().map(|(_, f)| f.to_string()).collect();
        format!("{profile} {} {} #{}", truth.join("+"), self.level, self.seed)
    }
}

/// What a bench runs: every rig variant (profile) × (every effect and pair × level ×
/// seed × form, then the clean seeds).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The rigs, one per measurement profile, in output order.
    pub variants: Vec<RigVariant>,
    /// Single effects to inject (library, `load_oscillation`, `channel_delay`).
    pub effects: Vec<RigEffect>,
    /// Pairs of effects injected together.
    pub pairs: Vec<[RigEffect; 2]>,
    /// Levels (1).
    pub levels: Vec<f64>,
    /// Seeds 1..=seeds per effect (or pair), level and form.
    pub seeds: u64,
    /// Clean campaigns per variant (seeds 1..=clean).
    pub clean: u64,
    /// How the true effects' forms are chosen.
    pub forms: FormMode,
}

/// The cases of `plan`, in output order: per variant, every effect (level, seed, form),
/// every pair (level, seed, every combination of the two effects' forms), then clean.
pub fn plan(plan: &Plan) -> Vec<Case> {
    let mut cases = Vec::new();
    for variant in &plan.variants {
        let truths: Vec<Vec<RigEffect>> =
            plan.effects.iter().map(|&e| vec![e]).chain(plan.pairs.iter().map(|p| p.to_vec())).collect();
        for truth in &truths {
            for &level in &plan.levels {
                for seed in 1..=plan.seeds {
                    let mut combos: Vec<Vec<(RigEffect, Form)>> = vec![Vec::new()];
                    for &e in truth {
                        let forms = plan.forms.forms(e, seed);
                        combos = combos
                            .iter()
                            .flat_map(|c| forms.iter().map(move |&f| c.iter().copied().chain([(e, f)]).collect()))
                            .collect();
                    }
                    for truth in combos {
                        cases.push(Case { variant: variant.clone(), truth, level, seed });
                    }
                }
            }
        }
        for seed in 1..=plan.clean {
            cases.push(Case { variant: variant.clone(), truth: Vec::new(), level: 0.0, seed });
        }
    }
    cases
}

/// Runs `cases` on `jobs` threads (a pool of its own; 1 = serial on this thread) and
/// returns the results in case order, the same as a serial run (each case depends on its
/// fields only). `on_done(i)` is called as case `i` finishes, from any thread. The first
/// failing case in case order gives the error, named by its [`Case::label`].
pub fn run_cases(cases: &[Case], jobs: usize, on_done: &(dyn Fn(usize) + Sync)) -> Result<Vec<CaseResult>, String> {
    use rayon::prelude::*;
    let one = |(i, c): (usize, &Case)| {
        let r = c.run().map_err(|e| format!("case {} ({}): {e}", i + 1, c.label()));
        on_done(i);
        r
    };
    let results: Vec<Result<CaseResult, String>> = if jobs <= 1 {
        cases.iter().enumerate().map(one).collect()
    } else {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build().map_err(|e| format!("thread pool of {jobs}: {e}"))?;
        pool.install(|| cases.par_iter().enumerate().map(one).collect())
    };
    results.into_iter().collect()
}

/// Whether `r` names an effect (the verdict or a ranked one) that is not among its true
/// effects: a false claim (on clean or an out-of-library effect, any library verdict).
pub fn false_claim(r: &CaseResult) -> bool {
    let truth: Vec<&str> = if r.effect == "clean" { Vec::new() } else { r.effect.split('+').collect() };
    let named: Vec<&str> = if r.effects.is_empty() {
        match r.verdict.as_str() {
            "none" | "unexplained" => Vec::new(),
            v => vec![v],
        }
    } else {
        r.effects.iter().map(String::as_str).collect()
    };
    named.iter().any(|n| !truth.contains(n))
}

/// One row of the bench table.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Measurement profile name.
    pub profile: String,
    /// Effect name or `clean` (`a+b` for a pair).
    pub effect: String,
    /// Form name (`-` on clean, `a+b` for a pair).
    pub form: String,
    /// Whether the form is held out.
    pub held_out: bool,
    /// Level (1).
    pub level: f64,
    /// Cases.
    pub cases: usize,
    /// Fraction of correct verdicts (1): top-1 accuracy (top-2 for a pair); for clean
    /// 1 − false positives.
    pub accuracy: f64,
    /// Mean held-out shrink of the verdict (1).
    pub mean_shrink: f64,
    /// Mean held-out shrink of each true effect's candidate (1), one per true effect.
    pub mean_true_candidate_shrinks: Vec<f64>,
    /// Mean oracle shrink (1).
    pub mean_oracle_shrink: f64,
    /// Localisation hits / cases.
    pub localised: usize,
    /// Cases naming an effect that is not in the truth ([`false_claim`]).
    pub false_verdicts: usize,
    /// Cases whose verdict is `none` with the gap above 2× the floor ([`none_above_floor`]).
    pub none_above_floor: usize,
    /// Mean seconds of the diagnosis (s).
    pub mean_seconds: f64,
    /// Verdicts seen, e.g. `thermal×2, none×1`.
    pub verdicts: String,
}

/// Groups `results` into table rows by profile, effect, form and level, in order of
/// appearance.
pub fn table(results: &[CaseResult]) -> Vec<Row> {
    let key = |r: &CaseResult| (r.profile.clone(), r.effect.clone(), r.form.clone(), r.level);
    let mut keys: Vec<(String, String, String, f64)> = Vec::new();
    for r in results {
        if !keys.contains(&key(r)) {
            keys.push(key(r));
        }
    }
    keys.into_iter()
        .map(|k| {
            let rs: Vec<&CaseResult> = results.iter().filter(|r| key(r) == k).collect();
            let n = rs.len().max(1) as f64;
            let mean = |f: &dyn Fn(&CaseResult) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / n;
            let mut counts: Vec<(String, usize)> = Vec::new();
            for r in &rs {
                let v = if r.effects.len() > 1 { r.effects.join("+") } else { r.verdict.clone() };
                match counts.iter_mut().find(|(c, _)| *c == v) {
                    Some(c) => c.1 += 1,
                    None => counts.push((v, 1)),
                }
            }
            let width = rs.iter().map(|r| r.true_candidate_shrinks.len()).max().unwrap_or(0);
            let (profile, effect, form, level) = k;
            Row {
                held_out: rs.iter().any(|r| r.held_out),
                accuracy: rs.iter().filter(|r| r.correct).count() as f64 / n,
                mean_shrink: mean(&|r| r.shrink),
                mean_true_candidate_shrinks: (0..width).map(|i| mean(&|r| r.true_candidate_shrinks.get(i).copied().unwrap_or(0.0))).collect(),
                mean_oracle_shrink: mean(&|r| r.oracle_shrink),
                localised: rs.iter().filter(|r| r.localised).count(),
                false_verdicts: rs.iter().filter(|r| false_claim(r)).count(),
                none_above_floor: rs.iter().filter(|r| r.none_above_floor).count(),
                mean_seconds: mean(&|r| r.seconds),
                verdicts: counts.iter().map(|(v, c)| format!("{v}×{c}")).collect::<Vec<_>>().join(", "),
                cases: rs.len(),
                profile,
                effect,
                form,
                level,
            }
        })
        .collect()
}

/// Top-1 accuracy of one library effect (or pair) on one profile, over tuning and
/// held-out forms separately.
#[derive(Clone, Debug, Serialize)]
pub struct EffectSummary {
    /// Effect name (`a+b` for a pair).
    pub effect: String,
    /// Cases with a tuning form.
    pub tuning_cases: usize,
    /// Fraction correct over them (1); `None` without cases.
    pub tuning_accuracy: Option<f64>,
    /// Cases with a held-out form.
    pub held_out_cases: usize,
    /// Fraction correct over them (1); `None` without cases.
    pub held_out_accuracy: Option<f64>,
    /// Cases (either kind of form) whose base gap is above the verdict's floor
    /// (`gap_ratio` > 1): those the rules can name an effect in; below it `none` is the
    /// answer whatever the truth, so a miss there is the data's limit, not the method's.
    pub above_floor_cases: usize,
    /// Fraction correct over them (1); `None` without cases.
    pub above_floor_accuracy: Option<f64>,
}

/// The summary of one profile.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Measurement profile name.
    pub profile: String,
    /// Clean cases.
    pub clean_cases: usize,
    /// Fraction of clean cases with verdict `none` (1); `None` without cases.
    pub clean_none_rate: Option<f64>,
    /// Cases with an effect outside the library.
    pub outside_cases: usize,
    /// Fraction of them with no library claim (1); `None` without cases.
    pub outside_no_claim_rate: Option<f64>,
    /// Library effects and pairs, in order of appearance.
    pub library: Vec<EffectSummary>,
    /// Library cases.
    pub library_cases: usize,
    /// Mean held-out shrink of the verdict over the library cases (1); `None` without.
    pub mean_shrink: Option<f64>,
    /// Cases of any kind whose verdict is `none` above 2× the floor.
    pub none_above_floor: usize,
}

/// One [`Summary`] per profile of `results`, in order of appearance.
pub fn summaries(results: &[CaseResult]) -> Vec<Summary> {
    let rate = |rs: &[&CaseResult]| (!rs.is_empty()).then(|| rs.iter().filter(|r| r.correct).count() as f64 / rs.len() as f64);
    let mut profiles: Vec<String> = Vec::new();
    for r in results {
        if !profiles.contains(&r.profile) {
            profiles.push(r.profile.clone());
        }
    }
    profiles
        .into_iter()
        .map(|profile| {
            let of: Vec<&CaseResult> = results.iter().filter(|r| r.profile == profile).collect();
            let clean: Vec<&CaseResult> = of.iter().copied().filter(|r| r.effect == "clean").collect();
            let outside: Vec<&CaseResult> = of.iter().copied().filter(|r| r.effect != "clean" && !r.in_library).collect();
            let lib: Vec<&CaseResult> = of.iter().copied().filter(|r| r.in_library).collect();
            let mut names: Vec<String> = Vec::new();
            for r in &lib {
                if !names.contains(&r.effect) {
                    names.push(r.effect.clone());
                }
            }
            let library = names
                .into_iter()
                .map(|effect| {
                    let tuning: Vec<&CaseResult> = lib.iter().copied().filter(|r| r.effect == effect && !r.held_out).collect();
                    let held: Vec<&CaseResult> = lib.iter().copied().filter(|r| r.effect == effect && r.held_out).collect();
                    let above: Vec<&CaseResult> = lib.iter().copied().filter(|r| r.effect == effect && r.gap_ratio > 1.0).collect();
                    EffectSummary {
                        above_floor_cases: above.len(),
                        above_floor_accuracy: rate(&above),
                        tuning_cases: tuning.len(),
                        tuning_accuracy: rate(&tuning),
                        held_out_cases: held.len(),
                        held_out_accuracy: rate(&held),
                        effect,
                    }
                })
                .collect();
            Summary {
                clean_cases: clean.len(),
                clean_none_rate: rate(&clean),
                outside_cases: outside.len(),
                outside_no_claim_rate: rate(&outside),
                library,
                library_cases: lib.len(),
                mean_shrink: (!lib.is_empty()).then(|| lib.iter().map(|r| r.shrink).sum::<f64>() / lib.len() as f64),
                none_above_floor: of.iter().filter(|r| r.none_above_floor).count(),
                profile,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_rig_and_the_library_agree_on_which_effects_are_in_it() {
        for e in RigEffect::ALL {
            assert_eq!(e.in_library(), in_library(e), "{}", e.name());
        }
    }

    use super::*;
    use qualityrail_campaign::rig::ScenarioSpec;

    /// The oracle's force is the data's force less exactly the noise: on `harsh` the
    /// difference has the profile's force-noise RMS and the same time grid.
    #[test]
    fn oracle_is_the_recorded_force_without_noise() {
        let config = RigConfig {
            repeats: 1,
            effects: {
                let mut fx = Effects::default();
                fx.set(Effect::Judder, 1.0);
                fx
            },
            ..Profile::harsh().apply(RigConfig::default())
        };
        let spec = [ScenarioSpec::new(25_500.0, 8.4, 0.0, false)];
        let truth = Params::default_tyre();
        let data = simulate(&truth, &config, &spec).unwrap();
        let oracle = simulate(&truth, &oracle_config(&config), &spec).unwrap();
        let (a, b) = (&data.runs[0], &oracle.runs[0]);
        assert_eq!(a.time_s, b.time_s);
        let d: Vec<f64> = a.force_n.iter().zip(&b.force_n).map(|(x, y)| x - y).collect();
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        let want = (30.0f64.powi(2) + (0.01 * 25_500.0f64).powi(2)).sqrt();
        assert!((rms / want - 1.0).abs() < 0.1, "{rms} vs {want}");
    }
}
