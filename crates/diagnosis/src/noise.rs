//! The measurement noise of every run, as the gap metric needs it.
//!
//! A measured run's residual r = F − M(s') holds the force channel's noise σ_F and the
//! slip channel's noise σ_s seen through the curve's slope: M(s') − M(s) ≈ (∂F/∂s)·e_s.
//! Where the curve is steep (near zero slip, 2·y1/x1·Fz ≈ 8·Fz per unit slip) this slip
//! part dominates: σ_s = 0.003 at 25 kN gives 600 N against a force noise of 150 N.
//!
//! The metric therefore works on the residual *whitened* per sample to the run's force
//! noise level: r̃ᵢ = gᵢ·rᵢ with gᵢ = σ_F/√(σ_F² + (∂F/∂s)ᵢ²·σ_s²) ≤ 1, the slope that of
//! the base model at the sample. An exact model leaves noise of variance σ_F² in r̃ at
//! every sample, so the floor and the high-band noise power are those of white noise of
//! σ_F (the run's own, which grows with the load where the load cell's noise does), and
//! a systematic error counts where the data can show it (at lock, past the peak) rather
//! than where slip noise hides it. The gains are fixed per run from the base model, so
//! every candidate is scored with the same weights. The floor is computed from noise
//! realised the same way (white force noise, slip noise white or AR(1) with the lag-1
//! correlation measured in free rolling), so a low-passed slip noise is in it too.
//!
//! Each run's σ_F, σ_s, slip offset and slip-noise colour come from its own free rolling
//! ([`qualityrail_fit::noise`]); a run without enough free rolling gets the median force
//! noise of the others, no slip noise, and a note.
//!
//! Repeats of one test do not agree to within the force noise alone on a real rig: the
//! rail's friction level changes from run to run (contamination, moisture), and a load
//! channel that wanders slowly puts the model force, computed from the recorded load, off
//! by μ·δFz while the wheel carries force. Both scale a run's force as a whole, an error
//! that free rolling (μ ≈ 0) does not show and that no tyre effect the model could carry
//! predicts. Its size comes from the repeats themselves ([`RepeatScatter::estimate`]): each
//! run's least-squares force scale against the base model at lock, and the spread of those scales
//! between the repeats of one scenario and direction beyond what the force noise gives
//! them. Where that spread is significant, every held-out score takes each run at its
//! repeats' level ([`repeat_scale_deviations`]: the model force scaled by the run's scale
//! deviation from the mean of its held-out repeats), and the verdict's floor gets a repeat
//! allowance: the floor of noise that carries, per run, a constant relative force error of
//! what that leaves of the spread — its RMS over √n for a run among n locking held-out runs
//! of its scenario and direction ([`lock_group_sizes`]) — beyond the noise floor; otherwise
//! nothing changes.

use std::collections::HashMap;

use qualityrail_campaign::Run;
use qualityrail_fit::noise::{estimate_runs, NoiseError, RunNoise};
use qualityrail_model::Model;

use crate::series::operating;

/// The noise of one run for the metric.
#[derive(Clone, Debug, PartialEq)]
pub struct RunWeights {
    /// Force-channel noise σ_F (N): the level of the whitened residual's noise.
    pub sigma_n: f64,
    /// Slip-channel noise σ_s (1).
    pub slip_sigma: f64,
    /// Lag-1 correlation of the slip noise (1): 0 white, > 0 low-passed (AR(1)).
    pub slip_ar: f64,
    /// Per sample, the slope ∂F/∂s of the base model (N).
    pub slope_n: Vec<f64>,
    /// Per sample, the force noise σ_F,i (N) where it grows with the force
    /// ([`NoiseModel::force_rel`]): √(σ_F² + (r·Fᵢ)²), Fᵢ the base model's force; empty
    /// where it is σ_F at every sample.
    pub force_sigma_n: Vec<f64>,
    /// Per sample, the whitening gain gᵢ (1).
    pub gain: Vec<f64>,
    /// RMS of the constant force scale error the floor's noise carries for this run (1):
    /// what is left of the repeats' spread ([`RepeatScatter`]) once the run is taken at its
    /// repeats' level; 0 without a significant spread.
    pub scale_sigma: f64,
    /// Per sample, the base model's force (N) that error scales; empty when `scale_sigma`
    /// is 0.
    pub scale_force_n: Vec<f64>,
}

impl RunWeights {
    /// White force noise σ (N) and an exactly recorded slip: every gain 1.
    pub fn white(sigma_n: f64, samples: usize) -> RunWeights {
        RunWeights { sigma_n, slip_sigma: 0.0, slip_ar: 0.0, slope_n: vec![0.0; samples], force_sigma_n: Vec::new(), gain: vec![1.0; samples], scale_sigma: 0.0, scale_force_n: Vec::new() }
    }

    /// The weights of `run` with force noise σ_F (N), slip noise σ_s (1) of lag-1
    /// correlation `slip_ar`, gains from the slopes of `base` along the run.
    pub fn of(run: &Run, base: &Model, sigma_n: f64, slip_sigma: f64, slip_ar: f64) -> RunWeights {
        RunWeights::with_force_rel(run, base, sigma_n, 0.0, slip_sigma, slip_ar)
    }

    /// [`RunWeights::of`] with a force noise that grows with the force, σ_F,i² = σ_F² +
    /// (`force_rel`·Fᵢ)² at the base model's force Fᵢ (N; `force_rel` 1): the gains
    /// gᵢ = σ_F/√(σ_F,i² + (∂F/∂s)ᵢ²·σ_s²) whiten the residual to σ_F at every sample.
    pub fn with_force_rel(run: &Run, base: &Model, sigma_n: f64, force_rel: f64, slip_sigma: f64, slip_ar: f64) -> RunWeights {
        // The per-sample force noise only where it grows with the force: elsewhere σ_F
        // holds at every sample.
        let mut force_sigma_n = Vec::new();
        let slope_n: Vec<f64> = (0..run.len())
            .map(|i| {
                let out = base.steady(&operating(run, i));
                if force_rel > 0.0 {
                    force_sigma_n.push((sigma_n * sigma_n + (force_rel * out.force_n).powi(2)).sqrt());
                }
                out.slip_stiffness_n
            })
            .collect();
        let s2 = sigma_n * sigma_n;
        let gain = slope_n
            .iter()
            .enumerate()
            .map(|(i, k)| {
                let f2 = force_sigma_n.get(i).map_or(s2, |f| f * f);
                if s2 > 0.0 { (s2 / (f2 + k * k * slip_sigma * slip_sigma)).sqrt() } else { 1.0 }
            })
            .collect();
        RunWeights { sigma_n, slip_sigma, slip_ar, slope_n, force_sigma_n, gain, scale_sigma: 0.0, scale_force_n: Vec::new() }
    }

    /// The force noise σ_F,i (N) at sample `i`.
    pub fn force_sigma_at(&self, i: usize) -> f64 {
        self.force_sigma_n.get(i).copied().unwrap_or(self.sigma_n)
    }

    /// These weights with a force scale error of RMS `scale_sigma` (1) along `run`
    /// against `base` (unchanged for 0).
    pub fn with_scale_error(mut self, run: &Run, base: &Model, scale_sigma: f64) -> RunWeights {
        if scale_sigma > 0.0 {
            self.scale_sigma = scale_sigma;
            self.scale_force_n = (0..run.len()).map(|i| base.steady(&operating(run, i)).force_n).collect();
        }
        self
    }
}

/// Smallest |slip| of the samples a run's force scale is measured on (1): the locked
/// wheel, where the force is steady. On the whole run an unmodelled effect whose share
/// of the force depends on the ramp (a relaxation lag under the repeats' different ramp
/// rates) spreads the scales as much as the friction level does: 3 % against 0.2 % at
/// lock on a `realistic` lag campaign (seed 1), while a wandering load channel or the
/// second generator's clean campaigns show the same spread either way.
pub const LOCKED_SLIP: f64 = 0.9;

/// t-like threshold of the repeats' force-scale spread for it to count (1): its variance
/// ratio to what the force noise gives must exceed 1 + this × √(2/dof), the ratio's
/// standard error for scales of equal variance. With unequal variances (wet and dry, short
/// and long locks) the effective dof are fewer and the χ² is skewed, so noise alone passes
/// more often than 3σ suggests (about 0.5 % at 40 dof), with a small spread; an
/// inverse-variance (Cochran's Q) gate would be exact and is not built. The scales'
/// variances assume white force noise at the free-rolling level (see [`run_scale`]).
pub const SCATTER_SIGNIFICANT: f64 = 3.0;

/// The spread of the runs' force scale between repeats of one scenario and direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RepeatScatter {
    /// RMS of the scale's spread beyond the force noise's (1, relative to the force); 0
    /// when the spread is not significant.
    pub sigma_rel: f64,
    /// The scales' variance about their group means over what the force noise gives them
    /// (1): about 1 when the repeats agree to within the noise.
    pub ratio: f64,
    /// Degrees of freedom of the spread: Σ over groups (repeats − 1).
    pub dof: usize,
}

/// The least-squares force scale of `run` against the model force `model_n` (N per
/// sample) on the residual whitened by `w`, and that scale's variance from the force
/// noise (1, 1); `None` for a run without model force.
pub fn run_scale(run: &Run, model_n: &[f64], w: &RunWeights) -> Option<(f64, f64)> {
    let (mut a, mut b) = (0.0, 0.0);
    for ((f, m), g) in run.force_n.iter().zip(model_n).zip(&w.gain) {
        let (mg, rg) = (m * g, (f - m) * g);
        a += mg * mg;
        b += mg * rg;
    }
    (a > 0.0 && a.is_finite() && b.is_finite()).then(|| (b / a, w.sigma_n * w.sigma_n / a))
}

impl RepeatScatter {
    /// The spread of the scales `(group, scale, variance)` ([`run_scale`]) within their
    /// groups (a scenario and a direction; groups of one run are left out): with S the
    /// sum of squared deviations from each group's mean and E its expectation from the
    /// variances alone, ratio = S/E and, where ratio > 1 + [`SCATTER_SIGNIFICANT`]·√(2/dof),
    /// σ² = (S − E)/dof.
    pub fn of_scales(scales: &[(String, f64, f64)]) -> RepeatScatter {
        let mut groups: std::collections::BTreeMap<&str, Vec<(f64, f64)>> = Default::default();
        for (g, e, v) in scales {
            groups.entry(g.as_str()).or_default().push((*e, *v));
        }
        let (mut s_sum, mut e_sum, mut dof) = (0.0, 0.0, 0usize);
        for runs in groups.values().filter(|r| r.len() >= 2) {
            let n = runs.len() as f64;
            let mean = runs.iter().map(|r| r.0).sum::<f64>() / n;
            let var_sum: f64 = runs.iter().map(|r| r.1).sum();
            for (e, v) in runs {
                s_sum += (e - mean).powi(2);
                // E (εᵣ − ε̄)² = vᵣ·(1 − 2/n) + Σv/n² for independent scales.
                e_sum += v * (1.0 - 2.0 / n) + var_sum / (n * n);
            }
            dof += runs.len() - 1;
        }
        if dof == 0 || e_sum.is_nan() || e_sum <= 0.0 || !s_sum.is_finite() {
            return RepeatScatter { sigma_rel: 0.0, ratio: 1.0, dof };
        }
        let ratio = s_sum / e_sum;
        let significant = ratio > 1.0 + SCATTER_SIGNIFICANT * (2.0 / dof as f64).sqrt();
        let sigma_rel = if significant { ((s_sum - e_sum) / dof as f64).sqrt() } else { 0.0 };
        RepeatScatter { sigma_rel, ratio, dof }
    }

    /// The spread of `runs`' force scales against `base` with their `weights` (by run
    /// name), on the samples at lock (|s| ≥ [`LOCKED_SLIP`]; runs that never lock are left
    /// out), grouped by scenario and the sign of the model force (braking, driving).
    pub fn estimate(runs: &[&Run], base: &Model, weights: &HashMap<String, RunWeights>) -> RepeatScatter {
        let scales: Vec<(String, f64, f64)> = runs
            .iter()
            .filter_map(|run| lock_scale(run, |i| base.steady(&operating(run, i)).force_n, weights.get(&run.name)?))
            .collect();
        RepeatScatter::of_scales(&scales)
    }
}

/// The force scale of `run` at lock (|s| ≥ [`LOCKED_SLIP`]) against the model force
/// `model_n(i)` (N) at sample i, with its group (`scenario/brake` or `scenario/drive`,
/// from the sign of the model force there) and its variance ([`run_scale`]); `None` for a
/// run that never locks.
fn lock_scale(run: &Run, model_n: impl Fn(usize) -> f64, w: &RunWeights) -> Option<(String, f64, f64)> {
    let at_lock: Vec<f64> = (0..run.len()).map(|i| if run.slip[i].abs() >= LOCKED_SLIP { model_n(i) } else { 0.0 }).collect();
    let direction = if at_lock.iter().sum::<f64>() < 0.0 { "brake" } else { "drive" };
    let (e, v) = run_scale(run, &at_lock, w)?;
    Some((format!("{}/{direction}", run.scenario), e, v))
}

/// Each run's force scale at lock against its model force `model_n[k]` (N per sample of
/// `runs[k]`) less the mean scale of the runs of its group (a scenario and a direction,
/// as [`RepeatScatter::estimate`] groups them, among `runs`) (1): the part of a run's force
/// level its repeats do not share, which a wandering load channel or a run-to-run friction
/// level gives and no tyre effect carries. 0 for a run that never locks or that is alone
/// in its group; at most ±[`REPEAT_LEVEL_MAX`]. A run's residual against its model force
/// scaled by 1 + this keeps its group's common level, which the laws and the effects
/// predict.
pub fn repeat_scale_deviations(runs: &[&Run], model_n: &[&[f64]], weights: &HashMap<String, RunWeights>) -> Vec<f64> {
    let scales: Vec<Option<(String, f64, f64)>> = runs
        .iter()
        .zip(model_n)
        .map(|(run, m)| lock_scale(run, |i| m[i], weights.get(&run.name)?))
        .collect();
    let groups = group_totals(&scales);
    scales
        .iter()
        .map(|s| match s {
            Some((g, e, _)) => match groups[g.as_str()] {
                (sum, n) if n >= 2 => (e - sum / n as f64).clamp(-REPEAT_LEVEL_MAX, REPEAT_LEVEL_MAX),
                _ => 0.0,
            },
            None => 0.0,
        })
        .collect()
}

/// Largest force-scale deviation of a run from its repeats' level that is taken out (1):
/// the spreads measured are 0.2–1.7 % RMS; a deviation of 10 % is no run-to-run level but a
/// scored model with hardly any force at lock, whose scale against the data is unbounded.
pub const REPEAT_LEVEL_MAX: f64 = 0.1;

/// The number of runs of each run's group among `runs` that lock (as
/// [`repeat_scale_deviations`] groups them, against `base`), 1 for a run that never locks:
/// a scale error of RMS σ per run leaves σ/√n in a group of n once each run's deviation
/// from the group's mean is taken out.
pub fn lock_group_sizes(runs: &[&Run], base: &Model, weights: &HashMap<String, RunWeights>) -> Vec<usize> {
    let scales: Vec<Option<(String, f64, f64)>> = runs
        .iter()
        .map(|run| lock_scale(run, |i| base.steady(&operating(run, i)).force_n, weights.get(&run.name)?))
        .collect();
    let groups = group_totals(&scales);
    scales.iter().map(|s| s.as_ref().map_or(1, |(g, _, _)| groups[g.as_str()].1)).collect()
}

/// Per group of the lock scales `scales` ([`lock_scale`]; `None` = a run that never locks,
/// left out), the sum of its scales and its number of runs.
fn group_totals(scales: &[Option<(String, f64, f64)>]) -> HashMap<&str, (f64, usize)> {
    let mut groups: HashMap<&str, (f64, usize)> = HashMap::new();
    for (g, e, _) in scales.iter().flatten() {
        let x = groups.entry(g.as_str()).or_insert((0.0, 0));
        x.0 += e;
        x.1 += 1;
    }
    groups
}

/// The measurement noise of a campaign's runs (by run name) and what could not be
/// estimated.
#[derive(Clone, Debug, Default)]
pub struct NoiseModel {
    /// Per run name, its free-rolling estimate (`None`: not estimable).
    pub runs: HashMap<String, Option<RunNoise>>,
    /// Median force noise over the estimated runs (N): the fallback.
    pub median_sigma_n: f64,
    /// Smallest and largest per-run force noise (N).
    pub sigma_range_n: [f64; 2],
    /// Median slip noise over the estimated runs (1): of their raw estimates where the
    /// campaign's slip is noisy ([`NoiseModel::slip_noisy`]), else of the noise they
    /// reckon with (0 for a run whose slip counts as exact).
    pub median_slip_sigma: f64,
    /// Whether the campaign's slip channel is noisy: the median of the runs' own slip
    /// noise estimates is at least [`MIN_CAMPAIGN_SLIP_SIGMA`]. Then every run reckons with
    /// the median, also one whose own estimate falls below the fit's exact-slip threshold
    /// (`qualityrail_fit::noise::EXACT_SLIP_SIGMA`): one sensor's noise does not come and
    /// go between runs.
    pub slip_noisy: bool,
    /// The force noise as a function of the load: σ_F² = a + b·Fz² (a in N², b in 1),
    /// fitted to every run's estimate, so that each run's σ_F carries the whole campaign's
    /// precision (a constant load-cell noise gives b = 0, a noise proportional to the load
    /// a = 0). `None` with fewer than 3 estimates (then each run keeps its own).
    pub load_law: Option<[f64; 2]>,
    /// Median lag-1 correlation of the slip noise over the estimated runs (1).
    pub median_slip_ar: f64,
    /// The force noise's part proportional to the force (1): σ_F,i² = σ_F² + (r·Fᵢ)², from
    /// the held locks' noise against free rolling's ([`proportional_force_noise`]); 0 where
    /// the force noise does not grow with the force.
    pub force_rel: f64,
    /// Messages for the runs without an estimate.
    pub notes: Vec<String>,
    /// The runs without an estimate of their own that carry their scenario's
    /// ([`qualityrail_fit::noise::borrow_within_scenarios`]); not counted in the medians
    /// and the load law.
    pub borrowed: Vec<String>,
}

/// Least median of the runs' own slip noise estimates (1) for a campaign's slip channel to
/// count as noisy in every run ([`NoiseModel::slip_noisy`]). An exact recording's free
/// rolling gives 0 in most runs (the wheel's settling after a lagged release 3.9–5.8·10⁻⁴
/// in one or two runs of sixty: the median is 0); the noisy recorders of ours and of the
/// independent generators give 8·10⁻⁴ and more in every run, but a sensor of
/// 4.4–6.2·10⁻⁴ over the runs (the fourth generator's G) had half its runs taken as exact by
/// the fit's threshold of 5·10⁻⁴, their slip noise through the steep initial slope (≈ 100 N
/// against a force noise of 137 N) counted as a gap.
pub const MIN_CAMPAIGN_SLIP_SIGMA: f64 = 2e-4;

/// Least squares of σ² = a + b·L² over the points (L load N, σ N), a, b ≥ 0 (the
/// better of the one-term fits where the two-term one has a negative coefficient);
/// `None` with fewer than 3 points.
pub fn fit_load_law(points: &[(f64, f64)]) -> Option<[f64; 2]> {
    if points.len() < 3 {
        return None;
    }
    let (mut n, mut sx, mut sxx, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(l, s) in points {
        let (x, y) = (l * l, s * s);
        n += 1.0;
        sx += x;
        sxx += x * x;
        sy += y;
        sxy += x * y;
    }
    let det = n * sxx - sx * sx;
    if det > 0.0 {
        let b = (n * sxy - sx * sy) / det;
        let a = (sy - b * sx) / n;
        if a >= 0.0 && b >= 0.0 {
            return Some([a, b]);
        }
    }
    let sse = |a: f64, b: f64| points.iter().map(|&(l, s)| (s * s - a - b * l * l).powi(2)).sum::<f64>();
    let constant = [sy / n, 0.0];
    let proportional = [0.0, if sxx > 0.0 { (sxy / sxx).max(0.0) } else { 0.0 }];
    Some(if sse(constant[0], constant[1]) <= sse(proportional[0], proportional[1]) { constant } else { proportional })
}

/// Least |slip| of a held lock whose force noise [`proportional_force_noise`] measures (1).
pub const LOCK_NOISE_SLIP: f64 = 0.95;

/// Least length of a held lock for its force noise, after [`LOCK_NOISE_EDGE_S`] is cut off
/// both ends (s).
pub const LOCK_NOISE_MIN_S: f64 = 0.2;

/// Time cut off both ends of a held lock before its force noise is measured (s): the
/// lock-up's and the release's transients.
pub const LOCK_NOISE_EDGE_S: f64 = 0.05;

/// Least excess of the force noise's variance at lock over free rolling's, pooled over the
/// runs, for a noise proportional to the force to count (1, of free rolling's): the lock's
/// noise at least twice free rolling's, a proportional part at least the size of the
/// constant one. A judder's line passes the seventh differences hardly at all (one of 4 % of
/// the load at 25 Hz, sampled at 200 Hz, under 1 %), but the tails of a random judder's
/// spectrum do: our exact rig's judder (18 Hz, 1 Hz wide, 500 Hz) raised the locks' variance
/// by about 47 % in its runs, `realistic`'s Gaussian-envelope judder by 35–60 %; the fourth
/// generator's H (30 N + 0.5 % of |F|) raised it ninefold, its G (a constant noise) by 6–10 %.
pub const MIN_LOCK_NOISE_EXCESS: f64 = 1.0;

/// Least seventh differences at held locks over the campaign for
/// [`proportional_force_noise`] (a lock of n samples gives n − 7).
pub const MIN_LOCK_NOISE_SAMPLES: usize = 500;

/// Least seventh differences in a run's free rolling for its locks to count in
/// [`proportional_force_noise`].
pub const MIN_FREE_NOISE_DIFFERENCES: usize = 50;

/// Binomial weights of the seventh difference.
const SEVENTH: [f64; 8] = [-1.0, 7.0, -21.0, 35.0, -35.0, 21.0, -7.0, 1.0];

/// The variance of white noise's seventh differences per unit variance: C(14, 7).
const SEVENTH_WHITE: f64 = 3432.0;

/// Sum of the squared seventh differences of `x` and their count: white noise of variance
/// σ² gives 3432·σ² each; a course slow against the sample rate (a friction level, a load
/// oscillation) next to nothing, and an oscillation at an eighth of the sample rate (25 Hz
/// at 200 Hz) 6.8·10⁻⁶ of its variance per unit of the noise's — 0.6 % of the noise for a
/// judder of 1 kN against 150 N of noise. The differences over an isolated spike
/// ([`crate::spikes::isolated`] on `x` itself, steady where this is used) are left out: one
/// glitch of 15 kN at a lock would add 3432·(15 kN)² to the sum, as much as 10⁴ samples of
/// 150 N noise.
fn seventh_differences(x: &[f64]) -> (f64, usize) {
    let sigma = qualityrail_fit::noise::difference_sigma(x);
    let spikes = crate::spikes::isolated(x, &vec![sigma; x.len()], &vec![0.0; x.len()]);
    let (mut ss, mut count) = (0.0, 0usize);
    for (start, w) in x.windows(8).enumerate() {
        if spikes.iter().any(|&i| (start..start + 8).contains(&i)) {
            continue;
        }
        let d = w.iter().zip(SEVENTH).map(|(v, c)| v * c).sum::<f64>();
        ss += d * d;
        count += 1;
    }
    (ss, count)
}

/// The held locks of `run`: stretches of |slip| ≥ [`LOCK_NOISE_SLIP`] at least
/// [`LOCK_NOISE_MIN_S`] long once [`LOCK_NOISE_EDGE_S`] is cut off both ends (sample ranges).
fn held_locks(run: &Run) -> Vec<(usize, usize)> {
    if run.len() < 2 {
        return Vec::new();
    }
    let dt = crate::series::sample_step(run);
    let locked: Vec<bool> = run.slip.iter().map(|s| s.abs() >= LOCK_NOISE_SLIP).collect();
    qualityrail_fit::noise::stretches(&locked, (LOCK_NOISE_EDGE_S / dt).ceil() as usize, (LOCK_NOISE_MIN_S / dt).ceil() as usize)
}

/// The force noise's part proportional to the force, r (1), of `runs` with their
/// free-rolling estimates `noise`: a load cell or amplifier whose error grows with its
/// reading has more noise at a held lock, where the force is several kN and steady, than in
/// free rolling, where it is near 0 and [`RunNoise`] measures it. Both are measured by the
/// same estimator (the variance of the seventh differences, which passes white noise and
/// hardly any course slow against the sample rate, so that the gate's ratio of the two
/// does not depend on a colour they share), and r² = Σ nᵢ·(σ²_lock,i − σ²_free,i)·F̄ᵢ² /
/// Σ nᵢ·F̄ᵢ⁴ over the runs (nᵢ the lock's differences, F̄ᵢ² its mean square force), the
/// variances scaled as white noise's: a force noise coloured before it is recorded would
/// make r relative to that white-noise scale, not to σ_F's. 0 unless the pooled excess of
/// the lock's variance over free rolling's is at least [`MIN_LOCK_NOISE_EXCESS`] of free
/// rolling's over at least [`MIN_LOCK_NOISE_SAMPLES`] differences at held locks.
pub fn proportional_force_noise(runs: &[&Run], noise: &HashMap<String, Option<RunNoise>>) -> f64 {
    let (mut num, mut den, mut excess, mut free, mut samples) = (0.0, 0.0, 0.0, 0.0, 0usize);
    for run in runs {
        let Some(Some(n)) = noise.get(&run.name) else { continue };
        let (mut free_ss, mut free_n) = (0.0, 0usize);
        for &(a, b) in &n.stretches {
            let (ss, c) = seventh_differences(&run.force_n[a..b]);
            free_ss += ss;
            free_n += c;
        }
        let (mut lock_ss, mut lock_n, mut f2) = (0.0, 0usize, 0.0);
        for (a, b) in held_locks(run) {
            let (ss, c) = seventh_differences(&run.force_n[a..b]);
            lock_ss += ss;
            lock_n += c;
            f2 += run.force_n[a..b].iter().map(|f| f * f).sum::<f64>() / (b - a) as f64 * c as f64;
        }
        if free_n < MIN_FREE_NOISE_DIFFERENCES || lock_n == 0 {
            continue;
        }
        let (var_free, var_lock, f2) = (free_ss / (SEVENTH_WHITE * free_n as f64), lock_ss / (SEVENTH_WHITE * lock_n as f64), f2 / lock_n as f64);
        let w = lock_n as f64;
        num += w * (var_lock - var_free) * f2;
        den += w * f2 * f2;
        excess += w * (var_lock - var_free);
        free += w * var_free;
        samples += lock_n;
    }
    if samples < MIN_LOCK_NOISE_SAMPLES || den <= 0.0 || free <= 0.0 || excess < MIN_LOCK_NOISE_EXCESS * free || num <= 0.0 {
        return 0.0;
    }
    (num / den).sqrt()
}

impl NoiseModel {
    /// Estimates every run's noise from its free rolling. `None` if no run has an
    /// estimate (then the metric cannot be calibrated).
    pub fn estimate(runs: &[&Run]) -> Option<NoiseModel> {
        let mut out = NoiseModel::default();
        let mut sigmas = Vec::new();
        let mut slips = Vec::new();
        let mut raw_slips = Vec::new();
        let mut ars = Vec::new();
        let mut by_load = Vec::new();
        let estimates: Vec<Result<RunNoise, NoiseError>> = estimate_runs(runs);
        for (run, estimate) in runs.iter().zip(estimates) {
            match estimate {
                Ok(n) if n.borrowed => {
                    out.borrowed.push(run.name.clone());
                    out.runs.insert(run.name.clone(), Some(n));
                }
                Ok(n) => {
                    sigmas.push(n.force_sigma_n);
                    slips.push(n.effective_slip_sigma());
                    raw_slips.push(n.slip_sigma);
                    ars.push(n.slip_ar);
                    if let Some((load, _, _)) = run.nominal() {
                        by_load.push((load, n.force_sigma_n));
                    }
                    out.runs.insert(run.name.clone(), Some(n));
                }
                Err(e) => {
                    out.notes.push(e.0);
                    out.runs.insert(run.name.clone(), None);
                }
            }
        }
        if sigmas.is_empty() {
            return None;
        }
        sigmas.sort_by(f64::total_cmp);
        slips.sort_by(f64::total_cmp);
        out.median_sigma_n = sigmas[sigmas.len() / 2];
        out.sigma_range_n = [sigmas[0], sigmas[sigmas.len() - 1]];
        raw_slips.sort_by(f64::total_cmp);
        let median_raw = raw_slips[raw_slips.len() / 2];
        out.slip_noisy = median_raw >= MIN_CAMPAIGN_SLIP_SIGMA;
        out.median_slip_sigma = if out.slip_noisy { median_raw } else { slips[slips.len() / 2] };
        ars.sort_by(f64::total_cmp);
        out.median_slip_ar = ars[ars.len() / 2];
        out.load_law = fit_load_law(&by_load);
        out.force_rel = proportional_force_noise(runs, &out.runs);
        Some(out)
    }

    /// The force noise σ_F of `run` (N): the load law at its nominal load, `own` without
    /// a law.
    pub fn force_sigma(&self, run: &Run, own: f64) -> f64 {
        match (self.load_law, run.nominal()) {
            (Some([a, b]), Some((load, _, _))) if a + b * load * load > 0.0 => (a + b * load * load).sqrt(),
            _ => own,
        }
    }

    /// The slip noise the metric reckons with for a run whose own estimate is `n` (1):
    /// none where the run's slip counts as exact in a campaign whose slip is not noisy
    /// ([`NoiseModel::slip_noisy`]), else the median over the runs (the slip sensor's noise
    /// does not depend on the load), in true-slip units.
    fn slip_sigma(&self, n: &RunNoise) -> f64 {
        if !self.reckons_slip_noise(n) {
            0.0
        } else {
            self.median_slip_sigma / (1.0 + n.slip_offset)
        }
    }

    /// Whether a run whose own estimate is `n` reckons with slip noise: its own is above
    /// the exact-slip threshold, or the campaign's slip is noisy.
    fn reckons_slip_noise(&self, n: &RunNoise) -> bool {
        n.effective_slip_sigma() > 0.0 || self.slip_noisy
    }

    /// The slip offset ε of `run` (1), 0 without an estimate.
    pub fn slip_offset(&self, run: &Run) -> f64 {
        self.runs.get(&run.name).and_then(|n| n.as_ref()).map_or(0.0, |n| n.slip_offset)
    }

    /// A copy of `run` with its slip offset undone (s = (s' − ε)/(1 + ε)) and, within
    /// the free-rolling stretches its noise was measured on, the slip set to its true
    /// value there, 0: the wheel carries no torque, so the scatter of the recorded slip
    /// is the sensor's alone and must not reach the model's force.
    pub fn corrected(&self, run: &Run) -> Run {
        let mut out = run.clone();
        if let Some(Some(n)) = self.runs.get(&run.name) {
            for s in out.slip.iter_mut() {
                // On a noisy slip channel every offset is undone (`RunNoise::true_slip`
                // leaves a small one on a run whose own estimate counts as exact).
                *s = if self.slip_noisy { n.without_offset(*s) } else { n.true_slip(*s) };
            }
        }
        for &(a, b) in self.pinned_stretches(run) {
            out.slip[a..b].iter_mut().for_each(|s| *s = 0.0);
        }
        out
    }

    /// The free-rolling stretches of `run` (sample ranges) whose slip
    /// [`NoiseModel::corrected`] sets to its true value 0: those its noise was measured on,
    /// where it has slip noise to reckon with; none otherwise.
    fn pinned_stretches(&self, run: &Run) -> &[(usize, usize)] {
        match self.runs.get(&run.name) {
            Some(Some(n)) if self.reckons_slip_noise(n) => &n.stretches,
            _ => &[],
        }
    }

    /// The metric's weights for `run` against the base model `base`.
    pub fn weights(&self, run: &Run, base: &Model) -> RunWeights {
        match self.runs.get(&run.name).and_then(|n| n.as_ref()) {
            Some(n) => {
                let mut out = RunWeights::with_force_rel(run, base, self.force_sigma(run, n.force_sigma_n), self.force_rel, self.slip_sigma(n), self.median_slip_ar);
                for &(a, b) in self.pinned_stretches(run) {
                    out.gain[a..b].iter_mut().for_each(|g| *g = 1.0);
                    out.slope_n[a..b].iter_mut().for_each(|k| *k = 0.0);
                }
                out
            }
            None => RunWeights::with_force_rel(run, base, self.force_sigma(run, self.median_sigma_n), self.force_rel, 0.0, 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scales of `groups` groups of `repeats` runs, each of variance `var` (noise drawn from
    /// `rng`) and a between-repeat spread of RMS `spread`.
    fn scales(groups: usize, repeats: usize, var: f64, spread: f64, rng: &mut crate::metric::Normal) -> Vec<(String, f64, f64)> {
        let mut out = Vec::new();
        for g in 0..groups {
            let level = 0.05 * rng.sample();
            for _ in 0..repeats {
                out.push((format!("s{g}/brake"), level + var.sqrt() * rng.sample() + spread * rng.sample(), var));
            }
        }
        out
    }

    #[test]
    fn repeats_within_the_noise_show_no_scatter_and_a_spread_beyond_it_is_measured() {
        let mut rng = crate::metric::Normal::new(11);
        let mut false_scatter = 0;
        for _ in 0..50 {
            let r = RepeatScatter::of_scales(&scales(20, 3, 1e-6, 0.0, &mut rng));
            assert_eq!(r.dof, 40);
            assert!((r.ratio - 1.0).abs() < 0.8, "{r:?}");
            false_scatter += usize::from(r.sigma_rel > 0.0);
        }
        // The 3σ gate: well under 1 in 100 by chance with 40 degrees of freedom.
        assert!(false_scatter <= 2, "{false_scatter} of 50 noise-only campaigns had a scatter");
        let mut found = Vec::new();
        for _ in 0..50 {
            let r = RepeatScatter::of_scales(&scales(20, 3, 1e-6, 0.005, &mut rng));
            assert!(r.ratio > 10.0 && r.sigma_rel > 0.0, "{r:?}");
            found.push(r.sigma_rel);
        }
        let rms = (found.iter().map(|s| s * s).sum::<f64>() / found.len() as f64).sqrt();
        assert!((rms / 0.005 - 1.0).abs() < 0.1, "scatter RMS {rms} for 0.005");
        // The groups' own levels (a scenario's friction) are not a scatter; single runs count for nothing.
        let levels: Vec<(String, f64, f64)> = (0..10).map(|g| (format!("s{g}/brake"), 0.1 * g as f64, 1e-6)).collect();
        assert_eq!(RepeatScatter::of_scales(&levels), RepeatScatter { sigma_rel: 0.0, ratio: 1.0, dof: 0 });
    }

    #[test]
    fn a_runs_scale_is_its_force_over_the_model_s() {
        let model_n: Vec<f64> = (0..200).map(|i| -10_000.0 * (i as f64 / 50.0).min(1.0)).collect();
        let mut run = Run::new("s/brake1", "s");
        for (i, m) in model_n.iter().enumerate() {
            run.push(qualityrail_campaign::Sample { time_s: i as f64 * 0.002, slip: -0.1, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0, force_n: 1.02 * m });
        }
        let w = RunWeights::white(50.0, run.len());
        let (e, v) = run_scale(&run, &model_n, &w).unwrap();
        assert!((e - 0.02).abs() < 1e-12, "{e}");
        let a: f64 = model_n.iter().map(|m| m * m).sum();
        assert!((v - 2500.0 / a).abs() < 1e-18, "{v}");
        assert!(run_scale(&run, &vec![0.0; run.len()], &w).is_none(), "no model force, no scale");
    }

    /// A braking run of `scenario` whose force is `scale` × the model force `model_n`
    /// (locked from sample 50 on when `locks`).
    fn scaled_run(name: &str, scenario: &str, model_n: &[f64], scale: f64, locks: bool) -> Run {
        let mut run = Run::new(name, scenario);
        for (i, m) in model_n.iter().enumerate() {
            let slip = if locks && i >= 50 { -1.0 } else { -0.1 };
            run.push(qualityrail_campaign::Sample { time_s: i as f64 * 0.002, slip, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0, force_n: scale * m });
        }
        run
    }

    #[test]
    fn a_runs_level_among_its_repeats_is_its_scale_less_their_mean() {
        let model_n: Vec<f64> = (0..200).map(|i| -10_000.0 * (i as f64 / 50.0).min(1.0)).collect();
        let runs = [
            scaled_run("a/1", "a", &model_n, 1.03, true),
            scaled_run("a/2", "a", &model_n, 1.00, true),
            scaled_run("a/3", "a", &model_n, 0.99, true),
            scaled_run("b/1", "b", &model_n, 1.05, true),
            scaled_run("a/4", "a", &model_n, 1.20, false),
        ];
        let refs: Vec<&Run> = runs.iter().collect();
        let weights: HashMap<String, RunWeights> = runs.iter().map(|r| (r.name.clone(), RunWeights::white(50.0, r.len()))).collect();
        let models: Vec<&[f64]> = runs.iter().map(|_| model_n.as_slice()).collect();
        let d = repeat_scale_deviations(&refs, &models, &weights);
        // Scenario a's locked runs: scales 3 %, 0 %, −1 %, mean 2/3 %.
        for (got, want) in d.iter().zip([0.03 - 0.02 / 3.0, -0.02 / 3.0, -0.01 - 0.02 / 3.0]) {
            assert!((got - want).abs() < 1e-12, "{d:?}");
        }
        // Alone in its scenario, or never locked: its level is its own.
        assert_eq!((d[3], d[4]), (0.0, 0.0));
        // Against the model force at each run's level, the repeats leave the same residual:
        // their common level, 2/3 % of the model force.
        for (k, run) in runs.iter().take(3).enumerate() {
            assert!(run.force_n.iter().zip(&model_n).all(|(f, m)| (f - m * (1.0 + d[k]) - m * 0.02 / 3.0).abs() < 1e-6), "run {k}");
        }
        // A deviation past ±10 % is no run's level: clamped.
        let far = [scaled_run("c/1", "c", &model_n, 1.5, true), scaled_run("c/2", "c", &model_n, 1.0, true)];
        let far_refs: Vec<&Run> = far.iter().collect();
        let far_w: HashMap<String, RunWeights> = far.iter().map(|r| (r.name.clone(), RunWeights::white(50.0, r.len()))).collect();
        assert_eq!(repeat_scale_deviations(&far_refs, &models[..2], &far_w), vec![REPEAT_LEVEL_MAX, -REPEAT_LEVEL_MAX]);
        // A run without weights counts as not locked, and the others' group shrinks.
        let fewer: HashMap<String, RunWeights> = weights.iter().filter(|(k, _)| k.as_str() != "a/3").map(|(k, v)| (k.clone(), v.clone())).collect();
        let d = repeat_scale_deviations(&refs, &models, &fewer);
        assert!((d[0] - 0.015).abs() < 1e-12 && (d[1] + 0.015).abs() < 1e-12 && d[2] == 0.0, "{d:?}");
    }

    #[test]
    fn load_law_of_constant_proportional_and_mixed_noise() {
        let loads = [18_500.0, 25_500.0, 30_500.0, 28_000.0, 23_000.0];
        let law = |a: f64, b: f64| -> Vec<(f64, f64)> { loads.iter().map(|&l| (l, (a + b * l * l).sqrt())).collect() };
        let [a, b] = fit_load_law(&law(2500.0, 0.0)).unwrap();
        assert!((a - 2500.0).abs() < 1e-6 && b.abs() < 1e-15, "{a} {b}");
        let [a, b] = fit_load_law(&law(0.0, 3.6e-5)).unwrap();
        assert!(a.abs() < 1e-3 && (b / 3.6e-5 - 1.0).abs() < 1e-9, "{a} {b}");
        let [a, b] = fit_load_law(&law(900.0, 3.6e-5)).unwrap();
        assert!((a / 900.0 - 1.0).abs() < 1e-6 && (b / 3.6e-5 - 1.0).abs() < 1e-9, "{a} {b}");
        assert!(fit_load_law(&law(1.0, 0.0)[..2]).is_none());
    }

    /// A 200 Hz run of scenario "s": 1 s free rolling, a 1 s slip ramp to −0.3, 0.5 s back,
    /// 1 s free rolling; the recorded slip with white noise of `slip_sigma`, the force
    /// 100 kN·s with 50 N of noise.
    fn free_rolling_run(name: &str, slip_sigma: f64, seed: u64) -> Run {
        let mut rng = crate::metric::Normal::new(seed);
        let mut run = Run::new(name, "s");
        for i in 0..700 {
            let t = i as f64 * 0.005;
            let s = if t < 1.0 {
                0.0
            } else if t < 2.0 {
                -0.3 * (t - 1.0)
            } else if t < 2.5 {
                -0.3 * (1.0 - (t - 2.0) / 0.5)
            } else {
                0.0
            };
            let (slip, force_n) = (s + slip_sigma * rng.sample(), 100_000.0 * s + 50.0 * rng.sample());
            run.push(qualityrail_campaign::Sample { time_s: t, slip, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0, force_n });
        }
        run
    }

    /// A slip sensor whose noise the runs estimate on either side of the fit's exact-slip
    /// threshold (3·10⁻⁴ and 7·10⁻⁴) is one noisy sensor: every run reckons with the
    /// median and has its free rolling pinned; an exact recording stays exact.
    #[test]
    fn a_slip_sensor_about_the_exact_threshold_is_noisy_in_every_run() {
        let model = Model::new(qualityrail_model::Params::default_tyre()).unwrap();
        let runs: Vec<Run> = [3e-4, 3e-4, 7e-4, 7e-4].iter().enumerate().map(|(k, &sd)| free_rolling_run(&format!("r{k}"), sd, 5 + k as u64)).collect();
        let refs: Vec<&Run> = runs.iter().collect();
        let own: Vec<f64> = qualityrail_fit::noise::estimate_runs(&refs).iter().map(|n| n.as_ref().unwrap().slip_sigma).collect();
        assert!(own[0] < qualityrail_fit::noise::EXACT_SLIP_SIGMA && own[2] > qualityrail_fit::noise::EXACT_SLIP_SIGMA, "the premise: {own:?}");
        let noise = NoiseModel::estimate(&refs).unwrap();
        assert!(noise.slip_noisy && noise.median_slip_sigma > qualityrail_fit::noise::EXACT_SLIP_SIGMA, "{}", noise.median_slip_sigma);
        for run in &runs {
            let w = noise.weights(run, &model);
            assert!(w.slip_sigma > 0.0, "{}: reckons with the slip noise", run.name);
            assert!(w.gain[250] < 1.0, "{}: the ramp's residual whitened", run.name);
            let pinned = noise.corrected(run).slip[..200].iter().filter(|&&s| s == 0.0).count();
            assert!(pinned > 50, "{}: {pinned} free-rolling samples pinned", run.name);
        }
        let exact: Vec<Run> = (0..4).map(|k| free_rolling_run(&format!("e{k}"), 0.0, 9 + k)).collect();
        let refs: Vec<&Run> = exact.iter().collect();
        let noise = NoiseModel::estimate(&refs).unwrap();
        assert!(!noise.slip_noisy && noise.median_slip_sigma == 0.0);
        for run in &exact {
            assert_eq!(noise.weights(run, &model).slip_sigma, 0.0);
            assert_eq!(noise.corrected(run).slip, run.slip, "{}: an exact slip is left as recorded", run.name);
        }
    }

    /// A 200 Hz run of scenario "s": 1 s free rolling, a 0.5 s ramp to lock, 1 s held at
    /// lock, 0.1 s back, 1 s free rolling; the force 12 kN at lock (braking), with noise of
    /// σ = √(30² + (rel·F)²) N and `ripple(t)` (N) added at lock.
    fn lock_run(name: &str, rel: f64, ripple: &dyn Fn(f64) -> f64, seed: u64) -> Run {
        let mut rng = crate::metric::Normal::new(seed);
        let mut run = Run::new(name, "s");
        for i in 0..720 {
            let t = i as f64 * 0.005;
            let s = if t < 1.0 {
                0.0
            } else if t < 1.5 {
                -(t - 1.0) / 0.5
            } else if t < 2.5 {
                -1.0
            } else if t < 2.6 {
                -(2.6 - t) / 0.1
            } else {
                0.0
            };
            let f = if s <= -1.0 { -12_000.0 + ripple(t) } else { 30_000.0 * s.max(-0.4) };
            let sigma = (900.0 + (rel * f).powi(2)).sqrt();
            run.push(qualityrail_campaign::Sample { time_s: t, slip: s, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0, force_n: f + sigma * rng.sample() });
        }
        run
    }

    /// A force noise of 30 N and 0.5 % of the force is found from the held locks (r within
    /// 15 %); a constant one is not, nor a 25 Hz oscillation of 1 kN (4 % of the load) at
    /// lock on top of it.
    #[test]
    fn a_force_noise_that_grows_with_the_force_is_measured_at_the_locks() {
        let campaign = |rel: f64, ripple: &dyn Fn(f64) -> f64| -> f64 {
            let runs: Vec<Run> = (0..6).map(|k| lock_run(&format!("r{k}"), rel, ripple, 21 + k as u64)).collect();
            let refs: Vec<&Run> = runs.iter().collect();
            NoiseModel::estimate(&refs).unwrap().force_rel
        };
        let r = campaign(0.005, &|_| 0.0);
        assert!((r / 0.005 - 1.0).abs() < 0.15, "r = {r}");
        assert_eq!(campaign(0.0, &|_| 0.0), 0.0);
        let judder = |t: f64| 1000.0 * (2.0 * std::f64::consts::PI * 25.0 * t).sin();
        assert_eq!(campaign(0.0, &judder), 0.0, "a 25 Hz oscillation at lock is no noise");
        // The weights whiten a sample at lock by the larger noise there.
        let run = lock_run("w", 0.005, &|_| 0.0, 3);
        let model = Model::new(qualityrail_model::Params::default_tyre()).unwrap();
        let w = RunWeights::with_force_rel(&run, &model, 30.0, 0.005, 0.0, 0.0);
        let at_lock = w.force_sigma_at(400);
        assert!(at_lock > 40.0 && w.gain[400] < 0.75 && (w.gain[100] - 1.0).abs() < 1e-3, "σ at lock {at_lock}, gains {} {}", w.gain[400], w.gain[100]);
        assert!(RunWeights::of(&run, &model, 30.0, 0.0, 0.0).force_sigma_n.is_empty());
    }
}
