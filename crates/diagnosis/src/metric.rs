//! The gap metric.
//!
//! For a run with measured force F and model force M = M_s + M_o (M_o the model's
//! oscillatory part, 0 without judder), the residual is r = F − M_s. Its low band r̄ is
//! [`crate::series::low_pass`] (three centred moving averages of
//! [`crate::series::LOW_BAND_WINDOW_S`]); its high band r̃ = r − r̄. Over Hann windows of
//! [`POWER_WINDOW_S`], overlapping by half, the high-band power P = Σ h·r̃² (h the window
//! weights, Σ h = 1) is compared with what the model explains: the model's own high-band
//! oscillation power P_o (the same measure of M̃_o) plus the noise's high-band power
//! N_h = σ²·(1 − 2k₀ + Σk²) (k the low-band kernel, [`crate::series::noise_shares`]):
//!
//! ```text
//! gap² = mean over samples (r̄²)  +  Σ over cells |Σ (P − P_o − N_h)| / windows      (N²)
//! ```
//!
//! The first term is phase-sensitive (systematic, slow errors); the second depends only
//! on band power, not on the phase of an oscillation (the Hann weights keep the power of
//! a tone within a window independent of its phase to ≈ 0.1 %). Its excess is summed with
//! its sign within cells ([`Cell`]: a scenario's windows of one direction and one bin of
//! slip, over every repeat and braking) before the magnitude is taken: it compares the mean
//! band power at a scenario's slip, which a model can predict, not each window's, whose
//! scatter for a random oscillation (narrow-band judder) is half its mean and no
//! deterministic model removes. Each braking unit's share of a cell is in proportion to its
//! windows there ([`pool`]), so the units' gap² (for the paired tests) add up to the
//! pooled one. The gap (N) is the root;
//! the relative gap divides it by the peak force of the scored scenarios. The noise floor
//! is the gap an exact model would show: the same metric on white noise of the measured σ
//! with the same run lengths. A model with an oscillation also gets a random-oscillation
//! allowance ([`random_allowance_sq`]): the part of the pooled high band an exact model of a
//! random oscillation of its mean power would still leave (the units' spread in a cell).

use std::collections::BTreeMap;

use qualityrail_campaign::Run;

use crate::noise::RunWeights;
use crate::phases::classify;
use crate::series::{low_band_samples, noise_shares, sample_step, split, Prediction};

/// Length of the Hann windows of the high-band power (s); they overlap by half.
pub const POWER_WINDOW_S: f64 = 0.4;

/// Width of the slip bins of the high band's cells (1).
pub const CELL_SLIP_BIN: f64 = 0.25;

/// A cell of the high-band term: windows of one scenario (`scenario`, a hash of its
/// name), one direction (`direction`: −1 braking, 1 driving, 0 free rolling) and one bin
/// of |slip| at the window's centre (`slip_bin`, [`CELL_SLIP_BIN`] wide).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell {
    /// [`qualityrail_campaign::rig::name_hash`] of the run's scenario name.
    pub scenario: u64,
    /// −1 braking, 1 driving, 0 free rolling.
    pub direction: i8,
    /// ⌊|s| / [`CELL_SLIP_BIN`]⌋ (at most 20).
    pub slip_bin: u8,
}

impl Cell {
    /// The cell of a window centred at slip `slip` (1) of a run of `scenario`.
    pub fn of(scenario: &str, slip: f64) -> Cell {
        let scenario = qualityrail_campaign::rig::name_hash(scenario);
        let direction = if slip.abs() < crate::phases::FREE_SLIP {
            0
        } else if slip < 0.0 {
            -1
        } else {
            1
        };
        Cell { scenario, direction, slip_bin: (slip.abs() / CELL_SLIP_BIN).floor().min(20.0) as u8 }
    }
}

/// The metric's sums over one braking unit (one braking of one run).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Unit {
    /// Σ r̄² (N²).
    pub low_sq: f64,
    /// Samples.
    pub samples: usize,
    /// The unit's share of Σ over cells |Σ (P − P_o − N_h)| (N²), set by [`pool`] (0
    /// until then).
    pub power_excess: f64,
    /// Windows.
    pub windows: usize,
    /// Each window's cell and signed excess P − P_o − N_h (N²).
    pub window_excess: Vec<(Cell, f64)>,
    /// Each window's model oscillation power P_o (N²), in the order of `window_excess`.
    pub window_oscillation: Vec<f64>,
}

impl Unit {
    /// The unit's gap² (N²).
    pub fn gap_sq(&self) -> f64 {
        let low = if self.samples > 0 { self.low_sq / self.samples as f64 } else { 0.0 };
        let high = if self.windows > 0 { self.power_excess / self.windows as f64 } else { 0.0 };
        low + high
    }
}

/// Each cell's signed sum Σ (P − P_o − N_h) (N²) and window count over `units`.
fn cell_sums(units: &[Unit]) -> BTreeMap<Cell, (f64, usize)> {
    let mut cells: BTreeMap<Cell, (f64, usize)> = BTreeMap::new();
    for u in units {
        for (cell, e) in &u.window_excess {
            let c = cells.entry(*cell).or_insert((0.0, 0));
            c.0 += e;
            c.1 += 1;
        }
    }
    cells
}

/// `units` (of every run scored together) with their high-band term set: each cell's
/// |Σ (P − P_o − N_h)| shared among the units in proportion to their windows in it, so
/// that each unit's [`Unit::gap_sq`] is its share of [`pooled_gap_sq`].
pub fn pool(mut units: Vec<Unit>) -> Vec<Unit> {
    let cells = cell_sums(&units);
    for u in &mut units {
        u.power_excess = u
            .window_excess
            .iter()
            .map(|(cell, _)| {
                let (sum, n) = cells[cell];
                sum.abs() / n as f64
            })
            .sum();
    }
    units
}

/// Pooled gap² (N²) over `units` (of every run scored together): the low band's mean
/// square plus Σ over cells |Σ (P − P_o − N_h)| / windows, from the units' windows
/// (whether or not [`pool`] has set their shares).
pub fn pooled_gap_sq(units: &[Unit]) -> f64 {
    let (mut l, mut n, mut w) = (0.0, 0usize, 0usize);
    for u in units {
        l += u.low_sq;
        n += u.samples;
        w += u.windows;
    }
    let p: f64 = cell_sums(units).values().map(|(sum, _)| sum.abs()).sum();
    let low = if n > 0 { l / n as f64 } else { 0.0 };
    let high = if w > 0 { p / w as f64 } else { 0.0 };
    low + high
}

/// Fewest units with windows in a cell for its spread to be estimated ([`cell_scatter`]).
pub const SCATTER_MIN_UNITS: usize = 3;

/// The spread of one cell's high-band excess between the braking units that have windows
/// in it ([`cell_scatter`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellScatter {
    /// The cell's signed sum Σ (P − P_o − N_h) (N²).
    pub sum: f64,
    /// Centred between-unit variance of the cell's sum (N⁴): with S_u the sum over unit
    /// u's m_u windows in the cell and b = Σ S_u / Σ m_u the common excess per window,
    /// n/(n − 1) · Σ (S_u − m_u·b)² over the n units; what the units' spread about a common
    /// mean shows, whatever that mean is.
    pub spread: f64,
    /// Σ over units of (Σ P_o)² (N⁴): the variance of the cell's sum if each unit's model
    /// oscillation power there were one exponential draw of that mean, as for a Gaussian
    /// narrow-band oscillation of the model's power that stays coherent over the unit's
    /// windows in the cell (the most such an oscillation scatters; a burstier one is capped
    /// here).
    pub oscillation: f64,
}

/// Each cell's [`CellScatter`] over `units` (of every run scored together), for the
/// cells with at least [`SCATTER_MIN_UNITS`] units.
pub fn cell_scatter(units: &[Unit]) -> BTreeMap<Cell, CellScatter> {
    // Per cell: each unit's (S_u, m_u, Σ P_o).
    let mut per_cell: BTreeMap<Cell, Vec<(f64, f64, f64)>> = BTreeMap::new();
    for u in units {
        debug_assert_eq!(u.window_excess.len(), u.window_oscillation.len(), "a unit's windows and their oscillation powers");
        let mut own: BTreeMap<Cell, (f64, f64, f64)> = BTreeMap::new();
        for ((cell, e), po) in u.window_excess.iter().zip(&u.window_oscillation) {
            let c = own.entry(*cell).or_insert((0.0, 0.0, 0.0));
            c.0 += e;
            c.1 += 1.0;
            c.2 += po;
        }
        for (cell, v) in own {
            per_cell.entry(cell).or_default().push(v);
        }
    }
    per_cell
        .into_iter()
        .filter(|(_, us)| us.len() >= SCATTER_MIN_UNITS)
        .map(|(cell, us)| {
            let n = us.len() as f64;
            let sum: f64 = us.iter().map(|u| u.0).sum();
            let per_window = sum / us.iter().map(|u| u.1).sum::<f64>();
            let spread = n / (n - 1.0) * us.iter().map(|u| (u.0 - u.1 * per_window).powi(2)).sum::<f64>();
            let oscillation = us.iter().map(|u| u.2 * u.2).sum();
            (cell, CellScatter { sum, spread, oscillation })
        })
        .collect()
}

/// The random-oscillation allowance (N², a part of [`pooled_gap_sq`]): what an exact
/// model of a narrow-band random oscillation would still leave in the high band, where
/// the model predicts the oscillation's mean power but not its realisation. Per cell with a
/// model oscillation, the spread of its sum beyond the noise's, V = spread − V_n (`noise`:
/// the noise's spread per cell, [`noise_floor_cells`]; cells missing there are left out),
/// at most the model oscillation's own [`CellScatter::oscillation`] (the scatter of a
/// Gaussian narrow-band oscillation of that power) and at least −V_n, gives the expected
/// |sum| of a zero-mean normal sum above the noise's own (already in the noise floor),
/// √(2/π)·(√(V_n + V) − √V_n), at most the cell's |sum|; summed over the cells (a cell
/// whose units agree better than the noise's counts against the others, so that the
/// estimate's scatter does not add up to a bias), divided by the windows as in the gap,
/// and at least 0. Zero for a model without an oscillation (P_o = 0); for a tone of the
/// right power about the scatter of the noise's cross term with the tone.
pub fn random_allowance_sq(units: &[Unit], noise: &BTreeMap<Cell, f64>) -> f64 {
    let windows: usize = units.iter().map(|u| u.windows).sum();
    // Without a model oscillation no cell counts: the cells need not be gathered (most
    // scores: the base, the refit and every candidate but judder).
    let oscillates = units.iter().any(|u| u.window_oscillation.iter().any(|p| *p > 0.0));
    if windows == 0 || !oscillates {
        return 0.0;
    }
    let half_normal = (2.0 / std::f64::consts::PI).sqrt();
    let total: f64 = cell_scatter(units)
        .into_iter()
        .filter_map(|(cell, c)| {
            let vn = *noise.get(&cell)?;
            let finite = [vn, c.spread, c.oscillation, c.sum].iter().all(|v| v.is_finite());
            if !finite || c.oscillation <= 0.0 {
                return None;
            }
            let v = (c.spread - vn).min(c.oscillation).max(-vn);
            Some((half_normal * ((vn + v).sqrt() - vn.sqrt())).min(c.sum.abs()))
        })
        .sum();
    let a = total / windows as f64;
    if a.is_finite() {
        a.max(0.0)
    } else {
        0.0
    }
}

/// The residual bands of one run.
pub struct Bands {
    /// Low band r̄ (N).
    pub low: Vec<f64>,
    /// High band r̃ (N).
    pub high: Vec<f64>,
    /// Power window length (samples).
    pub window: usize,
    /// Share of the noise variance in the low band (1).
    pub noise_low: f64,
    /// Share of the noise variance in the high band (1).
    pub noise_high: f64,
}

/// The residual bands of `run` against `pred`.
pub fn bands(run: &Run, pred: &Prediction) -> Bands {
    let r: Vec<f64> = run.force_n.iter().zip(&pred.smooth_n).map(|(f, m)| f - m).collect();
    bands_of(&r, sample_step(run))
}

/// The bands of the whitened residual gᵢ·(F − M) of `run` against `pred`
/// ([`crate::noise`]): noise of the run's force-noise level at every sample.
pub fn whitened_bands(run: &Run, pred: &Prediction, weights: &RunWeights) -> Bands {
    let r: Vec<f64> = run
        .force_n
        .iter()
        .zip(&pred.smooth_n)
        .zip(&weights.gain)
        .map(|((f, m), g)| g * (f - m))
        .collect();
    bands_of(&r, sample_step(run))
}

/// The bands of a residual `r` sampled at `dt_s` (s).
pub fn bands_of(r: &[f64], dt_s: f64) -> Bands {
    let w = low_band_samples(dt_s);
    let (low, high) = split(r, w);
    let (noise_low, noise_high) = noise_shares(w);
    Bands {
        low,
        high,
        window: ((POWER_WINDOW_S / dt_s).round() as usize).max(8),
        noise_low,
        noise_high,
    }
}

/// Hann-weighted mean squares of `x` over windows of `win` samples overlapping by half:
/// (centre sample, Σ h·x², N²) per window.
pub fn window_powers(x: &[f64], win: usize) -> Vec<(usize, f64)> {
    let h: Vec<f64> = (0..win)
        .map(|i| {
            let t = (i as f64 + 0.5) / win as f64;
            (std::f64::consts::PI * t).sin().powi(2)
        })
        .collect();
    let total: f64 = h.iter().sum();
    let hop = (win / 2).max(1);
    let mut out = Vec::new();
    let mut start = 0;
    while start + win <= x.len() {
        let p = x[start..start + win].iter().zip(&h).map(|(v, w)| w * v * v).sum::<f64>() / total;
        out.push((start + win / 2, p));
        start += hop;
    }
    out
}

/// The metric's units of one run (one per braking), on the residual whitened by
/// `weights` ([`crate::noise`]); their high-band term is set by [`pool`] over every run
/// scored together.
pub fn units(run: &Run, pred: &Prediction, weights: &RunWeights) -> Vec<Unit> {
    let sigma_n = weights.sigma_n;
    let b = whitened_bands(run, pred, weights);
    let (_, braking) = classify(&run.slip);
    let count = braking.last().map_or(0, |b| b + 1).max(1);
    let unit_of = |i: usize| braking[i].min(count - 1);
    let mut out = vec![Unit::default(); count];
    for (i, v) in b.low.iter().enumerate() {
        let u = &mut out[unit_of(i)];
        u.low_sq += v * v;
        u.samples += 1;
    }
    let has_osc = pred.oscillation_n.iter().any(|v| *v != 0.0);
    let osc = if has_osc {
        let weighted: Vec<f64> = pred.oscillation_n.iter().zip(&weights.gain).map(|(o, g)| o * g).collect();
        let (_, high) = split(&weighted, low_band_samples(sample_step(run)));
        window_powers(&high, b.window)
    } else {
        Vec::new()
    };
    let noise_high = sigma_n * sigma_n * b.noise_high;
    for (k, (centre, p)) in window_powers(&b.high, b.window).into_iter().enumerate() {
        let po = osc.get(k).map_or(0.0, |o| o.1);
        let u = &mut out[unit_of(centre)];
        u.window_excess.push((Cell::of(&run.scenario, run.slip[centre]), p - po - noise_high));
        u.window_oscillation.push(po);
        u.windows += 1;
    }
    out
}

/// A small deterministic normal generator (xorshift64* + Box–Muller), for the noise floor.
pub struct Normal(u64);

impl Normal {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Normal {
        Normal(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((v >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// A standard normal draw.
    pub fn sample(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// Realisations of the noise of [`noise_floor`]: more average out its scatter.
pub const FLOOR_REALISATIONS: usize = 4;

/// One realisation (N) of the whitened residual's noise of a run with `weights`: white
/// force noise σ_F plus the slip noise (white or AR(1)) through the base model's slope
/// and, where the repeats scatter, a constant relative error of RMS
/// [`RunWeights::scale_sigma`] on the base model's force, times the gains. That error is not drawn: the metric squares it
/// (low band) or its high-band share, whose cross terms with the noise have zero mean
/// whatever its sign, so its RMS gives about the expected floor without the scatter of a
/// handful of draws per run (the high band's |cell sums| count a small error less than
/// additively), and the noise draws stay those of a campaign without it.
pub fn realise_noise(weights: &RunWeights, rng: &mut Normal) -> Vec<f64> {
    let scale_error = weights.scale_sigma;
    let phi = weights.slip_ar;
    let innovation = (1.0 - phi * phi).sqrt();
    let mut e = rng.sample();
    (0..weights.gain.len())
        .map(|i| {
            if i > 0 {
                e = phi * e + innovation * rng.sample();
            }
            let slip_part = weights.slope_n[i] * weights.slip_sigma * e;
            let scale_part = weights.scale_force_n.get(i).map_or(0.0, |m| m * scale_error);
            weights.gain[i] * (weights.force_sigma_at(i) * rng.sample() - slip_part + scale_part)
        })
        .collect()
}

/// The noise floor (N): the metric of an exact model on `runs`, i.e. the metric evaluated
/// on realised measurement noise ([`realise_noise`]) with the runs' lengths, slips and
/// weights (`weights[k]` for `runs[k]`), pooled gap² averaged over
/// [`FLOOR_REALISATIONS`].
pub fn noise_floor(runs: &[&Run], weights: &[RunWeights]) -> f64 {
    noise_floor_cells(runs, weights).0
}

/// [`noise_floor`] (N) and, from the same realisations, each cell's spread of the noise
/// ([`CellScatter::spread`], N⁴, averaged over the realisations), for
/// [`random_allowance_sq`].
pub fn noise_floor_cells(runs: &[&Run], weights: &[RunWeights]) -> (f64, BTreeMap<Cell, f64>) {
    let mut rng = Normal::new(0x5EED);
    let mut total = 0.0;
    let mut spread: BTreeMap<Cell, f64> = BTreeMap::new();
    for _ in 0..FLOOR_REALISATIONS {
        let mut all = Vec::new();
        for (run, w) in runs.iter().zip(weights) {
            let mut noisy = (*run).clone();
            noisy.force_n = realise_noise(w, &mut rng);
            let pred = Prediction {
                smooth_n: vec![0.0; run.len()],
                oscillation_n: vec![0.0; run.len()],
            };
            // The realisation is already whitened: score it with unit gains.
            all.extend(units(&noisy, &pred, &RunWeights { gain: vec![1.0; run.len()], ..w.clone() }));
        }
        total += pooled_gap_sq(&all);
        for (cell, c) in cell_scatter(&all) {
            *spread.entry(cell).or_insert(0.0) += c.spread / FLOOR_REALISATIONS as f64;
        }
    }
    ((total / FLOOR_REALISATIONS as f64).sqrt(), spread)
}

/// The force noise σ (N) from repeated runs: over every run, the free-rolling samples'
/// first differences (robust: 1.4826·median|ΔF|/√2, insensitive to an offset such as a
/// rolling resistance), pooled over runs by the median of the per-run values. Falls back
/// to all samples' differences without free rolling, and to the RMS difference where the
/// median difference is 0 (quantised data). `None` without data or if every run's force
/// is constant.
pub fn noise_sigma(runs: &[&Run]) -> Option<(f64, Vec<f64>)> {
    let mut per_run = Vec::new();
    for run in runs {
        let mut d: Vec<f64> = Vec::new();
        for i in 1..run.len() {
            if run.slip[i].abs() < crate::phases::FREE_SLIP && run.slip[i - 1].abs() < crate::phases::FREE_SLIP {
                d.push((run.force_n[i] - run.force_n[i - 1]).abs());
            }
        }
        if d.len() < 50 {
            d = run.force_n.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        }
        if d.len() < 10 {
            continue;
        }
        d.sort_by(f64::total_cmp);
        let robust = 1.4826 * d[d.len() / 2] / std::f64::consts::SQRT_2;
        // Coarsely quantised forces can have a zero median difference: use the RMS then.
        let sigma = if robust > 0.0 {
            robust
        } else {
            (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt() / std::f64::consts::SQRT_2
        };
        if sigma > 0.0 {
            per_run.push(sigma);
        }
    }
    if per_run.is_empty() {
        return None;
    }
    let mut s = per_run.clone();
    s.sort_by(f64::total_cmp);
    Some((s[s.len() / 2], per_run))
}

/// One-sided paired t statistic of `before − after` over units (1); 0 with < 3 units.
pub fn paired_t(before: &[f64], after: &[f64]) -> f64 {
    let d: Vec<f64> = before.iter().zip(after).map(|(a, b)| a - b).collect();
    let n = d.len();
    if n < 3 {
        return 0.0;
    }
    let mean = d.iter().sum::<f64>() / n as f64;
    let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    if var <= 0.0 {
        return if mean > 0.0 { f64::INFINITY } else { 0.0 };
    }
    mean / (var / n as f64).sqrt()
}
