//! Isolated force spikes: single samples a recorder corrupted (electromagnetic
//! interference, a bit error in a transmission, a loose connector), far beyond the noise and
//! back at the next sample. One such sample of 15 kN among a quarter of a million moves the
//! low-band residual of its neighbourhood by hundreds of newtons; twenty of them took a
//! clean `realistic` campaign from `none` (gap/floor 0.86) to `unexplained` (1.71).
//!
//! A spike is found in the residual of the base model, rᵢ = Fᵢ − Mᵢ, so that what the curve
//! predicts — the peak, a lock-up — is not one, against its noise per sample σ_F/gᵢ (the
//! force noise and the slip noise through the curve's slope, [`RunWeights`]). Sample i is a
//! spike when
//! - it stands above (or below) both neighbours by more than [`SPIKE_SIGMAS`] × that σ plus
//!   how far the model force itself moves over the three samples ([`model_change`]: at a
//!   lock-up or a release the recorder's own averaging and skew leave single-sample
//!   residuals of kilonewtons that are no glitch, and a glitch of the recorded slip moves
//!   the model, not the force channel);
//! - the neighbours agree with each other within half that step (the signal comes back,
//!   unlike a step);
//! - it stands [`LOCAL_RATIO`] times above the largest of the residual's other
//!   sample-to-sample changes within [`LOCAL_HALF_WIDTH`] either side, so that an
//!   oscillation or a ringing the model lacks (judder, a lag's wheel mode after a release,
//!   a ringing force channel) is not taken for spikes at its crests — nor are two spikes
//!   within that many samples of each other (a burst), which hide each other.
//!
//! A spike's sample is left out of what the whitening weights: its gain is set to 0
//! ([`leave_out`]), so that it weighs nothing in the gap metric and its t statistics, the
//! joint fits, the repeats' scales, the force channel's response and the floor, whose noise
//! is realised the same way; the noise model's estimate of the force noise at held locks
//! leaves the differences over a spike out too. What does not use the gains still sees it:
//! the RMSE columns (which `qualityrail eval` reproduces), the base fit (robust, Huber
//! weights), judder's frequency search and window powers, and WHERE's spectral line. On
//! white Gaussian noise the rule fires about once in 10¹⁶ samples. It cannot tell a
//! glitch from a real single-sample force excursion the recording does not resolve (an
//! impact at a rail joint, a wheel flat after a lock, recorded without an anti-alias
//! filter); the note says so.

use std::collections::HashMap;

use rayon::prelude::*;

use qualityrail_campaign::Run;
use qualityrail_model::Model;

use crate::noise::RunWeights;
use crate::series::predict;

/// How far a spike stands above both neighbours, in noise standard deviations σ_F (1).
pub const SPIKE_SIGMAS: f64 = 10.0;

/// How far a spike stands above both neighbours against the largest sample-to-sample
/// change of the residual around it (1): white noise's largest of 20 changes is about
/// 2.5·√2 σ, so 3× that is about 10 σ; an oscillation's or a ringing's crests stand about
/// 1× above their own changes.
pub const LOCAL_RATIO: f64 = 3.0;

/// Sample-to-sample changes either side of a sample that [`LOCAL_RATIO`] compares it with
/// (samples).
pub const LOCAL_HALF_WIDTH: usize = 10;

/// The samples of the residual `r` (N; its noise's standard deviation `sigma_n[i]`, N, per
/// sample) that are isolated spikes (see the module documentation), in order; each must
/// stand above both neighbours by `allowance[i]` (N; [`model_change`], or 0 per sample) more
/// than [`SPIKE_SIGMAS`] × the largest σ of the three samples.
pub fn isolated(r: &[f64], sigma_n: &[f64], allowance: &[f64]) -> Vec<usize> {
    let n = r.len();
    let mut out = Vec::new();
    if n < 3 {
        return out;
    }
    for i in 1..n - 1 {
        let (up, down) = (r[i] - r[i - 1], r[i] - r[i + 1]);
        let step = up.abs().min(down.abs());
        let sigma = sigma_n[i - 1].max(sigma_n[i]).max(sigma_n[i + 1]);
        if sigma.is_nan() || sigma <= 0.0 || up.signum() != down.signum() || step <= SPIKE_SIGMAS * sigma + allowance[i] || (r[i + 1] - r[i - 1]).abs() >= 0.5 * step {
            continue;
        }
        // The changes Δ_j = r[j] − r[j−1] around i, without the spike's own two (Δ_i, Δ_{i+1}).
        let (lo, hi) = (i.saturating_sub(LOCAL_HALF_WIDTH).max(1), (i + 1 + LOCAL_HALF_WIDTH).min(n - 1));
        let changes: Vec<f64> = (lo..=hi).filter(|&j| j != i && j != i + 1).map(|j| (r[j] - r[j - 1]).abs()).collect();
        if changes.is_empty() {
            continue;
        }
        let largest = changes.iter().fold(0.0_f64, |m, c| m.max(*c));
        if step > LOCAL_RATIO * largest {
            out.push(i);
        }
    }
    out
}

/// Per sample, how far the model force `model_n` (N) itself moves around it: the range of
/// M over the sample and its two neighbours (N), 0 at the ends — a lock-up's change, or the
/// model's own answer to a glitch of the recorded slip (a spike of the residual that the
/// force channel does not have). A spike must stand out by [`SPIKE_SIGMAS`] × σ more than
/// that ([`isolated`]).
pub fn model_change(model_n: &[f64]) -> Vec<f64> {
    let n = model_n.len();
    (0..n)
        .map(|i| {
            if i == 0 || i + 1 >= n {
                return 0.0;
            }
            let w = &model_n[i - 1..=i + 1];
            w.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) - w.iter().fold(f64::INFINITY, |m, v| m.min(*v))
        })
        .collect()
}

/// The spikes left out of a campaign: how many, the largest |force − model| (N) and the
/// first one's run and time (s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LeftOut {
    /// Samples left out.
    pub count: usize,
    /// Largest |F − M| of them (N).
    pub largest_n: f64,
    /// The first one's run and time (s), in run order.
    pub first: Option<(String, f64)>,
}

impl LeftOut {
    /// The note on the samples left out; `None` when there are none.
    pub fn note(&self) -> Option<String> {
        let (run, t) = self.first.as_ref()?;
        Some(format!(
            "{} isolated force spike{} left out: single samples off the model's force by up to {:.0} N, at least {SPIKE_SIGMAS:.0}× their noise beyond both neighbours and {LOCAL_RATIO:.0}× beyond the changes around them; the first in run '{run}' at time_s {t:.4} — a recorder's glitch, or an impact the record does not resolve; given no weight in the gaps, joint fits or floor",
            self.count,
            if self.count == 1 { "" } else { "s" },
            self.largest_n
        ))
    }
}

/// Sets the gain of every spike of `runs` (against `base`) in its run's weights
/// (`weights`, by run name) to 0 and says what was left out.
pub fn leave_out(runs: &[&Run], base: &Model, weights: &mut HashMap<String, RunWeights>) -> LeftOut {
    let found: Vec<Vec<(usize, f64)>> = runs
        .par_iter()
        .map(|run| {
            let Some(w) = weights.get(&run.name) else { return Vec::new() };
            let pred = predict(base, run);
            let r: Vec<f64> = (0..run.len()).map(|i| run.force_n[i] - pred.smooth_n[i]).collect();
            // The residual's noise per sample: the force noise and the slip noise through
            // the curve's slope, σ_F / gᵢ.
            let sigma: Vec<f64> = w.gain.iter().map(|g| if *g > 0.0 { w.sigma_n / g } else { f64::INFINITY }).collect();
            isolated(&r, &sigma, &model_change(&pred.smooth_n)).into_iter().map(|i| (i, r[i].abs())).collect()
        })
        .collect();
    let mut out = LeftOut::default();
    for (run, spikes) in runs.iter().zip(found) {
        let (Some(w), Some(&(first, _))) = (weights.get_mut(&run.name), spikes.first()) else { continue };
        for &(i, off) in &spikes {
            out.largest_n = out.largest_n.max(off);
            w.gain[i] = 0.0;
        }
        out.count += spikes.len();
        out.first.get_or_insert_with(|| (run.name.clone(), run.time_s[first]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// White noise of σ 100 N (a fixed generator), 2000 samples.
    fn noise(seed: u64) -> Vec<f64> {
        let mut rng = crate::metric::Normal::new(seed);
        (0..2000).map(|_| 100.0 * rng.sample()).collect()
    }

    #[test]
    fn a_single_sample_far_beyond_the_noise_is_a_spike_and_noise_alone_has_none() {
        for seed in 0..20 {
            assert!(isolated(&noise(seed), &[100.0; 2000], &[0.0; 2000]).is_empty(), "seed {seed}");
        }
        let mut r = noise(1);
        r[700] += 3000.0;
        r[1500] -= 2000.0;
        assert_eq!(isolated(&r, &[100.0; 2000], &[0.0; 2000]), vec![700, 1500]);
        // 8 σ is within what the rule leaves.
        let mut weak = noise(2);
        weak[700] += 800.0;
        assert!(isolated(&weak, &[100.0; 2000], &[0.0; 2000]).is_empty());
    }

    #[test]
    fn a_step_and_an_oscillation_are_not_spikes() {
        // A step of 30 σ (a lock-up the model puts a sample early) does not come back.
        let mut step = noise(3);
        step.iter_mut().skip(1000).for_each(|v| *v += 3000.0);
        assert!(isolated(&step, &[100.0; 2000], &[0.0; 2000]).is_empty());
        // A 25 Hz oscillation of 2000 N sampled at 100 Hz: crests one sample wide, 20 σ
        // above both neighbours, but so is the local scatter.
        let mut judder = noise(4);
        judder.iter_mut().enumerate().for_each(|(i, v)| *v += 2000.0 * (std::f64::consts::FRAC_PI_2 * i as f64).sin());
        assert!(isolated(&judder, &[100.0; 2000], &[0.0; 2000]).is_empty());
        // A one-sample residual of 30 σ where the model force itself moves by 4 kN (a
        // lock-up within a sample) is the recorder's averaging, not a glitch; where the
        // model is flat it is one.
        let mut lock_up = noise(5);
        lock_up[900] += 3000.0;
        let model: Vec<f64> = (0..2000).map(|i| if i < 900 { -10_000.0 } else if i == 900 { -12_000.0 } else { -14_000.0 }).collect();
        assert!(isolated(&lock_up, &[100.0; 2000], &model_change(&model)).is_empty());
        assert_eq!(isolated(&lock_up, &[100.0; 2000], &model_change(&[-10_000.0; 2000])), vec![900]);
    }

    #[test]
    fn the_note_counts_and_names_the_first() {
        let left = LeftOut { count: 2, largest_n: 14_950.4, first: Some(("dry/r1".into(), 3.25)) };
        let note = left.note().unwrap();
        assert!(note.starts_with("2 isolated force spikes left out") && note.contains("up to 14950 N") && note.contains("run 'dry/r1' at time_s 3.2500"), "{note}");
        assert_eq!(LeftOut::default().note(), None);
    }
}
