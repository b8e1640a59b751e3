//! The whole diagnosis: base fit on the calibration scenarios, noise floor, WHERE, every
//! candidate fitted on calibration and scored on held-out scenarios, the verdict.
//!
//! Every held-out score (base, refit, candidates, pairs, aligned channels) takes the
//! model's force as the force channel records it: with the channel's response against the
//! slip's ([`recorder`]) when one was fitted with the base model on the calibration runs
//! (`force_filter_hz` in the JSON), unfiltered otherwise. Where the repeats of a scenario
//! disagree beyond the noise ([`RepeatScatter`]: a run-to-run friction level, a load
//! channel that wanders), every held-out score also takes each run at its repeats' level:
//! the model force scaled by the run's force-scale deviation at lock from the mean of its
//! held-out repeats ([`crate::noise::repeat_scale_deviations`], against the scored model's
//! own force), so that the gap holds what the laws and a tyre effect can carry and not the
//! run-to-run level no model predicts; the mean level stays (the repeat allowance below
//! carries its share of the spread). The calibration fits, WHERE and the report's per-phase
//! RMS use the runs as they are.
//!
//! Shrinks count a candidate's random-oscillation allowance as removed (judder: what an
//! exact model of a random oscillation of its mean power would leave,
//! [`crate::metric::random_allowance_sq`]; 0 for the other effects), and so do the rules
//! that rest on a shrink (significance's [`MIN_SHRINK`], [`explains`], the pair's gain, the
//! best pair's choice); the t statistics, the base gap's `none` test and the floors use the
//! gaps as they are.
//!
//! Verdict rules (t = one-sided paired t statistic over held-out braking units):
//! - `none` when the base model's held-out gap is within the floor, and only then: the
//!   units' gap² does not exceed ([`NONE_RATIO`] × floor)² with t ≥ [`T_SIGNIFICANT`],
//!   and the gap is at most [`MAX_NONE_RATIO`] × floor (a gap above that is never
//!   `none`, however few units there are); the floor is the noise floor combined with the
//!   model-form allowance [`FORM_ALLOWANCE`] and, where the repeats of a scenario disagree
//!   beyond the noise, the repeat allowance ([`RepeatScatter`]: the floor's part of a
//!   constant force-scale error per run of the spread's RMS over √n, n the locking
//!   held-out runs of its scenario and direction, what taking each run at its repeats'
//!   level leaves; in this test and `gap_ratio`
//!   only, the candidates' rules below use the noise floor with the model-form allowance),
//!   and a gap within it that is above the noise floor alone still gets the library
//!   effect that explains it ([`explains`]), since the allowances are for deviations no
//!   effect explains (a
//!   gap whose units do not exceed the noise floor itself with t ≥ [`T_SIGNIFICANT`] is
//!   `none` whatever a candidate does);
//!   `gap_ratio` = gap / that floor is reported;
//! - a candidate is significant when its improvement has t ≥ [`T_SIGNIFICANT`] both over
//!   the base and over the base refitted without an effect (the same joint time-domain
//!   fit of the laws, [`candidates::refit_base`]), and its shrink is at least [`MIN_SHRINK`];
//!   for a base gap above [`MAX_NONE_RATIO`] × floor and a shrink of at least
//!   [`EXPLAINED_SHRINK`] the paired t of the units' log gap² may stand for the first
//!   ([`significant`]);
//! - the verdict is the significant candidate with the largest shrink if it explains the
//!   gap ([`explains`]: its shrink is at least [`EXPLAINED_SHRINK`], or, a tyre effect,
//!   it takes a held-out gap above the candidates' floor, the noise floor with the
//!   model-form allowance, to at most that floor), otherwise
//!   `unexplained`;
//! - two effects: each candidate after the best whose improvement has t ≥
//!   [`T_PAIR_SCREEN`] over the base and the refit (up to [`PAIR_CANDIDATES`]) is fitted
//!   together with the best one; the best pair is named (both, ranked by their single
//!   shrinks) when it beats the best one alone with t ≥ [`T_SIGNIFICANT`], gains at
//!   least [`PAIR_GAIN`] in shrink, and shrinks by at least [`EXPLAINED_SHRINK`] (so two
//!   effects that each explain part of the gap are named even where neither alone would
//!   reach it); a pair with the channel delay is the recording's delay and a tyre
//!   effect: the channels are aligned by the delay, the tyre effect is fitted on the
//!   aligned runs ([`aligned_fit`]), and the verdict is the tyre effect, named first;
//! - the delay before the lag: a short relaxation lag (τ = σ/V of a few ms) also fits a
//!   skew of the channels, and part of the model-form deviation besides, so it can
//!   explain more of a skewed clean campaign's gap than the delay itself. When the
//!   channel delay is significant and alone takes the gap within the candidates' floor
//!   (the `none` test on the aligned channels, without the repeat allowance), the lag is
//!   named only if, fitted on the aligned channels, it beats the delay alone with t ≥ [`T_SIGNIFICANT`] and removes at least
//!   [`EXPLAINED_SHRINK`] of the aligned gap's excess over the noise floor
//!   ([`explains_aligned`]); otherwise the verdict is `channel_delay`. Only a lag fitted
//!   short enough to stand for a skew gives way so ([`MAX_SKEW_LAG_M`]). As the second effect
//!   of a pair the lag gives way to the delay in the same way ([`delay_for_second_lag`]).
//!   The other effects do not mimic a delay and keep the pair rule above;
//! - another significant candidate is indistinguishable from the verdict when the
//!   verdict's advantage over it has t < [`T_DISTINCT`] and its own shrink is at least
//!   [`EXPLAINED_SHRINK`].

use std::collections::{BTreeMap, HashMap};
use std::sync::OnceLock;

use rayon::prelude::*;

use qualityrail_campaign::scenario::{self, Scenario};
use qualityrail_campaign::{Campaign, Run};
use qualityrail_fit::noise::BORROWED_NOTE_WORDS;
use qualityrail_fit::pipeline::NO_ESTIMATE_NOTE_WORDS;
use qualityrail_fit::{fit_campaign, Condition, FitOptions};
use qualityrail_model::{Model, Params, COEFFICIENTS};
use serde::Serialize;

use crate::candidates::{self, Candidate};
use crate::joint;
use crate::locate::{locate, residual_map, Bin, Where};
use crate::metric::{noise_floor, noise_floor_cells, noise_sigma, paired_t, pool, pooled_gap_sq, random_allowance_sq, units, Cell, Unit};
use crate::noise::{NoiseModel, RepeatScatter, RunWeights};
use crate::rate;
use crate::recorder;
use crate::series::{predict, Prediction};

/// The base gap counts as within the floor unless its units exceed this multiple of the
/// floor significantly (1): room for a model-form deviation of a few tenths of a percent
/// and for the floor's own estimate.
pub const NONE_RATIO: f64 = 1.1;
/// A base gap above this multiple of the floor is never `none` (1).
pub const MAX_NONE_RATIO: f64 = 2.0;
/// The model-form allowance of the verdict's floor (1, of the held-out peak force, in the
/// gap metric): a deviation of the curve's shape this small is not an effect worth
/// naming. It adds in quadrature to the noise floor for `none` and for `gap_ratio`;
/// shrinks are computed against the noise floor alone.
pub const FORM_ALLOWANCE: f64 = 0.003;
/// t statistic of a significant improvement (1).
pub const T_SIGNIFICANT: f64 = 3.0;
/// t statistic below which two candidates are indistinguishable (1).
pub const T_DISTINCT: f64 = 2.0;
/// Smallest shrink of a significant candidate (1).
pub const MIN_SHRINK: f64 = 0.2;
/// Smallest shrink of an explaining candidate (1).
pub const EXPLAINED_SHRINK: f64 = 0.5;
/// Candidates after the best one that are tried as its second effect (1).
pub const PAIR_CANDIDATES: usize = 4;
/// t statistic (over the base and over the refit) of a candidate's own gain for it to be
/// tried as a second effect (1): below [`T_SIGNIFICANT`], since the first effect's gap
/// hides the second's; the pair itself must still beat the first with t ≥ [`T_SIGNIFICANT`].
pub const T_PAIR_SCREEN: f64 = 2.0;
/// Least gain in shrink of two effects over the best one alone for both to be named (1).
pub const PAIR_GAIN: f64 = 0.05;

/// What the diagnosis is asked to do.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Held-out scenarios; `None` = chosen by [`default_holdout`].
    pub holdout: Option<Vec<String>>,
    /// The base parameters; `None` = fitted on the calibration scenarios.
    pub params: Option<Params>,
    /// Template of the base fit (reference, validity, dynamics).
    pub template: Option<Params>,
    /// Candidates to try; empty = all.
    pub candidates: Vec<Candidate>,
    /// Every sample as recorded: no block means for a campaign recorded at
    /// [`rate::AVERAGED_FROM_HZ`] or faster ([`rate::analysis_block`]).
    pub full_rate: bool,
}

/// One candidate's result.
#[derive(Clone, Debug, Serialize)]
pub struct CandidateResult {
    /// The effect's name.
    pub effect: Candidate,
    /// Held-out gap with the effect (1, relative to the held-out peak force).
    pub gap_after: f64,
    /// Held-out gap with the effect (N).
    pub gap_after_n: f64,
    /// Held-out RMSE with the effect (N), the plain time-domain error.
    pub rmse_after_n: f64,
    /// 1 − excess_after / excess_before, excess = √(gap² − floor²) (1); the gap after
    /// less the random-oscillation allowance (`random_allowance`).
    pub shrink: f64,
    /// The random-oscillation allowance (1, relative to the held-out peak force, as the
    /// square root of its part of the gap²): what an exact model of a narrow-band random
    /// oscillation of the fitted mean power would still leave in the high band
    /// ([`crate::metric::random_allowance_sq`]); 0 without a model oscillation.
    pub random_allowance: f64,
    /// The fitted effect parameters (coefficient name → value).
    pub params: BTreeMap<String, f64>,
    /// Candidates the data cannot tell apart from this one (for the verdict).
    pub indistinguishable_from: Vec<Candidate>,
    /// The test that would separate them, per indistinguishable candidate.
    pub separating_tests: BTreeMap<String, String>,
    /// Paired t statistic of the improvement over the base (1).
    pub t_statistic: f64,
    /// Paired t statistic of the improvement over the base refitted without an effect
    /// (the same time-domain fit of the laws): the part of the gain the effect itself
    /// brings (1).
    pub t_over_refit: f64,
    /// Paired t statistics of the improvement in the units' log gap² over the base and over
    /// the refit (1): every unit's relative improvement weighed alike.
    pub t_log_ratio: [f64; 2],
    /// Whether the improvement is significant.
    pub significant: bool,
    /// Why it was not tested, if so.
    pub note: Option<String>,
    /// The full fitted parameter set (for --augmented), not in the JSON.
    #[serde(skip)]
    pub fitted: Option<Params>,
    /// Held-out units' gap² (N²), not in the JSON.
    #[serde(skip)]
    pub units_sq: Vec<f64>,
}

/// Two effects fitted together.
#[derive(Clone, Debug, Serialize)]
pub struct PairResult {
    /// The two effects, the better single one first; with `channel_delay` (the
    /// recording's, aligned before the other is fitted) the tyre's effect first.
    pub effects: [Candidate; 2],
    /// Held-out gap with both (1, relative to the held-out peak force).
    pub gap_after: f64,
    /// Held-out gap with both (N).
    pub gap_after_n: f64,
    /// Held-out RMSE with both (N).
    pub rmse_after_n: f64,
    /// Held-out shrink of both together (1).
    pub shrink: f64,
    /// The random-oscillation allowance of both together (1, as
    /// [`CandidateResult::random_allowance`]).
    pub random_allowance: f64,
    /// Paired t statistic of both together over the first alone (1).
    pub t_over_first: f64,
    /// The fitted effect parameters of both (coefficient name → value).
    pub params: BTreeMap<String, f64>,
    /// The full fitted parameter set, not in the JSON.
    #[serde(skip)]
    pub fitted: Option<Params>,
    /// Per held-out unit gap² with both (N²), for the paired t; not in the JSON.
    #[serde(skip)]
    pub units_sq: Vec<f64>,
}

/// The diagnosis (pinned fields first).
#[derive(Clone, Debug, Serialize)]
pub struct Diagnosis {
    /// An effect's name, `none` or `unexplained`.
    pub verdict: String,
    /// WHERE the gap lies.
    #[serde(rename = "where")]
    pub where_: Where,
    /// Held-out gap of the base model (1, relative to the held-out peak force).
    pub gap_before: f64,
    /// Held-out gap with the verdict's effect (1), or with both effects when two are
    /// named; = gap_before for none/unexplained.
    pub gap_after: f64,
    /// Noise floor of the gap (1).
    pub noise_floor: f64,
    /// The base gap over the verdict's floor, the noise floor with the model-form
    /// allowance [`FORM_ALLOWANCE`] and the repeat allowance (1): `none` needs it near 1,
    /// never above [`MAX_NONE_RATIO`].
    pub gap_ratio: f64,
    /// Shrink of the verdict's effect (1), of both when two are named; 0 for
    /// none/unexplained.
    pub shrink: f64,
    /// The effects named, ranked: empty for none/unexplained, the verdict's alone, or
    /// the verdict's and a second one ([`PairResult`]).
    pub effects: Vec<String>,
    /// The best pair tried (the verdict's effect with a second one), if any was.
    pub pair: Option<PairResult>,
    /// Held-out scenarios.
    pub holdout: Vec<String>,
    /// Held-out gap (1) of the base laws refitted in the time domain without any effect:
    /// how much of a candidate's shrink refitting alone would give.
    pub gap_refit_base: f64,
    /// Candidates, best first.
    pub candidates: Vec<CandidateResult>,
    /// Gap of the base model (N).
    pub gap_before_n: f64,
    /// Gap with the verdict's effect (N).
    pub gap_after_n: f64,
    /// Noise floor (N).
    pub noise_floor_n: f64,
    /// Held-out RMSE of the base model (N).
    pub rmse_before_n: f64,
    /// Held-out RMSE with the verdict's effect (N).
    pub rmse_after_n: f64,
    /// Force noise σ from the runs' free rolling (N): the median over the runs.
    pub noise_sigma_n: f64,
    /// Spread of the per-run σ (N): smallest and largest.
    pub noise_sigma_range_n: [f64; 2],
    /// Slip noise σ_s from the runs' free rolling (1): the median over the runs.
    pub slip_noise_sigma: f64,
    /// The force noise's part proportional to the force (1; [`NoiseModel::force_rel`]):
    /// σ_F,i² = σ_F² + (r·Fᵢ)², from the held locks against free rolling; 0 where the
    /// force noise does not grow with the force.
    pub force_noise_rel: f64,
    /// RMS of the runs' force scale spread between repeats beyond the force noise's (1,
    /// relative to the force; [`crate::noise::RepeatScatter`]): 0 when the repeats agree
    /// to within the noise.
    pub repeat_scatter_rel: f64,
    /// The repeat allowance that spread gives the verdict's floor (1, of the peak force;
    /// 0 without a spread): with a spread every held-out score takes each run at its
    /// repeats' level, and this is what is left, the mean level's share (σ/√n for n locking
    /// held-out runs of a scenario and direction); in quadrature with the noise floor and the model-form allowance
    /// for `none` and `gap_ratio`, not in the shrinks.
    pub repeat_allowance: f64,
    /// That spread over what the force noise gives (1): about 1 when the repeats agree.
    pub repeat_scatter_ratio: f64,
    /// The natural frequency (Hz; a Butterworth's cut-off) of the force channel's response
    /// against the slip's ([`crate::recorder`]: a second-order low-pass on the force alone,
    /// without its delay, fitted with the base model on the calibration runs) that every
    /// held-out score filters the model's fast transients with; `None` when no response
    /// lowers the calibration cost by [`recorder::MIN_COST_GAIN`] and by
    /// [`recorder::MIN_EXCESS_SHARE`] of its excess over the noise (unfiltered). WHERE's
    /// residual map, the report's per-phase RMS and `qualityrail eval` use the unfiltered
    /// model.
    pub force_filter_hz: Option<f64>,
    /// The damping ratio of that response (1): 1/√2 for a Butterworth, below it a
    /// resonance (a force transducer's ringing); `None` unfiltered.
    pub force_filter_damping: Option<f64>,
    /// Largest |slip offset| ε (rolling-radius error) found in a run's free rolling (1);
    /// undone before the fit and the scoring where it is at least
    /// `qualityrail_fit::noise::NEGLIGIBLE_SLIP_OFFSET`.
    pub slip_offset_max: f64,
    /// The 99.5 % quantile of |F| on the held-out scenarios, the "peak force" that
    /// normalises the relative gaps (N).
    pub peak_force_n: f64,
    /// t statistic of the base gap exceeding the floor (1).
    pub gap_t_statistic: f64,
    /// Calibration scenarios.
    pub calibration: Vec<String>,
    /// Held-out braking units scored.
    pub holdout_units: usize,
    /// Residual map of the base model (all scenarios).
    pub residual_map: Vec<Bin>,
    /// Remarks.
    pub notes: Vec<String>,
    /// The base parameters, not in the JSON.
    #[serde(skip)]
    pub base: Option<Params>,
    /// The metric's weights of every run (by name), not in the JSON: per sample of the
    /// runs at the analysis rate, `rate::with_block(campaign, analysis_block)`.
    #[serde(skip)]
    pub weights: HashMap<String, RunWeights>,
    /// Block length (samples) of the analysis rate ([`rate`]): every run was diagnosed on the
    /// means of blocks of this many samples (1 = every sample as recorded), and the gaps,
    /// RMSE and noise σ above are those of the block means.
    pub analysis_block: usize,
    /// The held-out runs as they were scored, not in the JSON: at the analysis rate, each
    /// run's slip offset undone and its free-rolling slip pinned to 0 where the noise was
    /// measured ([`NoiseModel::corrected`]).
    #[serde(skip)]
    pub held_runs: Vec<Run>,
    /// How the held-out scores made their predictions (the force channel's response, the
    /// repeats' levels), not in the JSON; [`Diagnosis::predictions`] makes them so.
    #[serde(skip)]
    recording: Recording,
}

impl Diagnosis {
    /// The predictions of `model` for `runs` (of [`Diagnosis::held_runs`], or those aligned
    /// by a channel delay) as the held-out scores made them: the force through the force
    /// channel's response in the fast transients where one was taken, each run at its
    /// repeats' level where they disagree. Data less their smooth force is the residual
    /// the gaps were measured on (before the whitening).
    pub fn predictions(&self, model: &Model, runs: &[&Run]) -> Vec<Prediction> {
        scored_predictions(model, runs, self.recording, &self.weights)
    }

    /// The channel delay (s) the verdict aligned the channels by: the named pair's with
    /// `channel_delay`, or the `channel_delay` verdict's; `None` otherwise.
    pub fn verdict_delay_s(&self) -> Option<f64> {
        let key = "channel_delay.delay_s";
        if !self.effects.iter().any(|e| e == Candidate::ChannelDelay.name()) {
            return None;
        }
        match &self.pair {
            Some(p) if self.effects.len() == 2 => p.params.get(key).copied(),
            _ => self.candidates.iter().find(|c| c.effect == Candidate::ChannelDelay).and_then(|c| c.params.get(key).copied()),
        }
    }

    /// The held-out runs as the verdict's model was scored on them: [`Diagnosis::held_runs`]
    /// with the channels aligned by the verdict's channel delay where it names one
    /// ([`Diagnosis::verdict_delay_s`]).
    pub fn held_runs_after(&self) -> Vec<Run> {
        match self.verdict_delay_s() {
            Some(delay) => self.held_runs.iter().map(|r| candidates::shifted(r, delay)).collect(),
            None => self.held_runs.clone(),
        }
    }

    /// The parameter set with the verdict's effect, or both effects when two are named
    /// (the base set for none/unexplained).
    pub fn augmented(&self) -> Option<&Params> {
        if self.effects.len() == 2 {
            if let Some(p) = self.pair.as_ref().and_then(|p| p.fitted.as_ref()) {
                return Some(p);
            }
        }
        self.candidates
            .iter()
            .find(|c| c.effect.name() == self.verdict)
            .and_then(|c| c.fitted.as_ref())
            .or(self.base.as_ref())
    }

    /// The verdict in words: `none`, `unexplained`, an effect's name, or two names joined
    /// by ` + ` (ranked) when two effects are named.
    pub fn verdict_words(&self) -> String {
        if self.effects.len() == 2 {
            self.effects.join(" + ")
        } else {
            self.verdict.clone()
        }
    }

    /// The metric's weights of `run` (unit gains and the median σ for a run the
    /// diagnosis did not see). `run` is one of the runs the diagnosis worked on, at its
    /// analysis rate (`rate::with_block(campaign, self.analysis_block)`); a run of another
    /// length is a caller's mistake (debug builds stop on it).
    pub fn weights_of(&self, run: &Run) -> RunWeights {
        let w = self.weights.get(&run.name).cloned().unwrap_or_else(|| RunWeights::white(self.noise_sigma_n, run.len()));
        debug_assert_eq!(w.gain.len(), run.len(), "weights of '{}' are of another sample rate (analysis block {})", run.name, self.analysis_block);
        w
    }
}

/// The default hold-out: the validation tests (`val_…`) and, per rail condition, the
/// scenario nearest the median load and speed of that condition's matrix.
pub fn default_holdout(scenarios: &[Scenario]) -> Vec<String> {
    let mut out = qualityrail_fit::default_holdout(scenarios);
    for condition in Condition::BOTH {
        let members: Vec<&Scenario> = scenarios
            .iter()
            .filter(|s| !s.is_validation() && Condition::of_wetness(s.wetness) == Some(condition))
            .collect();
        if members.len() < 4 {
            continue;
        }
        let med = |f: fn(&Scenario) -> f64| {
            let mut v: Vec<f64> = members.iter().map(|s| f(s)).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (l, v) = (med(|s| s.load_n), med(|s| s.speed_mps));
        let best = members
            .iter()
            .min_by(|a, b| {
                let d = |s: &Scenario| ((s.load_n - l) / l).powi(2) + ((s.speed_mps - v) / v).powi(2);
                d(a).total_cmp(&d(b))
            })
            .expect("members");
        out.push(best.name.clone());
    }
    out
}

struct Scored {
    units_sq: Vec<f64>,
    gap_n: f64,
    rmse_n: f64,
    /// The random-oscillation allowance in the gap² (N², [`random_allowance_sq`]): 0
    /// without a model oscillation.
    random_sq: f64,
}

impl Scored {
    /// The gap (N) less the random-oscillation allowance: what the shrink counts.
    fn gap_less_random_n(&self) -> f64 {
        (self.gap_n * self.gap_n - self.random_sq).max(0.0).sqrt()
    }
}

/// How every held-out score compares a model's force with the recorded one: the force
/// channel's response, and whether each run's force level is taken relative to its
/// repeats'.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Recording {
    /// The force channel's response ([`recorder::recorded`]), `None` unfiltered.
    response: Option<recorder::Response>,
    /// Whether each run's model force is scaled by its force-scale deviation from its
    /// repeats' mean ([`crate::noise::repeat_scale_deviations`]): where the repeats
    /// disagree beyond the noise ([`RepeatScatter`]), so that the held-out gap holds what
    /// a tyre effect could carry, not the run-to-run level.
    repeat_levels: bool,
}

/// The note on the force channel's `response` ([`recorder::fit_response`]).
fn response_note(response: recorder::Response) -> String {
    let what = if response.damping < std::f64::consts::FRAC_1_SQRT_2 {
        format!(
            "ringing against the slip: its fast transients (lock-up, release) are fitted best behind a resonance at {:.0} Hz with damping ratio {:.2}, without its delay (a force transducer's or hub dynamometer's mechanical mode)",
            response.hz, response.damping
        )
    } else {
        format!(
            "smoothed against the slip: its fast transients (lock-up, release) are fitted best behind a low-pass at {:.0} Hz without its delay (an anti-alias or amplifier filter on the force alone, or an averaging recorder)",
            response.hz
        )
    };
    format!(
        "the force channel is {what}, which lowers the calibration runs' whitened cost by at least {:.0} % and removes at least {:.0} % of its excess over the noise; every held-out score gives the model's transients through it",
        100.0 * recorder::MIN_COST_GAIN,
        100.0 * recorder::MIN_EXCESS_SHARE
    )
}

/// The predictions of `model` for `runs` as every held-out score makes them: the smooth
/// force through the force channel's response in the fast transients (`rec.response`)
/// and, where `rec.repeat_levels`, each run taken at its repeats' level.
fn scored_predictions(model: &Model, runs: &[&Run], rec: Recording, weights: &HashMap<String, RunWeights>) -> Vec<Prediction> {
    let mut preds: Vec<Prediction> = runs
        .par_iter()
        .map(|run| {
            let mut pred = predict(model, run);
            pred.smooth_n = recorder::recorded(std::mem::take(&mut pred.smooth_n), rec.response, run, weights.get(&run.name));
            pred
        })
        .collect();
    if rec.repeat_levels {
        let smooth: Vec<&[f64]> = preds.iter().map(|p| p.smooth_n.as_slice()).collect();
        let deviations = crate::noise::repeat_scale_deviations(runs, &smooth, weights);
        for (pred, e) in preds.iter_mut().zip(deviations) {
            pred.smooth_n.iter_mut().chain(pred.oscillation_n.iter_mut()).for_each(|m| *m *= 1.0 + e);
        }
    }
    preds
}

/// The held-out score of `model` on `runs`, the random-oscillation allowance against the
/// noise's spread per cell `noise_cells` ([`noise_floor_cells`]); its force as the
/// channel records it and, where `rec` says so, at each run's level among its repeats
/// ([`Recording`]).
fn score(model: &Model, runs: &[&Run], rec: Recording, weights: &HashMap<String, RunWeights>, noise_cells: &BTreeMap<Cell, f64>) -> Scored {
    let mut all: Vec<Unit> = Vec::new();
    let (mut sq, mut n) = (0.0, 0usize);
    let preds = scored_predictions(model, runs, rec, weights);
    for (run, pred) in runs.iter().zip(&preds) {
        for (f, m) in run.force_n.iter().zip(&pred.smooth_n) {
            sq += (f - m) * (f - m);
            n += 1;
        }
        all.extend(units(run, pred, &weights[&run.name]));
    }
    let all = pool(all);
    Scored {
        units_sq: all.iter().map(|u| u.gap_sq()).collect(),
        gap_n: pooled_gap_sq(&all).sqrt(),
        rmse_n: (sq / n.max(1) as f64).sqrt(),
        random_sq: random_allowance_sq(&all, noise_cells),
    }
}

fn excess(gap: f64, floor: f64) -> f64 {
    (gap * gap - floor * floor).max(0.0).sqrt()
}

/// Shrink (1) from a held-out gap `from_n` to `to_n` (N): the part of `from_n`'s excess over
/// the noise floor `floor_n` (N) removed; 0 when `from_n` has none.
fn shrink_between(from_n: f64, to_n: f64, floor_n: f64) -> f64 {
    let ex = excess(from_n, floor_n);
    if ex > 0.0 {
        1.0 - excess(to_n, floor_n) / ex
    } else {
        0.0
    }
}

/// Whether the held-out units' gap² `to_sq` (N², pooled gap `to_n`) explain what `from_sq`
/// (pooled `from_n`) leave: better with t ≥ [`T_SIGNIFICANT`] and at least
/// [`EXPLAINED_SHRINK`] of `from_n`'s excess over the noise floor `floor_n` (N) removed.
fn explains_more(from_sq: &[f64], from_n: f64, to_sq: &[f64], to_n: f64, floor_n: f64) -> bool {
    paired_t(from_sq, to_sq) >= T_SIGNIFICANT && shrink_between(from_n, to_n, floor_n) >= EXPLAINED_SHRINK
}

/// The verdict's floor (N): the noise floor `floor_n` (N) with the repeat allowance
/// `repeat_n` (N, 0 where the repeats agree) and the model-form allowance of
/// the held-out peak force `peak` (N).
fn verdict_floor(floor_n: f64, repeat_n: f64, peak: f64) -> f64 {
    floor_n.hypot(repeat_n).hypot(FORM_ALLOWANCE * peak)
}

/// What every candidate is scored against: the calibration and held-out runs, the
/// metric's weights, the base model's held-out score, the refitted base and the floor.
struct Scoring<'a> {
    refit: &'a Params,
    calib: &'a [&'a Run],
    held: &'a [&'a Run],
    weights: &'a HashMap<String, RunWeights>,
    /// Median force noise (N), for the judder fit.
    sigma: f64,
    /// The held-out peak force (N) that normalises the relative gaps.
    peak: f64,
    /// How every held-out score is made ([`Baseline::recording`]).
    recording: Recording,
    /// The noise floor (N).
    floor_n: f64,
    /// The noise's spread per cell of the held-out runs (N⁴, [`noise_floor_cells`]).
    noise_cells: &'a BTreeMap<Cell, f64>,
    /// The base model's held-out score.
    before: &'a Scored,
    /// The refitted base's held-out units' gap² (N²).
    refit_units: &'a [f64],
    /// The runs aligned for the channel delay and the laws refitted on them, made by
    /// the first [`aligned_fit`] and reused by the next ones (for the same delay).
    aligned: &'a OnceLock<Aligned>,
}

/// The calibration and held-out runs aligned for a channel delay ([`candidates::shifted`])
/// and the base laws refitted on the aligned calibration runs.
struct Aligned {
    /// The delay (s), as its bit pattern.
    delay_bits: u64,
    calib: Vec<Run>,
    held: Vec<Run>,
    relaws: Params,
}

impl Aligned {
    fn new(delay: f64, s: &Scoring) -> Aligned {
        let calib: Vec<Run> = s.calib.iter().map(|r| candidates::shifted(r, delay)).collect();
        let relaws = candidates::refit_base(s.refit, &calib.iter().collect::<Vec<_>>(), s.weights);
        let held = s.held.iter().map(|r| candidates::shifted(r, delay)).collect();
        Aligned { delay_bits: delay.to_bits(), calib, held, relaws }
    }
}

impl Scoring<'_> {
    /// The candidates' floor (N): the noise floor with the model-form allowance, as
    /// [`Baseline::effect_floor_n`].
    fn effect_floor_n(&self) -> f64 {
        verdict_floor(self.floor_n, 0.0, self.peak)
    }

    /// Shrink (1) of a held-out score against the base's: the part of the excess over
    /// the noise floor removed, the random-oscillation allowance counted as removed (an
    /// exact model of a random oscillation leaves it).
    fn shrink(&self, after: &Scored) -> f64 {
        shrink_between(self.before.gap_n, after.gap_less_random_n(), self.floor_n)
    }

    /// The held-out score of `model` on the held-out runs.
    fn score(&self, model: &Model) -> Scored {
        score(model, self.held, self.recording, self.weights, self.noise_cells)
    }
}

/// The values of the coefficients `names` in `p` (name → value).
fn coefficient_values<'a>(names: impl Iterator<Item = &'a &'static str>, p: &Params) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    for name in names {
        if let Some(coef) = COEFFICIENTS.iter().find(|x| x.name == *name) {
            out.insert(name.to_string(), (coef.get)(p));
        }
    }
    out
}

/// Fits candidate `c` on the calibration runs, starting from the refitted base, and
/// scores it on the held-out runs; a candidate that cannot be tested or fitted keeps the
/// base's figures with a note.
fn evaluate_candidate(c: Candidate, s: &Scoring) -> CandidateResult {
    let mut result = unscored(c, s);
    let with_note = |mut r: CandidateResult, why: String| {
        r.note = Some(why);
        r
    };
    if let Err(why) = candidates::testable(c, s.calib) {
        return with_note(result, why);
    }
    // Every candidate starts from the refitted base, so its gain over the refit is the
    // effect's own (judder keeps those laws and adds the oscillation).
    let fitted = match candidates::fit(c, s.refit, s.calib, s.sigma, s.weights) {
        Ok(p) => p,
        Err(why) => return with_note(result, why),
    };
    let Ok(model) = Model::new(fitted.clone()) else {
        return with_note(result, "the fitted parameter set is invalid".into());
    };
    let (after, fitted) = if c == Candidate::ChannelDelay {
        // The recording's delay: the channels aligned, the laws refitted on the aligned
        // calibration runs and scored on the aligned held-out ones.
        let delay = match candidates::fit_delay(s.refit, s.calib, s.weights) {
            Ok(d) => d,
            Err(why) => return with_note(result, why),
        };
        result.params.insert("channel_delay.delay_s".into(), delay);
        match aligned_fit(&[], delay, s) {
            Ok((relaws, scored)) => (scored, relaws),
            Err(why) => return with_note(result, why),
        }
    } else {
        (s.score(&model), fitted)
    };
    // The joint fit keeps the refit where every start's fit ends above it
    // (`joint::fit_weighted`), or returns it where a fit that starts at the effect off
    // takes no step.
    let kept_refit = c != Candidate::Judder && c != Candidate::ChannelDelay && fitted == *s.refit;
    let mut result = scored_candidate(result, after, fitted, s);
    if kept_refit {
        result.note = Some("its fit found no values of its parameters that fit the calibration runs better than the refitted base's, which it keeps (the effect off, unless the base set carries it)".into());
    }
    result
}

/// Candidate `c` with the base's figures (no fit yet).
fn unscored(c: Candidate, s: &Scoring) -> CandidateResult {
    let before = s.before;
    CandidateResult {
        effect: c,
        gap_after: before.gap_n / s.peak,
        gap_after_n: before.gap_n,
        rmse_after_n: before.rmse_n,
        shrink: 0.0,
        random_allowance: 0.0,
        params: BTreeMap::new(),
        indistinguishable_from: Vec::new(),
        separating_tests: BTreeMap::new(),
        t_statistic: 0.0,
        t_over_refit: 0.0,
        t_log_ratio: [0.0; 2],
        significant: false,
        note: None,
        fitted: None,
        units_sq: before.units_sq.clone(),
    }
}

/// `result` completed with its fitted set `fitted` and that set's held-out score `after`.
fn scored_candidate(mut result: CandidateResult, after: Scored, fitted: Params, s: &Scoring) -> CandidateResult {
    let (c, before) = (result.effect, s.before);
    result.gap_after = after.gap_n / s.peak;
    result.gap_after_n = after.gap_n;
    result.rmse_after_n = after.rmse_n;
    result.shrink = s.shrink(&after);
    result.random_allowance = after.random_sq.sqrt() / s.peak;
    result.t_statistic = paired_t(&before.units_sq, &after.units_sq);
    result.t_over_refit = paired_t(s.refit_units, &after.units_sq);
    // Units are floored at a hundredth of the noise floor's square: no unit is better than the noise.
    let fl = 0.01 * s.floor_n * s.floor_n;
    result.t_log_ratio = [paired_t(&ln(&before.units_sq, fl), &ln(&after.units_sq, fl)), paired_t(&ln(s.refit_units, fl), &ln(&after.units_sq, fl))];
    result.significant = significant(&result, before.gap_n / s.effect_floor_n());
    result.params.extend(coefficient_values(c.coefficients().iter(), &fitted));
    result.units_sq = after.units_sq;
    result.fitted = Some(fitted);
    result
}

/// The natural logarithms of units' gap² (N²), each taken at least `floor_sq` (N²), so that
/// a unit of (nearly) zero gap does not dominate.
fn ln(units_sq: &[f64], floor_sq: f64) -> Vec<f64> {
    units_sq.iter().map(|v| v.max(floor_sq).max(f64::MIN_POSITIVE).ln()).collect()
}

/// Whether candidate `r`'s improvement is significant ([`T_SIGNIFICANT`] over the base and
/// over the refit, shrink at least [`MIN_SHRINK`]), against a base gap of `gap_ratio` (1)
/// times the candidates' floor (the noise floor with the model-form allowance). Where
/// that gap is far above the floor (more than [`MAX_NONE_RATIO`]) and the candidate
/// removes most of it ([`EXPLAINED_SHRINK`]), a few braking units can carry nearly all of
/// it (a slip lag on slip-prescribed runs: 93 % of a
/// gap 30× the floor removed, t 2.6 on the gap² differences over 61 units); then the paired
/// t of the units' log gap² ([`CandidateResult::t_log_ratio`]), which weighs every unit's
/// relative improvement alike, may stand for it.
fn significant(r: &CandidateResult, gap_ratio: f64) -> bool {
    let on_differences = r.t_statistic >= T_SIGNIFICANT && r.t_over_refit >= T_SIGNIFICANT;
    let on_ratios = gap_ratio > MAX_NONE_RATIO && r.shrink >= EXPLAINED_SHRINK && r.t_log_ratio.iter().all(|&t| t >= T_SIGNIFICANT);
    (on_differences || on_ratios) && r.shrink >= MIN_SHRINK
}

/// Every candidate evaluated ([`evaluate_candidate`]), in the order of `candidates`: in
/// parallel on rayon's pool (the joint fits are independent and deterministic, so the
/// results are those of a serial loop).
fn evaluate_all(candidates: &[Candidate], s: &Scoring) -> Vec<CandidateResult> {
    candidates.par_iter().map(|&c| evaluate_candidate(c, s)).collect()
}

/// The best pair of the verdict's candidate with a second one ([`best_pair`]), fitted
/// and scored.
fn pair_result(results: &[CandidateResult], s: &Scoring) -> Option<PairResult> {
    // The delay the channel-delay candidate fitted (the same for every pair).
    let delay = results
        .iter()
        .find(|r| r.effect == Candidate::ChannelDelay)
        .and_then(|r| r.params.get("channel_delay.delay_s").copied());
    let (effects, fitted, scored) = best_pair(results, &|a, b| {
        if a == Candidate::ChannelDelay || b == Candidate::ChannelDelay {
            let tyre = if a == Candidate::ChannelDelay { b } else { a };
            return aligned_fit(&[tyre], delay?, s).ok();
        }
        // From the effects' fits as the singles stand (`a` is the first: `best_pair`; a
        // single that took a pair's set, `first_from_pair`, passes that set).
        let own = |c: Candidate| results.iter().find(|r| r.effect == c).and_then(|r| r.fitted.as_ref());
        let fitted = candidates::fit_pair(a, b, s.refit, s.calib, s.sigma, s.weights, [own(a), own(b)]).ok()?;
        let model = Model::new(fitted.clone()).ok()?;
        Some((fitted, s.score(&model)))
    })?;
    let first = results.iter().find(|r| r.effect == effects[0]).expect("the pair's first is a candidate");
    let mut params = coefficient_values(effects.iter().flat_map(|c| c.coefficients()), &fitted);
    let mut effects = effects;
    if let (true, Some(delay)) = (effects.contains(&Candidate::ChannelDelay), delay) {
        params.insert("channel_delay.delay_s".into(), delay);
        // The tyre's effect first: the delay is the recording's.
        effects.sort_by_key(|&c| c == Candidate::ChannelDelay);
    }
    Some(PairResult::scored(effects, params, fitted, scored, first, s))
}

/// The pair's first effect with the pair's fitted set, the second effect switched off (its
/// coefficients as in the refit), in place of `first`'s own fit where that costs less on the
/// calibration runs ([`joint::calibration_cost`]). The first's own fit starts from the
/// refit's laws and can end in a local minimum the pair's fit (started from that fit)
/// leaves with the second effect's help; the pair would then
/// be credited with the better minimum's gain and name a second effect that is not there
/// (issue10-like profile, force lag, seed 2: the lag's own fit cost 1.44·10⁹, the pair's set
/// with thermal off 5.11·10⁸, and thermal was named beside the lag). Chosen on the
/// calibration runs only; `None` where the own fit is as good, or for a pair with judder
/// (fitted on top of the other's own fit) or with the channel delay (on aligned runs).
fn first_from_pair(first: &CandidateResult, pair: &PairResult, s: &Scoring) -> Option<CandidateResult> {
    let [a, b] = pair.effects;
    if a != first.effect || pair.effects.iter().any(|&c| matches!(c, Candidate::Judder | Candidate::ChannelDelay)) {
        return None;
    }
    let mut alone = pair.fitted.clone()?;
    for name in b.coefficients() {
        let coef = COEFFICIENTS.iter().find(|x| x.name == *name)?;
        (coef.set)(&mut alone, (coef.get)(s.refit));
    }
    let own = joint::calibration_cost(first.fitted.as_ref()?, s.calib, s.weights)?;
    if joint::calibration_cost(&alone, s.calib, s.weights)? >= own {
        return None;
    }
    let model = Model::new(alone.clone()).ok()?;
    let after = s.score(&model);
    Some(scored_candidate(unscored(a, s), after, alone, s))
}

/// Sorts `results` best first: the significant ones, then by shrink.
fn rank(results: &mut [CandidateResult]) {
    results.sort_by(|a, b| b.significant.cmp(&a.significant).then(b.shrink.total_cmp(&a.shrink)));
}

/// `pair` after the first effect alone took the pair's set ([`first_from_pair`]) where
/// that fits better: `results` (sorted best first) updated and sorted again, the pair
/// compared with the new first, or chosen again if another candidate is now first.
fn with_first_from_pair(results: &mut [CandidateResult], pair: Option<PairResult>, s: &Scoring) -> Option<PairResult> {
    let better = pair.as_ref().and_then(|p| first_from_pair(&results[0], p, s));
    let Some(better) = better else { return pair };
    results[0] = better;
    rank(results);
    match pair {
        Some(mut p) if p.effects[0] == results[0].effect => {
            p.t_over_first = paired_t(&results[0].units_sq, &p.units_sq);
            Some(p)
        }
        _ => pair_result(results, s),
    }
}

impl PairResult {
    /// The pair `effects` with its fitted effect parameters `params`, the full fitted set
    /// and its held-out score, compared with `first` (the better single effect alone).
    fn scored(effects: [Candidate; 2], params: BTreeMap<String, f64>, fitted: Params, scored: Scored, first: &CandidateResult, s: &Scoring) -> PairResult {
        PairResult {
            effects,
            gap_after: scored.gap_n / s.peak,
            gap_after_n: scored.gap_n,
            rmse_after_n: scored.rmse_n,
            shrink: s.shrink(&scored),
            random_allowance: scored.random_sq.sqrt() / s.peak,
            t_over_first: paired_t(&first.units_sq, &scored.units_sq),
            params,
            fitted: Some(fitted),
            units_sq: scored.units_sq,
        }
    }
}

/// Whether the `none` test passes on these held-out units' gap² (N²) and pooled gap
/// `gap_n` (N) against `floor_n` (N): not above [`NONE_RATIO`] × floor with t ≥
/// [`T_SIGNIFICANT`], and at most [`MAX_NONE_RATIO`] × floor.
fn within(units_sq: &[f64], gap_n: f64, floor_n: f64) -> bool {
    let bound = NONE_RATIO * floor_n;
    paired_t(units_sq, &vec![bound * bound; units_sq.len()]) < T_SIGNIFICANT && gap_n <= MAX_NONE_RATIO * floor_n
}

/// Whether candidate `r` explains the base model's held-out gap `gap_before_n` (N): it is
/// significant and either shrinks the gap by at least [`EXPLAINED_SHRINK`] or, a tyre
/// effect, takes a gap above the candidates' floor `effect_floor_n` (N: the noise floor with
/// the model-form allowance) to at most that floor. The shrink counts the excess over the noise floor
/// alone, part of which is the model-form deviation no effect removes; where that part is
/// a large share of a small gap, an effect that leaves only the allowance has explained all
/// it can. A gap already within the candidates' floor needs the shrink (the rule for `none`);
/// so does the channel delay: it is the recording's, and on a clean recording with a small
/// skew it takes the gap within the floor too.
fn explains(r: &CandidateResult, gap_before_n: f64, effect_floor_n: f64) -> bool {
    let leaves_the_allowance = r.effect != Candidate::ChannelDelay && gap_before_n > effect_floor_n && r.gap_after_n <= effect_floor_n;
    r.significant && (r.shrink >= EXPLAINED_SHRINK || leaves_the_allowance)
}

/// Whether tyre effect `x`, fitted on channels aligned by the channel delay `cd` found
/// (the pair x + channel_delay, [`aligned_fit`]; `pair` when that is the pair already
/// fitted), explains what the alignment leaves: it beats the delay alone with t ≥
/// [`T_SIGNIFICANT`] and removes at least [`EXPLAINED_SHRINK`] of the aligned gap's excess
/// over the noise floor.
fn explains_aligned(x: Candidate, cd: &CandidateResult, pair: Option<&PairResult>, s: &Scoring) -> bool {
    let Some(delay) = cd.params.get("channel_delay.delay_s").copied() else { return false };
    let (gap_n, units_sq) = match pair.filter(|p| p.effects == [x, Candidate::ChannelDelay]) {
        Some(p) => (p.gap_after_n, p.units_sq.clone()),
        None => match aligned_fit(&[x], delay, s) {
            Ok((_, scored)) => (scored.gap_n, scored.units_sq),
            Err(_) => return false,
        },
    };
    explains_more(&cd.units_sq, cd.gap_after_n, &units_sq, gap_n, s.floor_n)
}

/// The delay before the lag (module documentation): whether a `verdict` of
/// `relaxation_lag` gives way to the channel delay, which is significant and alone takes
/// the held-out gap within the candidates' floor `effect_floor_n` (N), while the lag does not
/// explain the aligned channels ([`explains_aligned`]). `pair` is the pair named with the
/// verdict, if any.
fn delay_explains_first(verdict: &str, results: &[CandidateResult], pair: Option<&PairResult>, s: &Scoring, effect_floor_n: f64) -> bool {
    let x = Candidate::RelaxationLag;
    if verdict != x.name() || !results.iter().find(|r| r.effect == x).is_some_and(|r| is_short_lag(&r.params)) {
        return false;
    }
    let Some(cd) = results.iter().find(|r| r.effect == Candidate::ChannelDelay && r.significant) else {
        return false;
    };
    within(&cd.units_sq, cd.gap_after_n, effect_floor_n) && !explains_aligned(x, cd, pair, s)
}

/// Longest relaxation length of a lag that can stand for a skew of the channels (m): at the
/// programme's 1.1–4.5 m/s a skew of a few ms is a lag of 0.003–0.015 m. A lag fitted
/// longer is a tyre's (the fourth generator's slip lag of 0.068 m on its recorder H, fitted
/// 0.064 m, removed 0.86 of the gap and had given way to a delay of 17.8 ms that removed
/// 0.50, once the force noise that grows with the force had made its floor).
pub const MAX_SKEW_LAG_M: f64 = 0.03;

/// Whether the relaxation lag of a fit's `params` is short enough to stand for a skew
/// ([`MAX_SKEW_LAG_M`]): its force lag's and slip lag's lengths both at most that.
fn is_short_lag(params: &BTreeMap<String, f64>) -> bool {
    ["dynamics.relaxation_length_m", "effects.relaxation_lag.length_m"].iter().all(|k| params.get(*k).is_none_or(|&l| l <= MAX_SKEW_LAG_M))
}

/// Scoring on channels aligned for a recording's channel delay `delay` (s; the one fitted
/// to the calibration runs against the refitted base, [`candidates::fit_delay`]): every
/// run's channels aligned by it ([`candidates::shifted`]), the base laws refitted on the
/// aligned calibration runs and, with one or two tyre effects `tyre`, those fitted from
/// them; scored on the aligned held-out runs. Returns the fitted set and its score, or why
/// there is none.
fn aligned_fit(tyre: &[Candidate], delay: f64, s: &Scoring) -> Result<(Params, Scored), String> {
    let kept = s.aligned.get_or_init(|| Aligned::new(delay, s));
    let fresh;
    let aligned = if kept.delay_bits == delay.to_bits() {
        kept
    } else {
        fresh = Aligned::new(delay, s);
        &fresh
    };
    let aligned_calib: Vec<&Run> = aligned.calib.iter().collect();
    for &t in tyre {
        candidates::testable(t, &aligned_calib)?;
    }
    let fitted = match *tyre {
        [] => aligned.relaws.clone(),
        [a] => candidates::fit(a, &aligned.relaws, &aligned_calib, s.sigma, s.weights)?,
        [a, b] => candidates::fit_pair(a, b, &aligned.relaws, &aligned_calib, s.sigma, s.weights, [None, None])?,
        _ => return Err("at most two tyre effects are fitted together".into()),
    };
    // A tyre effect that fits the aligned runs no better than their laws alone (the joint
    // fit keeps them, `joint::fit_weighted`) is not there: a pair with the delay would be
    // the delay alone under the tyre effect's name.
    if !tyre.is_empty() && fitted == aligned.relaws {
        return Err("on the aligned channels the tyre effect's fit found nothing better than the laws alone".into());
    }
    let model = Model::new(fitted.clone()).map_err(|_| match tyre {
        [] => "the laws refitted on the aligned channels are invalid".to_string(),
        _ => "the fitted parameter set is invalid".to_string(),
    })?;
    Ok((fitted, score(&model, &aligned.held.iter().collect::<Vec<_>>(), s.recording, s.weights, s.noise_cells)))
}

/// The delay before the lag as a second effect: a pair `[x, relaxation_lag]` gives way to
/// `[x, channel_delay]` when the channel delay's gain has t ≥ [`T_SIGNIFICANT`] over the base
/// and the refit (whatever its shrink), `x` fitted on the channels
/// aligned by it takes the held-out gap within the candidates' floor `effect_floor_n` (N),
/// and the lag, fitted together with `x` on those channels, does not explain what that
/// leaves (t ≥ [`T_SIGNIFICANT`] over it and at least [`EXPLAINED_SHRINK`] of its excess over
/// the noise floor). A short lag stands for a skew of the channels (and some of the
/// model-form deviation) as the second effect too (the `recorder-fast` bench: rolling
/// resistance, judder, thermal named with the lag beside them on a slip channel 3 ms early);
/// a lag fitted longer than [`MAX_SKEW_LAG_M`] is a tyre's and stays. Returns the replacing pair, scored as [`pair_result`] scores one; the caller keeps the
/// lag's pair unless the replacing one passes the pair rules too.
fn delay_for_second_lag(pair: &PairResult, results: &[CandidateResult], s: &Scoring, effect_floor_n: f64) -> Option<PairResult> {
    let [x, Candidate::RelaxationLag] = pair.effects else { return None };
    if !is_short_lag(&pair.params) {
        return None;
    }
    // The delay's own gain need only be real: beside a first effect it is a small share.
    let cd = results.iter().find(|r| r.effect == Candidate::ChannelDelay && r.t_statistic >= T_SIGNIFICANT && r.t_over_refit >= T_SIGNIFICANT)?;
    let delay = cd.params.get("channel_delay.delay_s").copied()?;
    let (fitted, with_delay) = aligned_fit(&[x], delay, s).ok()?;
    if !within(&with_delay.units_sq, with_delay.gap_n, effect_floor_n) {
        return None;
    }
    if let Ok((_, with_both)) = aligned_fit(&[x, Candidate::RelaxationLag], delay, s) {
        if explains_more(&with_delay.units_sq, with_delay.gap_n, &with_both.units_sq, with_both.gap_n, s.floor_n) {
            return None;
        }
    }
    let first = results.iter().find(|r| r.effect == x)?;
    let mut params = coefficient_values(x.coefficients().iter(), &fitted);
    params.insert("channel_delay.delay_s".into(), delay);
    Some(PairResult::scored([x, Candidate::ChannelDelay], params, fitted, with_delay, first, s))
}

/// Marks the candidates that explain the gap as well ([`explains`]) and that the verdict's
/// (`results[0]`) beats with t < [`T_DISTINCT`] as indistinguishable from it, both ways,
/// with the test that would separate them; `second` (a named second effect) is not one.
fn mark_indistinguishable(results: &mut [CandidateResult], second: Option<Candidate>, gap_before_n: f64, effect_floor_n: f64) {
    let best_units = results[0].units_sq.clone();
    let best_effect = results[0].effect;
    let twins: Vec<Candidate> = results
        .iter()
        .skip(1)
        .filter(|r| Some(r.effect) != second && explains(r, gap_before_n, effect_floor_n) && paired_t(&r.units_sq, &best_units) < T_DISTINCT)
        .map(|r| r.effect)
        .collect();
    for t in &twins {
        results[0].separating_tests.insert(t.name().to_string(), best_effect.separating_test(*t).to_string());
    }
    results[0].indistinguishable_from = twins.clone();
    for r in results.iter_mut().skip(1) {
        if twins.contains(&r.effect) {
            r.indistinguishable_from = vec![best_effect];
            r.separating_tests.insert(best_effect.name().into(), r.effect.separating_test(best_effect).into());
        }
    }
}

/// Slip range (1, |s|) past the peak, short of lock, where a sliding-speed dependence of the
/// friction shows in the curve's shape.
pub const SLIDING_REGION: (f64, f64) = (0.3, 0.9);
/// Share of a condition's samples in [`SLIDING_REGION`] (1) below which the campaign can
/// hardly show a sliding-velocity effect.
pub const SLIDING_REGION_MIN_SHARE: f64 = 0.1;

/// A note when `runs` have few samples in the sliding range past the peak: on a torque-ramped
/// braked wheel the wheel runs from the peak to lock within a few samples (1–4 % of them
/// in [`SLIDING_REGION`] on our rig, 32 % on a slip-prescribed one), and at lock the laws'
/// speed dependence of y2 takes up a sliding-speed dependence, so the campaign can hardly
/// show one: `sliding_velocity` not named says little there. The note names the rail
/// conditions with less than [`SLIDING_REGION_MIN_SHARE`] of their samples there; `None`
/// when there is none.
pub fn sliding_region_note(runs: &[&Run]) -> Option<String> {
    let mut counts = [[0usize; 2]; 2];
    for run in runs {
        let Some(condition) = run.nominal().and_then(|n| Condition::of_wetness(n.2)) else { continue };
        let c = &mut counts[(condition == Condition::Wet) as usize];
        c[0] += run.len();
        c[1] += run.slip.iter().filter(|s| (SLIDING_REGION.0..=SLIDING_REGION.1).contains(&s.abs())).count();
    }
    let shares: Vec<(&str, f64)> = [("dry", counts[0]), ("wet", counts[1])]
        .into_iter()
        .filter(|(_, c)| c[0] > 0)
        .map(|(name, c)| (name, c[1] as f64 / c[0] as f64))
        .collect();
    let sparse: Vec<&(&str, f64)> = shares.iter().filter(|(_, share)| *share < SLIDING_REGION_MIN_SHARE).collect();
    if sparse.is_empty() {
        return None;
    }
    let listed: Vec<String> = sparse.iter().map(|(name, share)| format!("{:.1} % of the {name} samples", 100.0 * share)).collect();
    Some(format!(
        "sliding_velocity: only {} lie in the sliding range past the peak (|slip| {}–{}), where a sliding-speed dependence of the friction shows; at lock the laws' speed dependence of y2 takes it up, so this campaign can hardly show one — hold the slip in that range (slip-prescribed runs) to test for it",
        listed.join(" and "),
        SLIDING_REGION.0,
        SLIDING_REGION.1
    ))
}

/// The 99.5 % quantile of |F| over `runs` (N, at least 1): the peak force that
/// normalises the relative gaps.
fn peak_force(runs: &[&Run]) -> f64 {
    let mut mags: Vec<f64> = runs.iter().flat_map(|r| r.force_n.iter().map(|f| f.abs())).collect();
    mags.sort_by(f64::total_cmp);
    mags.get(((mags.len() as f64 - 1.0) * 0.995) as usize).copied().unwrap_or(1.0).max(1.0)
}

/// The base parameters: `options.params`, or the `qualityrail fit` pipeline (with its
/// refinement by plain least squares) on the calibration scenarios, the channels as recorded (the fit command's
/// skew alignment is not applied: the channel-delay candidate judges the skew here); the fit's notes are added to `notes`.
fn base_params(campaign: &Campaign, options: &Options, holdout: &[String], notes: &mut Vec<String>) -> Result<Params, String> {
    if let Some(p) = &options.params {
        return Ok(p.clone());
    }
    let template = options.template.clone().unwrap_or_else(Params::default_tyre);
    // Plain least squares: the gap is measured so (see `FitOptions::plain_refinement`).
    let options = FitOptions { holdout: holdout.to_vec(), refine: true, plain_refinement: true, ..Default::default() };
    let fit = fit_campaign(campaign, &template, &options, &mut |_, _, _| {}).map_err(|e| e.to_string())?;
    // The fit estimates the noise of the same runs as the diagnosis's own noise stage, which
    // notes the runs without an estimate of their own once.
    let own = |n: &String| n.contains(NO_ESTIMATE_NOTE_WORDS) || n.contains(BORROWED_NOTE_WORDS);
    notes.extend(fit.notes.into_iter().filter(|n| !own(n)));
    Ok(fit.params)
}

/// The held-out and calibration runs of a campaign.
struct Split<'a> {
    /// The held-out scenarios' names, as the hold-out gives them.
    holdout: Vec<String>,
    /// Held-out runs, in the order the hold-out names their scenarios.
    held: Vec<&'a Run>,
    /// Calibration runs, in campaign order.
    calib: Vec<&'a Run>,
    /// Calibration scenarios' names, in campaign order.
    calibration: Vec<String>,
}

impl<'a> Split<'a> {
    /// The split of `campaign` by `holdout` (`None` = [`default_holdout`]); an error when
    /// nothing is held out, a name is not a scenario, or nothing is left to calibrate on.
    fn of(campaign: &'a Campaign, holdout: Option<&[String]>) -> Result<Split<'a>, String> {
        let scenarios = scenario::group(campaign);
        let holdout = holdout.map_or_else(|| default_holdout(&scenarios), <[String]>::to_vec);
        if holdout.is_empty() {
            return Err(format!("{}: no held-out scenarios (give --holdout)", campaign.source));
        }
        let held_idx = scenario::select(&scenarios, &holdout, &campaign.source).map_err(|e| e.to_string())?;
        let runs_of = |s: &Scenario| s.runs.iter().map(|&r| &campaign.runs[r]).collect::<Vec<_>>();
        let held: Vec<&Run> = held_idx.iter().flat_map(|&i| runs_of(&scenarios[i])).collect();
        let calibrating = || scenarios.iter().enumerate().filter(|(i, _)| !held_idx.contains(i)).map(|(_, s)| s);
        let calib: Vec<&Run> = calibrating().flat_map(runs_of).collect();
        let calibration: Vec<String> = calibrating().map(|s| s.name.clone()).collect();
        if calib.is_empty() {
            return Err(format!("{}: every scenario is held out; nothing is left to calibrate on", campaign.source));
        }
        Ok(Split { holdout, held, calib, calibration })
    }
}

/// The base model's standing on the held-out runs: the metric's weights, the floors and
/// its score.
struct Baseline {
    model: Model,
    /// The metric's weights of every run (by name).
    weights: HashMap<String, RunWeights>,
    /// How every held-out score is made: the force channel's response
    /// ([`recorder::fit_response`], fitted with the base model on the calibration runs),
    /// `None` unfiltered; each run at its repeats' level where [`Baseline::repeat`] is
    /// significant.
    recording: Recording,
    /// The noise floor of the held-out gap (N).
    floor_n: f64,
    /// The noise's spread per cell of the held-out runs (N⁴, [`noise_floor_cells`]).
    noise_cells: BTreeMap<Cell, f64>,
    /// The held-out peak force (N).
    peak: f64,
    /// The base model's held-out score.
    before: Scored,
    /// The verdict's floor (N): the noise floor with the model-form and repeat
    /// allowances, for the base gap's `none` test and `gap_ratio`.
    verdict_floor_n: f64,
    /// t of the base gap exceeding [`NONE_RATIO`] × the verdict floor (1).
    gap_t: f64,
    /// t of the base gap exceeding the noise floor alone (1).
    noise_t: f64,
    /// The runs' force-scale spread between repeats.
    repeat: RepeatScatter,
    /// The repeat allowance (N): the part of the floor of noise with what is left of that
    /// spread's constant force-scale error per run once each held-out run is taken at its
    /// repeats' level ([`Recording::repeat_levels`], [`repeat_allowance_n`]) beyond the
    /// noise floor, 0 where the repeats agree to within the noise. It is in the verdict's
    /// floor, for the base gap's `none` test and `gap_ratio`, and nowhere else: an effect
    /// whose share differs between repeats (a lag's lock-up under different ramps,
    /// thermal after different sliding work) spreads the scales too, so the candidates'
    /// rules (significance, explaining, the delay's) keep [`Baseline::effect_floor_n`] and
    /// the shrinks the noise floor, as they were without it.
    repeat_floor_n: f64,
}

impl Baseline {
    /// The standing of the base `model` on `held` (the floors from the held-out runs'
    /// weights), the weights of every run of `runs` from `noise`; a note when too few
    /// held-out units are left for a paired t.
    fn of(model: Model, runs: &[&Run], calib: &[&Run], held: &[&Run], noise: &NoiseModel, notes: &mut Vec<String>) -> Baseline {
        // Computed in parallel, then inserted in run order (as the serial map was built).
        let mut weights: HashMap<String, RunWeights> = runs.par_iter().map(|r| (r.name.clone(), noise.weights(r, &model))).collect::<Vec<_>>().into_iter().collect();
        notes.extend(crate::spikes::leave_out(runs, &model, &mut weights).note());
        let repeat = RepeatScatter::estimate(runs, &model, &weights);
        let held_weights: Vec<RunWeights> = held.iter().map(|r| weights[&r.name].clone()).collect();
        let (floor_n, noise_cells) = noise_floor_cells(held, &held_weights);
        let peak = peak_force(held);
        let sizes = crate::noise::lock_group_sizes(held, &model, &weights);
        let repeat_floor_n = repeat_allowance_n(held, &weights, &sizes, &model, repeat, floor_n);
        if repeat.sigma_rel > 0.0 {
            notes.push(format!(
                "the repeats disagree: each run's force scale against the base model at lock varies between the repeats of a scenario {:.1}× as much (in variance) as the force noise gives (over {} degrees of freedom), {:.2} % RMS beyond it (a run-to-run friction level, or a load channel that wanders); every held-out score takes each run at its repeats' level (its force-scale deviation from their mean at lock taken out of the model force), and the verdict's floor carries the part left, the mean's, as a repeat allowance of {:.2} % of the peak force (shrinks count the excess over the noise floor alone)",
                repeat.ratio,
                repeat.dof,
                100.0 * repeat.sigma_rel,
                100.0 * repeat_floor_n / peak
            ));
        }
        let response = recorder::fit_response(&model, calib, &weights);
        notes.extend(response.map(response_note));
        let recording = Recording { response, repeat_levels: repeat.sigma_rel > 0.0 };
        let before = score(&model, held, recording, &weights, &noise_cells);
        if before.units_sq.len() < 3 {
            notes.push(format!(
                "only {} held-out braking unit(s): no paired t statistic can be formed (3 are needed), so no gap or improvement can be significant; hold out more scenarios",
                before.units_sq.len()
            ));
        }
        let verdict_floor_n = verdict_floor(floor_n, repeat_floor_n, peak);
        let t_against = |floor: f64| paired_t(&before.units_sq, &vec![floor * floor; before.units_sq.len()]);
        let (gap_t, noise_t) = (t_against(NONE_RATIO * verdict_floor_n), t_against(floor_n));
        Baseline { model, weights, recording, floor_n, noise_cells, peak, before, verdict_floor_n, gap_t, noise_t, repeat, repeat_floor_n }
    }

    /// The candidates' floor (N): the noise floor with the model-form allowance, without
    /// the repeat allowance.
    fn effect_floor_n(&self) -> f64 {
        verdict_floor(self.floor_n, 0.0, self.peak)
    }

    /// The base gap over the verdict floor (1).
    fn gap_ratio(&self) -> f64 {
        self.before.gap_n / self.verdict_floor_n
    }

    /// Whether the base gap is within the verdict floor (the `none` test).
    fn within_floor(&self) -> bool {
        self.gap_t < T_SIGNIFICANT && self.gap_ratio() <= MAX_NONE_RATIO
    }

    /// Whether the base gap is within the noise floor alone: then nothing is named,
    /// whatever a candidate does.
    fn within_noise(&self) -> bool {
        self.noise_t < T_SIGNIFICANT && self.before.gap_n <= MAX_NONE_RATIO * self.floor_n
    }
}

/// The repeat allowance (N) of the held-out runs `held` with their weights (`weights`, by
/// run name; each held-out run has one) and the sizes of their groups of locking runs
/// (`sizes[k]` for `held[k]`, [`crate::noise::lock_group_sizes`]) against `model`: the noise floor of their noise with what is left of
/// `repeat`'s force-scale error once each run is taken at its repeats' level
/// ([`Recording::repeat_levels`]), a constant error of RMS σ/√n per run of a group of n
/// locking held-out runs (σ for a run alone; [`RunWeights::with_scale_error`]), beyond
/// `floor_n` (N), the floor without it; 0 without a spread.
fn repeat_allowance_n(held: &[&Run], weights: &HashMap<String, RunWeights>, sizes: &[usize], model: &Model, repeat: RepeatScatter, floor_n: f64) -> f64 {
    if repeat.sigma_rel <= 0.0 {
        return 0.0;
    }
    let scaled: Vec<RunWeights> = held
        .iter()
        .zip(sizes)
        .map(|(r, &n)| weights[&r.name].clone().with_scale_error(r, model, repeat.sigma_rel / (n as f64).sqrt()))
        .collect();
    let with_spread = noise_floor(held, &scaled);
    (with_spread * with_spread - floor_n * floor_n).max(0.0).sqrt()
}

/// What the base refitted without an effect scores, and every candidate.
struct Fitted {
    refit: Params,
    /// The refit's held-out gap (N).
    refit_gap_n: f64,
    /// The refit's held-out units' gap² (N²).
    refit_units: Vec<f64>,
    /// Every candidate's result, in the order of the candidates.
    results: Vec<CandidateResult>,
}

/// The base laws refitted without an effect on `split`'s calibration runs, and every one
/// of `candidates` fitted from them ([`evaluate_all`]); the refit's held-out score falls
/// back to the base's where the refit is invalid.
fn refit_and_candidates(base: &Params, b: &Baseline, split: &Split, candidates: &[Candidate], sigma: f64, aligned: &OnceLock<Aligned>) -> Fitted {
    let refit = candidates::refit_base(base, &split.calib, &b.weights);
    let refit_scored = Model::new(refit.clone()).ok().map(|m| score(&m, &split.held, b.recording, &b.weights, &b.noise_cells));
    let (refit_gap_n, refit_units) = match refit_scored {
        Some(s) => (s.gap_n, s.units_sq),
        None => (b.before.gap_n, b.before.units_sq.clone()),
    };
    let scoring = scoring_of(&refit, &refit_units, b, split, sigma, aligned);
    let results = evaluate_all(candidates, &scoring);
    Fitted { refit, refit_gap_n, refit_units, results }
}

/// The scoring context of the candidates and pairs.
fn scoring_of<'a>(refit: &'a Params, refit_units: &'a [f64], b: &'a Baseline, split: &'a Split, sigma: f64, aligned: &'a OnceLock<Aligned>) -> Scoring<'a> {
    Scoring {
        refit,
        calib: &split.calib,
        held: &split.held,
        weights: &b.weights,
        sigma,
        peak: b.peak,
        recording: b.recording,
        floor_n: b.floor_n,
        noise_cells: &b.noise_cells,
        before: &b.before,
        refit_units,
        aligned,
    }
}

/// The two-effects stage on `results` (sorted best first; the first may be replaced by
/// [`with_first_from_pair`]): the best pair, the lag as its second effect giving way to
/// the delay ([`delay_for_second_lag`]); and whether it passes the pair rules. No pair is
/// tried when the base gap is within the verdict's floor (with the repeat allowance: the
/// verdict is then `none` whatever a pair does) and the best candidate does not explain it
/// (`best_explains`).
fn two_effects(results: &mut [CandidateResult], best_explains: bool, b: &Baseline, s: &Scoring, progress: &mut dyn FnMut(&str, usize, usize), total: usize) -> (Option<PairResult>, bool) {
    if b.within_floor() && !best_explains {
        return (None, false);
    }
    progress("two effects", total, total);
    let pair = pair_result(results, s);
    let pair = with_first_from_pair(results, pair, s);
    let pair_passes = |p: &PairResult| p.t_over_first >= T_SIGNIFICANT && p.shrink >= EXPLAINED_SHRINK && p.shrink >= results[0].shrink + PAIR_GAIN;
    let pair = match pair {
        Some(p) if pair_passes(&p) => Some(delay_for_second_lag(&p, results, s, b.effect_floor_n()).filter(|q| pair_passes(q)).unwrap_or(p)),
        other => other,
    };
    let passes = pair.as_ref().is_some_and(pair_passes);
    (pair, passes)
}

/// The verdict rules (module documentation) before the delay-before-the-lag rule: `none`
/// within the noise floor, or within the verdict floor when the best candidate (as ranked
/// before the pairs) does not explain the gap (`best_explains`); the tyre effect of a
/// passing pair with the channel delay; the `best` candidate (as ranked after the pairs)
/// when it or a passing pair explains the gap; else `unexplained`.
fn verdict_of(within_noise: bool, within_floor: bool, best: Option<Candidate>, best_explains: bool, pair: Option<&PairResult>, pair_explains: bool) -> String {
    let aligned_pair = pair.is_some_and(|p| p.effects.contains(&Candidate::ChannelDelay));
    if within_noise || (within_floor && !best_explains) {
        "none".to_string()
    } else if pair_explains && aligned_pair {
        pair.map_or("unexplained", |p| p.effects[0].name()).to_string()
    } else if best_explains || pair_explains {
        best.map_or("unexplained", Candidate::name).to_string()
    } else {
        "unexplained".to_string()
    }
}

/// The notes the verdict brings: the channel delay found (with the tyre effect fitted on
/// the aligned channels, or as the verdict itself) and, where sliding velocity was tried
/// and not named, [`sliding_region_note`] of `runs`.
fn verdict_notes(verdict: &str, results: &[CandidateResult], named_pair: Option<&PairResult>, candidates: &[Candidate], runs: &[&Run]) -> Vec<String> {
    let mut notes = Vec::new();
    let aligned_pair = named_pair.filter(|p| p.effects.contains(&Candidate::ChannelDelay));
    if let (Some(p), true) = (aligned_pair, verdict != "none") {
        let d = p.params.get("channel_delay.delay_s").copied().unwrap_or(0.0);
        notes.push(format!(
            "channel_delay: the force channel runs {:.1} ms behind the slip channel in this recording (negative: ahead); {} was fitted on the channels aligned by that delay, and so is the augmented file — align the channels of the data it is compared with",
            1e3 * d,
            p.effects[0].name()
        ));
    }
    if verdict == Candidate::ChannelDelay.name() {
        let d = results.iter().find(|r| r.effect == Candidate::ChannelDelay).and_then(|r| r.params.get("channel_delay.delay_s").copied()).unwrap_or(0.0);
        notes.push(format!(
            "channel_delay: the force channel runs {:.1} ms behind the slip channel in this recording (negative: ahead); align the channels — the tyre has no such effect, so the augmented file is the base refitted without an effect",
            1e3 * d
        ));
    }
    if verdict == "unexplained" {
        notes.push(unexplained_note(results));
    }
    if candidates.contains(&Candidate::SlidingVelocity) && verdict != Candidate::SlidingVelocity.name() {
        notes.extend(sliding_region_note(runs));
    }
    notes
}

/// What an `unexplained` verdict leaves an engineer to go on (`results` ranked best
/// first): the significant candidates and how much of the gap each removes, or, with none
/// significant, the one that removes most.
fn unexplained_note(results: &[CandidateResult]) -> String {
    let significant: Vec<String> = results
        .iter()
        .filter(|r| r.significant)
        .take(2)
        .map(|r| format!("{} (t {:.1} over the base, {:.1} over the refit) removes {:.0} %", r.effect.name(), r.t_statistic, r.t_over_refit, 100.0 * r.shrink))
        .collect();
    let lead = if significant.is_empty() {
        match results.iter().max_by(|a, b| a.shrink.total_cmp(&b.shrink)) {
            Some(r) => format!(
                "no candidate's gain is significant (t ≥ {T_SIGNIFICANT} over the base and over the refit); the largest share is {}'s, {:.0} % (t {:.1})",
                r.effect.name(),
                100.0 * r.shrink,
                r.t_statistic
            ),
            None => "no candidate was tested".to_string(),
        }
    } else {
        format!("{} of it, significant but short of an explanation", significant.join("; "))
    };
    format!(
        "unexplained: the held-out gap is above the verdict's floor and no library effect explains it (an effect is named where it removes at least {:.0} % of the gap's excess over the noise floor, or takes the gap within the floor); {lead} — an effect outside the library, or one too weak in this campaign to tell",
        100.0 * EXPLAINED_SHRINK
    )
}

/// Diagnoses `campaign`. `progress(stage, done, total)` is called as work proceeds.
///
/// Stages: the measurement noise of every run (offsets undone); hold-out and
/// calibration ([`Split`]); the base fit; the metric's weights, the floors and the base's
/// held-out score ([`Baseline`]); WHERE beside the base refitted without an effect and
/// every candidate ([`refit_and_candidates`]); the best pair ([`two_effects`]); the verdict
/// ([`verdict_of`], then the delay before the lag); the indistinguishable candidates; the
/// verdict's notes ([`verdict_notes`]).
pub fn diagnose(
    campaign: &Campaign,
    options: &Options,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<Diagnosis, String> {
    let mut notes = Vec::new();
    let (analysis_block, rate_note) = rate::analysis_block(campaign, options.full_rate);
    notes.extend(rate_note);
    let analysed = rate::with_block(campaign, analysis_block);
    let campaign: &Campaign = &analysed;
    let recorded: Vec<&Run> = campaign.runs.iter().collect();
    let noise = measurement_noise(&recorded, &campaign.source, &mut notes)?;
    // The base fit estimates the noise itself, so it is given the runs as recorded (at the
    // analysis rate, the block means are what it sees as recorded): on the
    // corrected runs, whose free-rolling slip is pinned to 0, it would find no slip noise
    // and fit with the ordinary fit's errors-in-variables bias.
    let as_recorded = campaign;
    let corrected = Campaign { runs: campaign.runs.iter().map(|r| noise.corrected(r)).collect(), ..campaign.clone() };
    let campaign = &corrected;
    let split = Split::of(campaign, options.holdout.as_deref())?;
    let candidates: Vec<Candidate> = if options.candidates.is_empty() { Candidate::ALL.to_vec() } else { options.candidates.clone() };
    let total = candidates.len() + 4;

    progress("base fit", 0, total);
    let base = base_params(as_recorded, options, &split.holdout, &mut notes)?;
    let base_model = Model::new(base.clone()).map_err(|e| e.to_string())?;

    progress("noise floor", 1, total);
    let all_runs: Vec<&Run> = campaign.runs.iter().collect();
    let sigma = noise.median_sigma_n;
    let b = Baseline::of(base_model, &all_runs, &split.calib, &split.held, &noise, &mut notes);

    // WHERE (the base's residual map, for the report) beside the refit and the
    // candidates, which do not need it.
    progress("where, refit without an effect and candidates (in parallel)", 2, total);
    let aligned = OnceLock::new();
    let ((map, where_), mut fitted) = rayon::join(
        || {
            let map = residual_map(&b.model, &all_runs, &b.weights);
            let where_ = locate(&b.model, &all_runs, &map, sigma);
            (map, where_)
        },
        || refit_and_candidates(&base, &b, &split, &candidates, sigma, &aligned),
    );
    let Fitted { refit, refit_gap_n, refit_units, results } = &mut fitted;
    let scoring = scoring_of(refit, refit_units, &b, &split, sigma, &aligned);

    progress("verdict", total, total);
    rank(results);
    let best_explains = results.first().is_some_and(|r| explains(r, b.before.gap_n, b.effect_floor_n()));
    let (pair, pair_explains) = two_effects(results, best_explains, &b, &scoring, progress, total);
    let best = results.first().map(|r| r.effect);
    let verdict = verdict_of(b.within_noise(), b.within_floor(), best, best_explains, pair.as_ref(), pair_explains);
    let delay_first = delay_explains_first(&verdict, results, pair.as_ref().filter(|_| pair_explains), &scoring, b.effect_floor_n());
    let (verdict, pair_explains) = if delay_first { (Candidate::ChannelDelay.name().to_string(), false) } else { (verdict, pair_explains) };
    let named_pair = pair.as_ref().filter(|_| pair_explains);
    if verdict != "none" && verdict != "unexplained" && verdict == results[0].effect.name() {
        mark_indistinguishable(results, named_pair.map(|p| p.effects[1]), b.before.gap_n, b.effect_floor_n());
    }
    notes.extend(verdict_notes(&verdict, results, named_pair, &candidates, &all_runs));
    let chosen = results.iter().find(|r| r.effect.name() == verdict);
    let (gap_after_n, rmse_after_n, shrink, effects) = match (chosen, named_pair) {
        (Some(_), Some(p)) => (p.gap_after_n, p.rmse_after_n, p.shrink, p.effects.iter().map(|c| c.name().to_string()).collect()),
        (Some(c), _) => (c.gap_after_n, c.rmse_after_n, c.shrink, vec![c.effect.name().to_string()]),
        (None, _) => (b.before.gap_n, b.before.rmse_n, 0.0, Vec::new()),
    };
    let slip_offset_max = all_runs.iter().map(|r| noise.slip_offset(r).abs()).fold(0.0, f64::max);
    let peak = b.peak;
    Ok(Diagnosis {
        verdict,
        where_,
        gap_before: b.before.gap_n / peak,
        gap_after: gap_after_n / peak,
        noise_floor: b.floor_n / peak,
        gap_ratio: b.gap_ratio(),
        shrink,
        effects,
        pair,
        holdout: split.holdout,
        gap_refit_base: *refit_gap_n / peak,
        candidates: std::mem::take(results),
        gap_before_n: b.before.gap_n,
        gap_after_n,
        noise_floor_n: b.floor_n,
        rmse_before_n: b.before.rmse_n,
        rmse_after_n,
        noise_sigma_n: sigma,
        noise_sigma_range_n: noise.sigma_range_n,
        slip_noise_sigma: noise.median_slip_sigma,
        force_noise_rel: noise.force_rel,
        repeat_scatter_rel: b.repeat.sigma_rel,
        repeat_allowance: if peak > 0.0 { b.repeat_floor_n / peak } else { 0.0 },
        repeat_scatter_ratio: b.repeat.ratio,
        force_filter_hz: b.recording.response.map(|r| r.hz),
        force_filter_damping: b.recording.response.map(|r| r.damping),
        slip_offset_max,
        peak_force_n: peak,
        gap_t_statistic: b.gap_t,
        calibration: split.calibration,
        holdout_units: b.before.units_sq.len(),
        residual_map: map,
        notes,
        base: Some(base),
        weights: b.weights,
        analysis_block,
        held_runs: split.held.iter().map(|r| (*r).clone()).collect(),
        recording: b.recording,
    })
}

/// The best pair of the verdict's candidate (`results[0]`, results sorted best first) with
/// one of the next [`PAIR_CANDIDATES`] whose improvement alone has t ≥ [`T_PAIR_SCREEN`]
/// over the base and the refit, whatever its shrink (the first effect's gap can hide the
/// second's): `fit_and_score(a, b)` fits and scores a pair; the pair with the smallest
/// held-out gap, ranked by the singles' order.
/// `None` with fewer than two significant candidates or no pair fitted.
fn best_pair(
    results: &[CandidateResult],
    fit_and_score: &(dyn Fn(Candidate, Candidate) -> Option<(Params, Scored)> + Sync),
) -> Option<([Candidate; 2], Params, Scored)> {
    let first = results.first().filter(|r| r.significant)?;
    let seconds: Vec<Candidate> = results
        .iter()
        .skip(1)
        .filter(|r| r.t_statistic >= T_PAIR_SCREEN && r.t_over_refit >= T_PAIR_SCREEN)
        .take(PAIR_CANDIDATES)
        .map(|r| r.effect)
        .collect();
    // Fitted in parallel, the smallest gap (less its random-oscillation allowance, as the
    // shrink counts it) chosen in the screened order (first on a tie).
    let fitted: Vec<Option<(Params, Scored)>> = seconds.par_iter().map(|&b| fit_and_score(first.effect, b)).collect();
    seconds
        .into_iter()
        .zip(fitted)
        .filter_map(|(b, f)| f.map(|(p, s)| ([first.effect, b], p, s)))
        .min_by(|a, b| a.2.gap_less_random_n().total_cmp(&b.2.gap_less_random_n()))
}

/// The measurement noise of `runs` from their free rolling ([`NoiseModel`]); runs without
/// enough free rolling carry their scenario's other runs' noise, or the campaign's force
/// noise with an exact slip where their scenario has none, with a note either way.
/// Without any estimate, the force noise of the runs' first differences
/// ([`noise_sigma`]) stands for every run, with no slip noise, and a note says so;
/// without that either, an error.
pub(crate) fn measurement_noise(runs: &[&Run], source: &str, notes: &mut Vec<String>) -> Result<NoiseModel, String> {
    if let Some(model) = NoiseModel::estimate(runs) {
        if !model.notes.is_empty() {
            notes.push(format!(
                "{} of {} runs have no noise estimate of their own (the campaign's force noise at their load stands for theirs, their slip is taken as exact): {}{}",
                model.notes.len(),
                runs.len(),
                model.notes.iter().take(3).cloned().collect::<Vec<_>>().join("; "),
                if model.notes.len() > 3 { "; …" } else { "" }
            ));
        }
        let borrowed: Vec<&str> = model.borrowed.iter().map(String::as_str).collect();
        notes.extend(qualityrail_fit::noise::borrowed_note(&borrowed, runs.len()));
        if model.force_rel > 0.0 {
            notes.push(format!(
                "the force noise grows with the force: at the held locks it exceeds free rolling's by at least {:.0} % in variance, {:.2} % of the force beyond the free-rolling σ_F (a load cell's or amplifier's error proportional to its reading); the metric's whitening and the noise floor reckon with it at every sample",
                100.0 * crate::noise::MIN_LOCK_NOISE_EXCESS,
                100.0 * model.force_rel
            ));
        }
        return Ok(model);
    }
    let (sigma, per_run) = noise_sigma(runs).ok_or_else(|| {
        format!("{source}: cannot estimate the measurement noise: no run has free rolling (at least 0.4 s at constant slip) nor a force that varies")
    })?;
    notes.push(format!(
        "no run has enough free rolling (0.4 s) to measure its noise: the force noise {sigma:.1} N of the first differences stands for every run and the slip is taken as exact, so the noise floor may be too low"
    ));
    let mut range = per_run;
    range.sort_by(f64::total_cmp);
    Ok(NoiseModel {
        runs: HashMap::new(),
        median_sigma_n: sigma,
        sigma_range_n: [range[0], range[range.len() - 1]],
        median_slip_sigma: 0.0,
        slip_noisy: false,
        force_rel: 0.0,
        load_law: None,
        median_slip_ar: 0.0,
        notes: Vec::new(),
        borrowed: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lag fitted short (either length) may stand for a skew of the channels; one fitted
    /// longer, in either of its two forms, is a tyre's.
    #[test]
    fn only_a_short_lag_may_stand_for_a_skew() {
        let params = |force: f64, slip: f64| -> BTreeMap<String, f64> {
            [("dynamics.relaxation_length_m".to_string(), force), ("effects.relaxation_lag.length_m".to_string(), slip), ("effects.relaxation_lag.damping".to_string(), 3.0)].into_iter().collect()
        };
        assert!(is_short_lag(&params(0.01, 0.0)));
        assert!(is_short_lag(&params(0.0, MAX_SKEW_LAG_M)));
        assert!(!is_short_lag(&params(0.0, 0.064)), "the fourth generator's slip lag");
        assert!(!is_short_lag(&params(0.15, 0.0)));
        assert!(is_short_lag(&BTreeMap::new()), "no lag fitted: nothing stands against the delay");
    }

    /// A candidate's result with held-out gap `gap_n` (N) and units' gap² `units_sq` (N²).
    /// An `unexplained` verdict's note names the significant candidates with their
    /// shares, or the largest share when none is significant.
    #[test]
    fn an_unexplained_verdict_says_what_came_closest() {
        let judder = CandidateResult { shrink: 0.474, t_statistic: 4.69, t_over_refit: 4.58, ..result(Candidate::Judder, 10.0, vec![1.0; 3], true) };
        let delay = CandidateResult { shrink: 0.012, t_statistic: 1.9, ..result(Candidate::ChannelDelay, 10.0, vec![1.0; 3], false) };
        let note = unexplained_note(&[judder.clone(), delay.clone()]);
        assert!(note.starts_with("unexplained: "), "{note}");
        assert!(note.contains("judder (t 4.7 over the base, 4.6 over the refit) removes 47 %"), "{note}");
        assert!(!note.contains("channel_delay"), "{note}");
        let weak = CandidateResult { significant: false, ..judder };
        let note = unexplained_note(&[delay, weak]);
        assert!(note.contains("no candidate's gain is significant"), "{note}");
        assert!(note.contains("the largest share is judder's, 47 % (t 4.7)"), "{note}");
        assert!(unexplained_note(&[]).contains("no candidate was tested"));
        let notes = verdict_notes("unexplained", &[], None, &[], &[]);
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(verdict_notes("none", &[], None, &[], &[]).is_empty());
    }

    fn result(effect: Candidate, gap_n: f64, units_sq: Vec<f64>, significant: bool) -> CandidateResult {
        CandidateResult {
            effect,
            gap_after: gap_n / 1000.0,
            gap_after_n: gap_n,
            rmse_after_n: gap_n,
            shrink: 0.5,
            random_allowance: 0.0,
            params: BTreeMap::from([("channel_delay.delay_s".to_string(), 0.003)]),
            indistinguishable_from: Vec::new(),
            separating_tests: BTreeMap::new(),
            t_statistic: 5.0,
            t_over_refit: 5.0,
            t_log_ratio: [5.0; 2],
            significant,
            note: None,
            fitted: None,
            units_sq,
        }
    }

    /// A pair of the lag with the delay whose held-out units' gap² are `units_sq` (N²).
    fn lag_with_delay(units_sq: Vec<f64>) -> PairResult {
        let gap_n = (units_sq.iter().sum::<f64>() / units_sq.len() as f64).sqrt();
        PairResult {
            effects: [Candidate::RelaxationLag, Candidate::ChannelDelay],
            gap_after: gap_n / 1000.0,
            gap_after_n: gap_n,
            rmse_after_n: gap_n,
            shrink: 0.6,
            random_allowance: 0.0,
            t_over_first: 4.0,
            params: BTreeMap::new(),
            fitted: None,
            units_sq,
        }
    }

    /// Units' gap² (N²) scattered ±10 % around `gap_n`² over eight units.
    fn units(gap_n: f64) -> Vec<f64> {
        (0..8).map(|k| gap_n * gap_n * (0.9 + 0.2 * k as f64 / 7.0)).collect()
    }

    /// What a test's [`Scoring`] borrows besides its runs: the runs' weights, no noise
    /// cells, a base gap of 30 N over eight units (also the refit's), nothing aligned yet.
    struct ScoringParts {
        weights: HashMap<String, RunWeights>,
        noise_cells: BTreeMap<Cell, f64>,
        before: Scored,
        aligned: OnceLock<Aligned>,
    }

    impl ScoringParts {
        fn new(weights: HashMap<String, RunWeights>) -> ScoringParts {
            let before = Scored { units_sq: units(30.0), gap_n: 30.0, rmse_n: 30.0, random_sq: 0.0 };
            ScoringParts { weights, noise_cells: BTreeMap::new(), before, aligned: OnceLock::new() }
        }

        /// The scoring of `calib` and `held` against `refit`, force noise and noise floor
        /// 10 N, held-out peak `peak` (N), unfiltered.
        fn scoring<'a>(&'a self, refit: &'a Params, calib: &'a [&'a Run], held: &'a [&'a Run], peak: f64) -> Scoring<'a> {
            Scoring {
                refit,
                calib,
                held,
                weights: &self.weights,
                sigma: 10.0,
                peak,
                recording: Recording::default(),
                floor_n: 10.0,
                noise_cells: &self.noise_cells,
                before: &self.before,
                refit_units: &self.before.units_sq,
                aligned: &self.aligned,
            }
        }
    }

    /// The delay-first rule on a noise floor of 10 N and a candidates' floor of 20 N: the lag
    /// is the best candidate, the channel delay alone takes the gap to 18 N.
    fn delay_first_with(verdict: &str, cd_gap_n: f64, cd_significant: bool, pair_units: Vec<f64>) -> bool {
        let params = Params::default_tyre();
        let parts = ScoringParts::new(HashMap::new());
        let s = parts.scoring(&params, &[], &[], 1000.0);
        let results = vec![
            result(Candidate::RelaxationLag, 15.0, units(15.0), true),
            result(Candidate::ChannelDelay, cd_gap_n, units(cd_gap_n), cd_significant),
        ];
        delay_explains_first(verdict, &results, Some(&lag_with_delay(pair_units)), &s, 20.0)
    }

    /// On channels aligned for a delay (here 0: the exact rig's dry runs at 25.5 kN, three
    /// speeds), a lag that fits no better than the aligned laws alone is no tyre effect
    /// beside the delay: `aligned_fit` refuses it (clean runs, and runs with a drag but no
    /// lag), while the drag the runs carry is fitted.
    #[test]
    fn an_aligned_tyre_effect_that_keeps_the_laws_alone_is_refused() {
        use crate::candidates::tests::{dry_at_three_speeds, with_drag};
        let truth = Params::default_tyre();
        let clean = dry_at_three_speeds(&truth);
        let dragged = with_drag(&clean, 0.008);
        let weights: HashMap<String, RunWeights> = clean.runs.iter().map(|r| (r.name.clone(), RunWeights::white(10.0, r.len()))).collect();
        for (campaign, drag) in [(&clean, false), (&dragged, true)] {
            let runs: Vec<&Run> = campaign.runs.iter().collect();
            let parts = ScoringParts::new(weights.clone());
            let s = parts.scoring(&truth, &runs, &runs, 10_000.0);
            let lag = aligned_fit(&[Candidate::RelaxationLag], 0.0, &s);
            let lengths = lag.as_ref().map(|(p, _)| (p.dynamics.relaxation_length_m, p.effects.relaxation_lag.length_m));
            assert!(lengths.as_ref().is_err_and(|e| e.contains("nothing better than the laws alone")), "drag {drag}: {lengths:?}");
            let rr = aligned_fit(&[Candidate::RollingResistance], 0.0, &s);
            if drag {
                let (p, _) = rr.expect("the drag is fitted");
                assert!((p.effects.rolling_resistance.coefficient - 0.008).abs() < 1e-3, "{:?}", p.effects.rolling_resistance);
            }
        }
    }

    /// A campaign of one run in each of the scenarios `names` (runs `<scenario>/1`).
    fn campaign_of(names: &[&str]) -> Campaign {
        let runs = names
            .iter()
            .map(|n| {
                let mut r = Run::new(&format!("{n}/1"), n);
                r.push(qualityrail_campaign::Sample { time_s: 0.0, slip: 0.0, load_n: 20_000.0, speed_mps: 2.0, wetness: 0.0, force_n: 0.0 });
                r
            })
            .collect();
        Campaign { source: "c.csv".into(), runs, scenario_column: true, ..Default::default() }
    }

    #[test]
    fn the_split_keeps_the_hold_outs_order_and_the_campaigns_for_calibration() {
        let c = campaign_of(&["a", "b", "c", "d"]);
        let held = ["d".to_string(), "b".to_string()];
        let s = Split::of(&c, Some(&held)).unwrap();
        let names = |runs: &[&Run]| runs.iter().map(|r| r.scenario.clone()).collect::<Vec<_>>();
        assert_eq!(names(&s.held), ["d", "b"]);
        assert_eq!(names(&s.calib), ["a", "c"]);
        assert_eq!(s.calibration, ["a", "c"]);
        assert_eq!(s.holdout, held);
        let e = |holdout: &[&str]| Split::of(&c, Some(&holdout.iter().map(|h| h.to_string()).collect::<Vec<_>>())).err().unwrap();
        assert!(e(&[]).starts_with("c.csv: no held-out scenarios"), "{}", e(&[]));
        assert!(e(&["a", "b", "c", "d"]).contains("nothing is left to calibrate on"));
        assert!(e(&["z"]).contains('z'), "{}", e(&["z"]));
    }

    #[test]
    fn a_gap_above_twice_the_floor_is_never_within_it() {
        let b = |gap_n: f64, gap_t: f64, noise_t: f64| Baseline {
            model: Model::new(Params::default_tyre()).unwrap(),
            weights: HashMap::new(),
            recording: Recording::default(),
            floor_n: 10.0,
            noise_cells: BTreeMap::new(),
            peak: 1000.0,
            before: Scored { units_sq: units(gap_n), gap_n, rmse_n: gap_n, random_sq: 0.0 },
            verdict_floor_n: 20.0,
            gap_t,
            noise_t,
            repeat: RepeatScatter::default(),
            repeat_floor_n: 0.0,
        };
        assert!(b(30.0, 1.0, 1.0).within_floor() && b(20.0, 1.0, 1.0).within_noise());
        // Not significantly above: still never within past MAX_NONE_RATIO × the floor.
        assert!(!b(41.0, 1.0, 1.0).within_floor() && !b(21.0, 1.0, 1.0).within_noise());
        // Significantly above, however small.
        assert!(!b(25.0, 3.0, 1.0).within_floor() && !b(15.0, 1.0, 3.0).within_noise());
        assert_eq!(b(30.0, 1.0, 1.0).gap_ratio(), 1.5);
    }

    #[test]
    fn the_repeat_allowance_grows_with_the_spread_and_is_0_without_one() {
        let model = Model::new(Params::default_tyre()).unwrap();
        // One braking: 2 s of free rolling, a 1 s ramp to lock, 2 s at lock, 2 s free.
        let mut run = Run::new("s/1", "s");
        for i in 0..3500 {
            let t = i as f64 * 0.002;
            let slip = if t < 2.0 { 0.0 } else if t < 3.0 { -(t - 2.0) } else if t < 5.0 { -1.0 } else { 0.0 };
            run.push(qualityrail_campaign::Sample { time_s: t, slip, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0, force_n: 0.0 });
        }
        let held = [&run];
        let w = [RunWeights::white(50.0, run.len())];
        let by_name: HashMap<String, RunWeights> = [(run.name.clone(), w[0].clone())].into();
        let floor_n = noise_floor(&held, &w);
        let spread = |sigma_rel: f64| repeat_allowance_n(&held, &by_name, &[1], &model, RepeatScatter { sigma_rel, ratio: 10.0, dof: 10 }, floor_n);
        assert_eq!(spread(0.0), 0.0);
        let (a, b) = (spread(0.005), spread(0.01));
        assert!(a > 0.0 && b > 1.5 * a, "allowances {a} {b} N");
        // Mostly the low band's mean square of 1 % of the locked force over the run's samples.
        let locked = model.steady(&qualityrail_model::Operating { slip: -1.0, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0 }).force_n.abs();
        assert!(b < 0.01 * locked, "{b} N against 1 % of {locked} N");

        // Three repeats, each taken at their common level: what is left of a spread σ is
        // the mean's, σ/√3 per run — the allowance of σ/√3 on each run alone.
        let copies = |scenario: &dyn Fn(usize) -> String| -> Vec<Run> {
            (1..=3)
                .map(|k| {
                    let mut r = run.clone();
                    r.name = format!("s/{k}");
                    r.scenario = scenario(k);
                    r
                })
                .collect()
        };
        let (repeats, singles) = (copies(&|_| "s".to_string()), copies(&|k| format!("s{k}")));
        let w: Vec<RunWeights> = repeats.iter().map(|r| RunWeights::white(50.0, r.len())).collect();
        let by_name: HashMap<String, RunWeights> = repeats.iter().zip(&w).map(|(r, w)| (r.name.clone(), w.clone())).collect();
        let held: Vec<&Run> = repeats.iter().collect();
        assert_eq!(crate::noise::lock_group_sizes(&held, &model, &by_name), vec![3; 3], "one scenario's three locking runs");
        assert_eq!(crate::noise::lock_group_sizes(&singles.iter().collect::<Vec<_>>(), &model, &by_name), vec![1; 3], "three scenarios");
        let floor_n = noise_floor(&held, &w);
        let together = repeat_allowance_n(&held, &by_name, &[3; 3], &model, RepeatScatter { sigma_rel: 0.01, ratio: 10.0, dof: 10 }, floor_n);
        let alone = repeat_allowance_n(&held, &by_name, &[1; 3], &model, RepeatScatter { sigma_rel: 0.01 / 3f64.sqrt(), ratio: 10.0, dof: 10 }, floor_n);
        assert!(together > 0.0 && (together - alone).abs() < 1e-9 * alone, "{together} N against {alone} N");
    }

    /// Taken at their repeats' level, three held-out repeats whose force is the model's
    /// times 1.01 ± 2 % score as three at the common 1.01 alone: the run-to-run level leaves
    /// the gap, the common level stays.
    #[test]
    fn at_their_repeats_level_the_runs_keep_only_the_common_level() {
        let model = Model::new(Params::default_tyre()).unwrap();
        let template = {
            let mut run = Run::new("s/0", "s");
            for i in 0..3500 {
                let t = i as f64 * 0.002;
                let slip = if t < 2.0 { 0.0 } else if t < 3.0 { -(t - 2.0) } else if t < 5.0 { -1.0 } else { 0.0 };
                run.push(qualityrail_campaign::Sample { time_s: t, slip, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0, force_n: 0.0 });
            }
            run
        };
        let model_n = predict(&model, &template).smooth_n;
        let repeats = |scales: [f64; 3]| -> Vec<Run> {
            scales
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    let mut r = template.clone();
                    r.name = format!("s/{k}");
                    r.force_n = model_n.iter().map(|m| c * m).collect();
                    r
                })
                .collect()
        };
        let scattered = repeats([1.03, 1.01, 0.99]);
        let common = repeats([1.01; 3]);
        let weights: HashMap<String, RunWeights> = scattered.iter().map(|r| (r.name.clone(), RunWeights::white(50.0, r.len()))).collect();
        let cells = BTreeMap::new();
        let gap = |runs: &[Run], repeat_levels: bool| score(&model, &runs.iter().collect::<Vec<_>>(), Recording { response: None, repeat_levels }, &weights, &cells).gap_n;
        let (levels, as_they_are, reference) = (gap(&scattered, true), gap(&scattered, false), gap(&common, false));
        assert!(reference > 0.0 && (levels / reference - 1.0).abs() < 1e-9, "at their level {levels} N, the common level alone {reference} N");
        assert!(as_they_are > 1.5 * reference, "as recorded {as_they_are} N");
        assert!((gap(&common, true) / reference - 1.0).abs() < 1e-12, "repeats that agree are left as they are");
    }

    #[test]
    fn the_verdict_floor_adds_the_allowances_in_quadrature() {
        assert_eq!(verdict_floor(3.0, 4.0, 0.0), 5.0);
        assert_eq!(verdict_floor(3.0, 0.0, 4.0 / FORM_ALLOWANCE), 5.0);
        assert!((verdict_floor(1.0, 2.0, 2.0 / FORM_ALLOWANCE) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn the_verdict_rules_in_order() {
        let lag = Some(Candidate::RelaxationLag);
        let pair = lag_with_delay(units(12.0));
        let mut tyre_pair = lag_with_delay(units(12.0));
        tyre_pair.effects = [Candidate::Thermal, Candidate::RelaxationLag];
        let v = |within_noise, within_floor, best, best_explains, pair: Option<&PairResult>, pair_explains| verdict_of(within_noise, within_floor, best, best_explains, pair, pair_explains);
        // Within the noise floor nothing is named, whatever explains.
        assert_eq!(v(true, false, lag, true, Some(&pair), true), "none");
        // Within the verdict floor only what explains is named.
        assert_eq!(v(false, true, lag, false, Some(&pair), true), "none");
        assert_eq!(v(false, true, lag, true, None, false), "relaxation_lag");
        // A passing pair with the delay names its tyre effect, even where the best does not explain.
        assert_eq!(v(false, false, Some(Candidate::Thermal), false, Some(&pair), true), "relaxation_lag");
        // A passing pair of tyre effects names the best (its first), as does the best alone.
        assert_eq!(v(false, false, Some(Candidate::Thermal), false, Some(&tyre_pair), true), "thermal");
        assert_eq!(v(false, false, lag, true, Some(&pair), false), "relaxation_lag");
        // Nothing explains a gap above the floor.
        assert_eq!(v(false, false, lag, false, Some(&pair), false), "unexplained");
        assert_eq!(v(false, false, None, false, None, false), "unexplained");
    }

    #[test]
    fn a_lag_that_does_not_explain_the_aligned_channels_gives_way_to_the_delay() {
        // Aligned, the lag takes 18 N to 17 N: not significant, a fraction of the excess.
        assert!(delay_first_with("relaxation_lag", 18.0, true, units(17.0)));
    }

    #[test]
    fn a_lag_that_explains_the_aligned_channels_is_kept() {
        // Aligned, the lag takes 18 N to 11 N (excess 15 N → 4.6 N), every unit lower.
        assert!(!delay_first_with("relaxation_lag", 18.0, true, units(11.0)));
    }

    #[test]
    fn a_delay_that_leaves_a_gap_above_the_floor_or_is_not_significant_changes_nothing() {
        assert!(!delay_first_with("relaxation_lag", 30.0, true, units(17.0)));
        assert!(!delay_first_with("relaxation_lag", 18.0, false, units(17.0)));
        assert!(!delay_first_with("none", 18.0, true, units(17.0)));
        assert!(!delay_first_with("unexplained", 18.0, true, units(17.0)));
    }

    /// A candidate with shrink `shrink` leaving `gap_n` (N) of a base gap of 26 N, against a
    /// candidates' floor of 20 N.
    fn explains_with(effect: Candidate, shrink: f64, gap_n: f64, significant: bool) -> bool {
        let r = CandidateResult { shrink, ..result(effect, gap_n, units(gap_n), significant) };
        explains(&r, 26.0, 20.0)
    }

    #[test]
    fn an_effect_explains_by_its_shrink_or_by_leaving_only_the_form_allowance() {
        assert!(explains_with(Candidate::Thermal, 0.6, 25.0, true));
        // A third of the excess over the noise, but what is left is within the candidates' floor.
        assert!(explains_with(Candidate::Thermal, 0.3, 19.0, true));
        assert!(!explains_with(Candidate::Thermal, 0.3, 21.0, true));
        assert!(!explains_with(Candidate::Thermal, 0.6, 19.0, false));
        // The recording's delay needs its shrink.
        assert!(!explains_with(Candidate::ChannelDelay, 0.3, 19.0, true));
        assert!(explains_with(Candidate::ChannelDelay, 0.6, 19.0, true));
        // A base gap already within the candidates' floor needs the shrink too.
        let r = CandidateResult { shrink: 0.3, ..result(Candidate::Thermal, 17.0, units(17.0), true) };
        assert!(!explains(&r, 19.0, 20.0));
    }

    /// A candidate with shrink `shrink`, t statistics `t` on the gap² differences and `t_log`
    /// on the log gap², against a base gap `gap_ratio` times the candidates' floor.
    fn significant_with(shrink: f64, t: f64, t_log: f64, gap_ratio: f64) -> bool {
        let r = CandidateResult { shrink, t_statistic: t, t_over_refit: t, t_log_ratio: [t_log; 2], ..result(Candidate::RelaxationLag, 10.0, units(10.0), false) };
        significant(&r, gap_ratio)
    }

    #[test]
    fn a_gap_carried_by_a_few_units_is_judged_on_the_log_ratios() {
        assert!(significant_with(0.3, 3.5, 0.0, 1.5));
        assert!(!significant_with(0.1, 3.5, 9.0, 1.5));
        // Most of a gap far above the floor removed, every unit better, a few much better.
        assert!(significant_with(0.93, 2.6, 8.0, 30.0));
        // Not where the gap is small or the shrink partial, nor without consistent units.
        assert!(!significant_with(0.93, 2.6, 8.0, 1.8));
        assert!(!significant_with(0.4, 2.6, 8.0, 30.0));
        assert!(!significant_with(0.93, 2.6, 2.0, 30.0));
    }

    #[test]
    fn only_the_lag_gives_way_to_the_delay() {
        // The other effects do not mimic a delay: the pair rule decides for them.
        assert!(!delay_first_with("asymmetry", 18.0, true, units(17.0)));
        assert!(!delay_first_with("channel_delay", 18.0, true, units(17.0)));
    }
}
