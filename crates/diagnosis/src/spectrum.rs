//! Residual spectra and the detection of a spectral line (an oscillating gap).
//!
//! Over every contiguous segment of at least [`MIN_SEGMENT_S`] of kept samples, the
//! residual is weighted by a Hann window (after removing the segment's mean, for the full
//! residual) and its periodogram |Σ h·x·e^(−iωt)|² / Σ h² is taken at each frequency
//! (Goertzel); segments are averaged weighted by their lengths. White noise of variance
//! σ² gives σ² (N²) at every frequency.

use qualityrail_campaign::Run;
use rayon::prelude::*;
use qualityrail_model::Model;

use crate::metric::bands;
use crate::series::{predict, sample_step};

/// Shortest segment of kept samples that enters a spectrum (s).
pub const MIN_SEGMENT_S: f64 = 0.2;
/// A spectral line stands this many times above its local background (1).
pub const LINE_RATIO: f64 = 10.0;

/// Frequencies whose Goertzel recurrences run side by side in one pass over a segment
/// (independent chains, so the processor overlaps them).
const LANES: usize = 4;

/// One segment of a spectrum: its (demeaned) samples, their Hann window and Σ h².
struct Segment {
    x: Vec<f64>,
    h: Vec<f64>,
    /// Σ h² (1).
    norm: f64,
    /// The run's sample step (s).
    dt: f64,
}

impl Segment {
    fn new(x: Vec<f64>, dt: f64) -> Segment {
        let n = x.len();
        let h: Vec<f64> = (0..n).map(|k| (std::f64::consts::PI * (k as f64 + 0.5) / n as f64).sin().powi(2)).collect();
        let norm = h.iter().map(|v| v * v).sum();
        Segment { x, h, norm, dt }
    }

    /// The Hann-windowed periodograms |Σ h·x·e^(−iωt)|² / Σ h² (N²) at the frequencies
    /// `f_hz` (Hz), by Goertzel's recurrence, one lane per frequency.
    fn periodograms(&self, f_hz: [f64; LANES]) -> [f64; LANES] {
        let c = f_hz.map(|f| 2.0 * (2.0 * std::f64::consts::PI * f * self.dt).cos());
        let (mut s1, mut s2) = ([0.0; LANES], [0.0; LANES]);
        for (v, hv) in self.x.iter().zip(&self.h) {
            let xh = v * hv;
            for l in 0..LANES {
                let s0 = xh + c[l] * s1[l] - s2[l];
                s2[l] = s1[l];
                s1[l] = s0;
            }
        }
        std::array::from_fn(|l| (s1[l] * s1[l] + s2[l] * s2[l] - c[l] * s1[l] * s2[l]) / self.norm.max(f64::MIN_POSITIVE))
    }
}

/// The segments of kept samples of `runs` (see [`averaged`]) with their signals.
fn segments(runs: &[&Run], keep: &dyn Fn(&Run, usize) -> bool, demean: bool, signal: &dyn Fn(&Run) -> Vec<f64>) -> Vec<Segment> {
    let mut out = Vec::new();
    for run in runs {
        let dt = sample_step(run);
        let x = signal(run);
        let mut i = 0;
        while i < run.len() {
            if !keep(run, i) {
                i += 1;
                continue;
            }
            let start = i;
            while i < run.len() && keep(run, i) {
                i += 1;
            }
            if ((i - start) as f64) * dt < MIN_SEGMENT_S {
                continue;
            }
            let mut seg = x[start..i].to_vec();
            if demean {
                let m = seg.iter().sum::<f64>() / seg.len() as f64;
                seg.iter_mut().for_each(|v| *v -= m);
            }
            out.push(Segment::new(seg, dt));
        }
    }
    out
}

/// The length-weighted mean periodogram of the signals `signal(run)` of `runs` over the
/// segments selected by `keep`, at `freqs` (Hz; a frequency at or above 0.45 of a
/// segment's sample rate is left out of that segment's share); `demean` removes each
/// segment's mean. Each frequency sums its segments in their order; [`LANES`]
/// frequencies are taken in one pass, and the groups of frequencies in parallel.
fn averaged(
    runs: &[&Run],
    freqs: &[f64],
    keep: &dyn Fn(&Run, usize) -> bool,
    demean: bool,
    signal: &dyn Fn(&Run) -> Vec<f64>,
) -> Vec<f64> {
    let segments = segments(runs, keep, demean, signal);
    let total: usize = segments.iter().map(|s| s.x.len()).sum();
    let mut power: Vec<f64> = freqs
        .par_chunks(LANES)
        .flat_map_iter(|chunk| {
            // A short last group is padded with its first frequency (results dropped).
            let lanes: [f64; LANES] = std::array::from_fn(|l| chunk.get(l).copied().unwrap_or(chunk[0]));
            let mut sums = [0.0; LANES];
            for seg in &segments {
                let p = seg.periodograms(lanes);
                for l in 0..chunk.len() {
                    if lanes[l] < 0.45 / seg.dt {
                        sums[l] += p[l] * seg.x.len() as f64;
                    }
                }
            }
            sums.into_iter().take(chunk.len())
        })
        .collect();
    if total > 0 {
        power.iter_mut().for_each(|p| *p /= total as f64);
    }
    power
}

/// The spectrum of the high-band residual of `runs` against `model` over the samples
/// selected by `keep(run, i)`: (frequencies 2–120 Hz in steps of 0.5 Hz, periodogram N²).
pub fn high_band(model: &Model, runs: &[&Run], keep: &dyn Fn(&Run, usize) -> bool) -> (Vec<f64>, Vec<f64>) {
    let freqs: Vec<f64> = (0..=236).map(|k| 2.0 + 0.5 * k as f64).collect();
    let power = averaged(runs, &freqs, keep, false, &|run| bands(run, &predict(model, run)).high);
    (freqs, power)
}

/// The spectrum of the full residual (data − model, each segment's mean removed) of
/// `runs` against `model` over the samples selected by `keep(run, i)`: (frequencies
/// 1–120 Hz in steps of 0.25 Hz, periodogram N²). Unlike [`high_band`] it shows slow
/// oscillations too (e.g. an unmeasured load oscillation of a few Hz).
pub fn residual(model: &Model, runs: &[&Run], keep: &dyn Fn(&Run, usize) -> bool) -> (Vec<f64>, Vec<f64>) {
    residual_of(runs, keep, &|run| {
        let pred = predict(model, run);
        run.force_n.iter().zip(&pred.smooth_n).map(|(f, m)| f - m).collect()
    })
}

/// [`residual`] of the residuals (N, one per sample) that `residual_of_run` gives each run
/// of `runs`, e.g. data less a prediction made as the diagnosis scores it.
pub fn residual_of(runs: &[&Run], keep: &dyn Fn(&Run, usize) -> bool, residual_of_run: &dyn Fn(&Run) -> Vec<f64>) -> (Vec<f64>, Vec<f64>) {
    let freqs: Vec<f64> = (0..=476).map(|k| 1.0 + 0.25 * k as f64).collect();
    let power = averaged(runs, &freqs, keep, true, residual_of_run);
    (freqs, power)
}

/// The frequency (Hz) of the strongest spectral line of `power` at `freqs`: a local
/// maximum at least [`LINE_RATIO`] times the median of its background (the frequencies
/// within [f/2, f/1.3] and [1.3·f, 2·f]). `None` if there is no line.
pub fn line(freqs: &[f64], power: &[f64]) -> Option<f64> {
    let mut best: Option<(f64, f64)> = None;
    for k in 1..power.len().saturating_sub(1) {
        let (f, p) = (freqs[k], power[k]);
        if !(p > power[k - 1] && p >= power[k + 1]) {
            continue;
        }
        let mut background: Vec<f64> = freqs
            .iter()
            .zip(power)
            .filter(|(g, _)| (**g >= f / 2.0 && **g <= f / 1.3) || (**g >= 1.3 * f && **g <= 2.0 * f))
            .map(|(_, q)| *q)
            .filter(|q| *q > 0.0)
            .collect();
        if background.len() < 4 {
            continue;
        }
        background.sort_by(f64::total_cmp);
        let ratio = p / background[background.len() / 2];
        if ratio >= LINE_RATIO && best.is_none_or(|b| ratio > b.1) {
            best = Some((f, ratio));
        }
    }
    best.map(|b| b.0)
}
