//! WHERE the gap lies: residual maps over condition × slip × direction × speed × load ×
//! braking phase, and the residual spectrum, judged against the noise.
//!
//! Every sample's low-band residual r̄ and high-band residual r̃ (see [`crate::metric`])
//! against the base model are binned. A bin's excess (N²) is
//! `mean(r̄²) − N_l + max(mean(r̃²) − N_h, 0)` (N_l, N_h the noise shares of the two bands,
//! [`crate::series::noise_shares`]): what is left of its mean squared residual
//! once the noise's share is taken out. A bin with at least [`MIN_SAMPLES`] samples and
//! an excess above [`FLAG_FRACTION`]·σ² is part of the gap; ranges are taken over the
//! fewest flagged bins that hold [`RANGE_MASS`] of the flagged bins' total excess mass
//! (excess × samples), largest mass first: where most of the gap is, not merely the bins
//! with the highest mean (a few samples near the peak can have a high mean excess).

use std::collections::{BTreeMap, HashMap};

use qualityrail_campaign::Run;
use qualityrail_model::Model;
use serde::Serialize;

use crate::spectrum;
use crate::metric::whitened_bands;
use crate::noise::RunWeights;
use crate::phases::{classify, Phase, FREE_SLIP};
use crate::series::predict;

/// Edges of the |slip| bins (1).
pub const SLIP_EDGES: [f64; 12] = [0.0, 0.01, 0.03, 0.06, 0.1, 0.15, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0001];
/// Fewest samples for a bin to count.
pub const MIN_SAMPLES: usize = 100;
/// A bin is part of the gap when its excess exceeds this fraction of σ² (1).
pub const FLAG_FRACTION: f64 = 0.5;
/// Ranges cover the largest-mass flagged bins that together hold this fraction of the
/// flagged excess mass (1).
pub const RANGE_MASS: f64 = 0.7;

/// One bin of the residual map.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bin {
    /// `dry`, `wet` or `mixed`.
    pub condition: String,
    /// `braking`, `driving` or `free` (|s| < 0.01).
    pub direction: String,
    /// Lower |slip| edge (1).
    pub slip_lo: f64,
    /// Upper |slip| edge (1).
    pub slip_hi: f64,
    /// Nominal speed of the runs (m/s).
    pub speed_mps: f64,
    /// Nominal load of the runs (N).
    pub load_n: f64,
    /// Braking phase.
    pub phase: Phase,
    /// Samples.
    pub samples: usize,
    /// Mean low-band residual (N): data − model.
    pub mean_residual_n: f64,
    /// Excess over the noise (N²), see the module documentation.
    pub excess_n2: f64,
}

/// WHERE the gap lies (pinned fields first).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Where {
    /// `dry`, `wet` or `both`.
    pub condition: String,
    /// Smallest |slip| of the gap (1).
    pub slip_min: f64,
    /// Largest |slip| of the gap (1).
    pub slip_max: f64,
    /// `braking`, `driving` or `both`.
    pub direction: String,
    /// Lowest nominal speed with a gap (m/s).
    pub speed_min_mps: f64,
    /// Highest nominal speed with a gap (m/s).
    pub speed_max_mps: f64,
    /// Lowest nominal load with a gap (N).
    pub load_min_n: f64,
    /// Highest nominal load with a gap (N).
    pub load_max_n: f64,
    /// Braking phases with a gap.
    pub phases: Vec<Phase>,
    /// Dominant frequency of the high-band residual (Hz) when the gap oscillates.
    pub frequency_hz: Option<f64>,
    /// Whether any bin exceeds the noise.
    pub any: bool,
}

#[derive(Default, Clone, Copy)]
struct Acc {
    n: usize,
    low_sum: f64,
    low_sq: f64,
    high_sq: f64,
    noise_low: f64,
    noise_high: f64,
}

fn condition_word(w: f64) -> &'static str {
    if w <= 0.0 {
        "dry"
    } else if w >= 1.0 {
        "wet"
    } else {
        "mixed"
    }
}

/// The residual map of `runs` against `model`, on the residual whitened by each run's
/// weights (`weights[run name]`, [`crate::noise`]).
pub fn residual_map(model: &Model, runs: &[&Run], weights: &HashMap<String, RunWeights>) -> Vec<Bin> {
    let mut acc: BTreeMap<(u8, u8, usize, u64, u64, Phase), Acc> = BTreeMap::new();
    for run in runs {
        let Some((load, speed, wet)) = run.nominal() else { continue };
        let pred = predict(model, run);
        let w = &weights[&run.name];
        let b = whitened_bands(run, &pred, w);
        let (low, high) = (&b.low, &b.high);
        let (phases, _) = classify(&run.slip);
        let s2 = w.sigma_n * w.sigma_n;
        for i in 0..run.len() {
            let s = run.slip[i];
            let dir = if s.abs() < FREE_SLIP { 2u8 } else if s > 0.0 { 1 } else { 0 };
            let bin = SLIP_EDGES.windows(2).position(|e| s.abs() >= e[0] && s.abs() < e[1]).unwrap_or(SLIP_EDGES.len() - 2);
            let cond = match condition_word(wet) {
                "dry" => 0u8,
                "wet" => 1,
                _ => 2,
            };
            let a = acc
                .entry((cond, dir, bin, speed.to_bits(), load.to_bits(), phases[i]))
                .or_default();
            a.n += 1;
            a.low_sum += low[i];
            a.low_sq += low[i] * low[i];
            a.high_sq += high[i] * high[i];
            a.noise_low += s2 * b.noise_low;
            a.noise_high += s2 * b.noise_high;
        }
    }
    acc.into_iter()
        .map(|((cond, dir, bin, speed, load, phase), a)| {
            let n = a.n as f64;
            let excess = (a.low_sq - a.noise_low) / n + ((a.high_sq - a.noise_high) / n).max(0.0);
            Bin {
                condition: ["dry", "wet", "mixed"][cond as usize].to_string(),
                direction: ["braking", "driving", "free"][dir as usize].to_string(),
                slip_lo: SLIP_EDGES[bin],
                slip_hi: SLIP_EDGES[bin + 1].min(1.0),
                speed_mps: f64::from_bits(speed),
                load_n: f64::from_bits(load),
                phase,
                samples: a.n,
                mean_residual_n: a.low_sum / n,
                excess_n2: excess,
            }
        })
        .collect()
}

/// WHERE from the map `bins`, the spectrum of the high-band residual and the noise σ (N).
pub fn locate(model: &Model, runs: &[&Run], bins: &[Bin], sigma_n: f64) -> Where {
    let flagged: Vec<&Bin> = bins
        .iter()
        .filter(|b| b.samples >= MIN_SAMPLES && b.excess_n2 > FLAG_FRACTION * sigma_n * sigma_n)
        .collect();
    let mass = |b: &Bin| b.excess_n2 * b.samples as f64;
    let total: f64 = flagged.iter().map(|b| mass(b)).sum();
    let mut by_mass: Vec<&&Bin> = flagged.iter().collect();
    by_mass.sort_by(|a, b| mass(b).total_cmp(&mass(a)));
    let mut strong: Vec<&&Bin> = Vec::new();
    let mut held = 0.0;
    for b in by_mass {
        if held >= RANGE_MASS * total {
            break;
        }
        held += mass(b);
        strong.push(b);
    }
    let weight = |f: &dyn Fn(&Bin) -> bool| -> f64 {
        flagged.iter().filter(|b| f(b)).map(|b| b.excess_n2 * b.samples as f64).sum()
    };
    let pick = |a: f64, b: f64, an: &str, bn: &str| -> String {
        // Neither flagged, or both within 4× of each other: both.
        if (a <= 0.0 && b <= 0.0) || a.min(b) >= 0.25 * a.max(b) {
            "both".into()
        } else if a > b {
            an.into()
        } else {
            bn.into()
        }
    };
    let condition = pick(weight(&|b| b.condition == "dry"), weight(&|b| b.condition == "wet"), "dry", "wet");
    let direction = pick(
        weight(&|b| b.direction == "braking"),
        weight(&|b| b.direction == "driving"),
        "braking",
        "driving",
    );
    let fold = |f: &dyn Fn(&Bin) -> f64, init: f64, g: fn(f64, f64) -> f64| strong.iter().map(|b| f(b)).fold(init, g);
    let mut phases: Vec<Phase> = strong.iter().map(|b| b.phase).collect();
    phases.sort();
    phases.dedup();
    // Oscillation: a spectral line standing out of the residual outside free rolling.
    let (freqs, power) = spectrum::residual(model, runs, &|run: &Run, i: usize| run.slip[i].abs() >= FREE_SLIP);
    let frequency_hz = if flagged.is_empty() { None } else { spectrum::line(&freqs, &power) };
    Where {
        condition,
        slip_min: if strong.is_empty() { 0.0 } else { fold(&|b| b.slip_lo, f64::INFINITY, f64::min) },
        slip_max: if strong.is_empty() { 0.0 } else { fold(&|b| b.slip_hi, 0.0, f64::max) },
        direction,
        speed_min_mps: if strong.is_empty() { 0.0 } else { fold(&|b| b.speed_mps, f64::INFINITY, f64::min) },
        speed_max_mps: fold(&|b| b.speed_mps, 0.0, f64::max),
        load_min_n: if strong.is_empty() { 0.0 } else { fold(&|b| b.load_n, f64::INFINITY, f64::min) },
        load_max_n: fold(&|b| b.load_n, 0.0, f64::max),
        phases,
        frequency_hz,
        any: !flagged.is_empty(),
    }
}
