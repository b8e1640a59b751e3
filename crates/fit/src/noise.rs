//! The measurement noise of a run, estimated from the run's own free rolling.
//!
//! In free rolling the wheel carries no brake or drive torque, so its true slip is a
//! constant (0 for a perfect rolling radius) and its true force a constant (0, or a
//! rolling resistance). What the recorded slip and force do around those constants there
//! is the measurement's: the slip channel's noise σ_s and offset ε (a rolling-radius
//! error R' = R·(1 + ε) records s' = (1 + ε)·(1 + s) − 1, so s' = ε at s = 0), and the
//! force channel's noise σ_F.
//!
//! Free rolling is found from the slip alone:
//! 1. the centred moving average m of the slip over [`SMOOTHING_S`] is taken;
//! 2. free-rolling candidates are the samples whose m lies within a band about the
//!    run's baseline (first the median slip of the samples with |m| < 0.02, then the
//!    mean of the free samples); the band is 4 standard deviations of m over the
//!    current free samples (at least [`MIN_BAND`]), started from the slip's
//!    first-difference scatter; the force's moving average must likewise stay within
//!    4 of its standard deviations of its free-rolling level (a ramp moves the force
//!    out of its band long before the noisy slip leaves its own);
//! 3. only contiguous stretches of at least [`MIN_SEGMENT_S`] count, with
//!    [`EDGE_S`] cut off both ends (the tails of a release or spin-up);
//! 4. two rounds of 2–3 refine band and baseline.
//!
//! The noise is then what a centred moving average of [`HIGH_PASS_S`] leaves of the
//! signal within each stretch, scaled for white noise (a slow swing of the wheel after a
//! lagged release, or a decaying force tail, is the wheel's motion, not the sensor's);
//! the slip noise's colour is its lag-1 correlation from var(Δs) = 2·σ²·(1 − φ), and a
//! clearly coloured one (φ ≥ 0.2 pooled over the campaign) has σ_s rescaled for the share
//! of its variance the high-pass keeps ([`correct_colour`]; a colour beyond what the
//! window can tell is taken from the first and second differences). Only
//! the stretches whose slip variance is within [`QUIET_RATIO`] of the quietest one's are
//! used: sensor noise is in all of them alike, the wheel's own swing after a lagged
//! release (fast, at low speed) only in some. A
//! low-passed noise of correlation time well below the window is measured to within a
//! few per cent.

use qualityrail_campaign::Run;

/// Window of the slip's moving average that tells free rolling from a ramp (s).
pub const SMOOTHING_S: f64 = 0.1;
/// Smallest half-width of the free-rolling band about the baseline slip (1).
pub const MIN_BAND: f64 = 5e-4;
/// Shortest stretch of free rolling that counts (s), after the edges are cut.
pub const MIN_SEGMENT_S: f64 = 0.25;
/// Time cut off both ends of every free-rolling stretch (s).
pub const EDGE_S: f64 = 0.15;
/// Slip noise below which the slip channel counts as exact (1). The wheel's own settling
/// after a lagged release at low speed leaves up to ≈ 3·10⁻⁴ of slip motion in free
/// rolling even in an exact recording; 5·10⁻⁴ of slip noise would bias the ordinary fit's
/// x1 by about 0.1 %, so nothing is lost by ignoring it.
pub const EXACT_SLIP_SIGMA: f64 = 5e-4;
/// Slip offset below which no rolling-radius correction is made (1): the settling also
/// shifts the free-rolling mean by up to ≈ 3·10⁻⁴.
pub const NEGLIGIBLE_SLIP_OFFSET: f64 = 5e-4;
/// Window of the centred moving average whose remainder is taken as the noise (s): the
/// wheel's own motion in free rolling is slower, sensor noise faster.
pub const HIGH_PASS_S: f64 = 0.04;
/// Stretches whose slip variance exceeds the quietest one's by more than this factor are
/// taken to hold the wheel's own motion and are not used for the noise (1).
pub const QUIET_RATIO: f64 = 2.0;
/// Least total free rolling a run needs for a noise estimate (s).
pub const MIN_FREE_S: f64 = 0.4;

/// The measurement noise of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunNoise {
    /// The run's name.
    pub run: String,
    /// Mean recorded slip in free rolling (1): the rolling-radius offset ε.
    pub slip_offset: f64,
    /// RMS of the recorded slip about its free-rolling level (1).
    pub slip_sigma: f64,
    /// Mean force in free rolling (N): 0, or a drag such as a rolling resistance.
    pub force_offset_n: f64,
    /// RMS of the recorded force about its free-rolling level (N).
    pub force_sigma_n: f64,
    /// Lag-1 correlation of the slip noise (1): 0 white, towards 1 low-passed (AR(1)).
    pub slip_ar: f64,
    /// Free-rolling samples used.
    pub free_samples: usize,
    /// Free rolling used (s).
    pub free_s: f64,
    /// The free-rolling stretches used, as sample ranges (start, end exclusive).
    pub stretches: Vec<(usize, usize)>,
    /// Whether the run had no estimate of its own and carries its scenario's
    /// ([`borrow_within_scenarios`]; then no stretches and no free samples).
    pub borrowed: bool,
    /// The free-rolling slip statistics the colour correction pools ([`correct_colour`]).
    pub moments: SlipMoments,
}

/// A run's free-rolling slip statistics: sums of squares and their counts.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SlipMoments {
    /// Σ of the squares the high-pass moving average leaves (1).
    pub remainder_ss: f64,
    /// Their count.
    pub remainder_n: usize,
    /// Σ of the squared first differences (1).
    pub diff_ss: f64,
    /// Their count.
    pub diff_n: usize,
    /// Σ of the squared differences two samples apart (1), for a colour beyond
    /// [`max_ar`] ([`correct_colour`]).
    pub diff2_ss: f64,
    /// Their count.
    pub diff2_n: usize,
    /// The high-pass window (samples, odd).
    pub window: usize,
}

impl RunNoise {
    /// The true slip (1) of a recorded slip `recorded` (1): the rolling-radius offset
    /// undone, s = (s' − ε)/(1 + ε), so that a locked wheel stays at −1. On an exact slip
    /// channel (no slip noise to reckon with) an offset below [`NEGLIGIBLE_SLIP_OFFSET`]
    /// is the wheel's own settling and is left; on a noisy one every offset is undone
    /// (its scenario's pooled estimate, [`pool_scenario_offsets`]).
    pub fn true_slip(&self, recorded: f64) -> f64 {
        if self.effective_slip_sigma() == 0.0 && self.slip_offset.abs() < NEGLIGIBLE_SLIP_OFFSET {
            return recorded;
        }
        self.without_offset(recorded)
    }

    /// A recorded slip `recorded` (1) with the rolling-radius offset undone, whatever its
    /// size: s = (s' − ε)/(1 + ε).
    pub fn without_offset(&self, recorded: f64) -> f64 {
        (recorded - self.slip_offset) / (1.0 + self.slip_offset)
    }

    /// The slip noise the fit and the diagnosis reckon with (1): σ_s, or 0 where it is
    /// below [`EXACT_SLIP_SIGMA`] (the slip channel counts as exact).
    pub fn effective_slip_sigma(&self) -> f64 {
        if self.slip_sigma < EXACT_SLIP_SIGMA {
            0.0
        } else {
            self.slip_sigma
        }
    }

    /// Whether the slip channel counts as exact: no noise to reckon with
    /// ([`EXACT_SLIP_SIGMA`]) and no offset to undo ([`NEGLIGIBLE_SLIP_OFFSET`]).
    pub fn slip_is_exact(&self) -> bool {
        self.effective_slip_sigma() == 0.0 && self.slip_offset.abs() < NEGLIGIBLE_SLIP_OFFSET
    }
}

/// Why a run's noise cannot be estimated.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseError(pub String);

impl std::fmt::Display for NoiseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NoiseError {}

/// The moving-average window (samples, odd, ≥ 3) of [`SMOOTHING_S`] at sample step
/// `dt_s` (s).
fn smoothing_window(dt_s: f64) -> usize {
    ((SMOOTHING_S / dt_s).round() as usize).max(3) | 1
}

/// The median sample step of `time` (s); `None` with fewer than 2 samples or no
/// positive step.
fn sample_step(time: &[f64]) -> Option<f64> {
    let mut d: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
    if d.is_empty() {
        return None;
    }
    let mid = d.len() / 2;
    Some(*d.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// Centred moving average of `x` over `w` samples (shrinking at the ends), by prefix sums.
pub fn moving_average(x: &[f64], w: usize) -> Vec<f64> {
    let n = x.len();
    let half = w / 2;
    let mut prefix = vec![0.0; n + 1];
    for i in 0..n {
        prefix[i + 1] = prefix[i] + x[i];
    }
    (0..n)
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(n);
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// The median of `v` (0 when empty).
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The standard deviation of white noise on `x` from its first differences, robustly:
/// 1.4826 × the median |x[i+1] − x[i]| / √2 (a course slow against the step and a few
/// outliers hardly move it); 0 for fewer than two values.
pub fn difference_sigma(x: &[f64]) -> f64 {
    let diffs: Vec<f64> = x.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
    1.4826 * median(diffs) / std::f64::consts::SQRT_2
}

/// The contiguous stretches (start, end exclusive) where `mask` holds (free rolling, a
/// held lock), each at least `min_len` samples after `edge` samples are cut from both ends.
pub fn stretches(mask: &[bool], edge: usize, min_len: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < mask.len() {
        if !mask[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i < mask.len() && mask[i] {
            i += 1;
        }
        let (a, b) = (start + edge, i.saturating_sub(edge));
        if b > a && b - a >= min_len {
            out.push((a, b));
        }
    }
    out
}

/// The free rolling of one run, as [`free_rolling`] finds it.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeRolling {
    /// The contiguous free-rolling stretches, as sample ranges (start, end exclusive),
    /// edges cut.
    pub stretches: Vec<(usize, usize)>,
    /// The run's median sample step (s).
    pub dt_s: f64,
    /// Samples in the stretches.
    pub samples: usize,
    /// Free rolling in the stretches (s): samples × the median step.
    pub free_s: f64,
}

/// Finds the free-rolling stretches of `run` from its slip and force (steps 1–4 of the
/// module documentation): the stretches the noise is estimated from, and those
/// `calibration` takes the rolling radius from. An error names the run when it has
/// non-finite values, no increasing time, no sample near zero slip, or less than
/// [`MIN_FREE_S`] of free rolling.
pub fn free_rolling(run: &Run) -> Result<FreeRolling, NoiseError> {
    let n = run.len();
    let fail = |why: String| Err(NoiseError(format!("run '{}': {why}", run.name)));
    if run.slip.iter().chain(&run.force_n).chain(&run.time_s).any(|v| !v.is_finite()) {
        return fail("non-finite time, slip or force values".into());
    }
    let Some(dt) = sample_step(&run.time_s) else {
        return fail(format!("{n} samples without increasing time: no noise estimate"));
    };
    let w = smoothing_window(dt);
    let edge = (EDGE_S / dt).round() as usize;
    let min_len = ((MIN_SEGMENT_S / dt).round() as usize).max(5);
    let m = moving_average(&run.slip, w);
    let sigma_d = difference_sigma(&run.slip);
    let near: Vec<f64> = run.slip.iter().zip(&m).filter(|(_, m)| m.abs() < 0.02).map(|(s, _)| *s).collect();
    if near.is_empty() {
        return fail("no sample near zero slip: the run has no free rolling to estimate the noise from".into());
    }
    let mut baseline = median(near);
    let mut band = (4.0 * 2.0 * sigma_d / (w as f64).sqrt()).max(MIN_BAND);
    let mf = moving_average(&run.force_n, w);
    let (mut force_level, mut force_band) = (0.0, f64::INFINITY);
    let mut segs = Vec::new();
    for _round in 0..4 {
        let free: Vec<bool> = m
            .iter()
            .zip(&mf)
            .map(|(v, f)| (v - baseline).abs() <= band && (f - force_level).abs() <= force_band)
            .collect();
        let found = stretches(&free, edge, min_len);
        if found.is_empty() {
            if segs.is_empty() {
                band *= 2.0;
                continue;
            }
            break;
        }
        segs = found;
        let idx = || segs.iter().flat_map(|&(a, b)| a..b);
        let count = idx().count() as f64;
        baseline = idx().map(|i| run.slip[i]).sum::<f64>() / count;
        let var_m = idx().map(|i| (m[i] - baseline).powi(2)).sum::<f64>() / count;
        band = (4.0 * var_m.sqrt()).max(MIN_BAND);
        force_level = median(idx().map(|i| run.force_n[i]).collect());
        let mut dev: Vec<f64> = idx().map(|i| (mf[i] - force_level).abs()).collect();
        // 4 robust standard deviations (1.4826·MAD) of the force's moving average.
        force_band = 4.0 * 1.4826 * median(std::mem::take(&mut dev)) + f64::MIN_POSITIVE;
    }
    let samples: usize = segs.iter().map(|(a, b)| b - a).sum();
    let free_s = samples as f64 * dt;
    if free_s < MIN_FREE_S {
        return fail(format!(
            "only {free_s:.2} s of free rolling found (at least {MIN_FREE_S} s are needed to estimate the slip and force noise)"
        ));
    }
    Ok(FreeRolling { stretches: segs, dt_s: dt, samples, free_s })
}

/// Estimates the measurement noise of `run` from its free rolling (see the module
/// documentation). An error names the run when it has less than [`MIN_FREE_S`] of free
/// rolling, non-finite values, or a force channel that is constant there.
pub fn estimate_run(run: &Run) -> Result<RunNoise, NoiseError> {
    let fail = |why: String| Err(NoiseError(format!("run '{}': {why}", run.name)));
    let FreeRolling { stretches: segs, dt_s: dt, samples, free_s } = free_rolling(run)?;
    // The noise: what a centred moving average of HIGH_PASS_S leaves, so that the wheel's
    // own slow motion in free rolling (the spin-up after a lagged release swings for
    // seconds) does not count as sensor noise; white noise keeps (1 − 1/k) of its variance.
    let k = ((HIGH_PASS_S / dt).round() as usize).max(3) | 1;
    let half = k / 2;
    // Per stretch: Σ of squares left by the moving average (slip, force), their count,
    // Σ of squared slip differences and their count, Σ slip, Σ force, samples, Σ of
    // squared slip differences two samples apart and their count.
    let per: Vec<[f64; 10]> = segs
        .iter()
        .map(|&(a, b)| {
            let (slip, force) = (&run.slip[a..b], &run.force_n[a..b]);
            let (ms, mf) = (moving_average(slip, k), moving_average(force, k));
            let mut out = [0.0; 10];
            for i in half..slip.len().saturating_sub(half) {
                out[0] += (slip[i] - ms[i]).powi(2);
                out[1] += (force[i] - mf[i]).powi(2);
                out[2] += 1.0;
            }
            for w in slip.windows(2) {
                out[3] += (w[1] - w[0]).powi(2);
                out[4] += 1.0;
            }
            for w in slip.windows(3) {
                out[8] += (w[2] - w[0]).powi(2);
                out[9] += 1.0;
            }
            out[5] = slip.iter().sum();
            out[6] = force.iter().sum();
            out[7] = slip.len() as f64;
            out
        })
        .collect();
    // Sensor noise is in every stretch alike; the wheel's own motion (the swing after a
    // lagged release, a spin-up overshoot) only in some. The reference is the stretch
    // before the first braking when the run starts in free rolling, else the quietest;
    // a stretch counts when its slip variance is within QUIET_RATIO of the reference's
    // and its mean slip within 5 standard errors of the reference's mean.
    let var_of = |p: &[f64; 10]| if p[2] > 0.0 { p[0] / p[2] } else { f64::INFINITY };
    let mean_of = |p: &[f64; 10]| p[5] / p[7];
    let first_at_start = segs.first().is_some_and(|&(a, _)| run.time_s[a] - run.time_s[0] <= 0.5);
    let reference = if first_at_start {
        0
    } else {
        (0..per.len()).min_by(|&a, &b| var_of(&per[a]).total_cmp(&var_of(&per[b]))).unwrap_or(0)
    };
    let (v_ref, m_ref, n_ref) = (var_of(&per[reference]), mean_of(&per[reference]), per[reference][7]);
    let quiet: Vec<&[f64; 10]> = per
        .iter()
        .filter(|p| {
            let v = var_of(p);
            let se = (v_ref / p[7] + v_ref / n_ref).sqrt();
            v <= QUIET_RATIO * v_ref && v * QUIET_RATIO >= v_ref && (mean_of(p) - m_ref).abs() <= 5.0 * se
        })
        .collect();
    let total = |j: usize| quiet.iter().map(|p| p[j]).sum::<f64>();
    let (ss_slip, ss_force, count, ss_diff, diffs) = (total(0), total(1), total(2) as usize, total(3), total(4) as usize);
    let (sum_slip, sum_force, samples_used) = (total(5), total(6), total(7));
    let (ss_diff2, diffs2) = (total(8), total(9) as usize);
    let scale = 1.0 / (count.max(1) as f64 * (1.0 - 1.0 / k as f64));
    let force_sigma_n = (ss_force * scale).sqrt();
    if force_sigma_n == 0.0 {
        return fail("the force channel is constant in free rolling: its noise cannot be estimated".into());
    }
    let slip_var = ss_slip * scale;
    let slip_sigma = slip_var.sqrt();
    // Lag-1 correlation of an AR(1) noise: var(Δs) = 2·σ²·(1 − φ).
    let slip_ar = if slip_var > 0.0 && diffs > 0 {
        (1.0 - ss_diff / diffs as f64 / (2.0 * slip_var)).clamp(0.0, 0.99)
    } else {
        0.0
    };
    Ok(RunNoise {
        run: run.name.clone(),
        slip_offset: sum_slip / samples_used,
        slip_sigma,
        force_offset_n: sum_force / samples_used,
        force_sigma_n,
        slip_ar,
        free_samples: samples,
        free_s,
        stretches: segs,
        borrowed: false,
        moments: SlipMoments { remainder_ss: ss_slip, remainder_n: count, diff_ss: ss_diff, diff_n: diffs, diff2_ss: ss_diff2, diff2_n: diffs2, window: k },
    })
}

/// Pooled lag-1 correlation φ of the slip noise at and above which [`correct_colour`]
/// rescales σ_s (1): below it the white-noise scale errs by under 4 % in σ_s.
pub const COLOUR_MIN_AR: f64 = 0.2;

/// The share of an AR(1) noise's variance (lag-1 correlation `phi`) that the remainder
/// after a centred moving average of `k` samples keeps (1): 1 − 2·S1/k + S2/k² with S1
/// the correlations summed over the window and S2 over every pair in it; 1 − 1/k for
/// white noise.
pub fn remainder_share(phi: f64, k: usize) -> f64 {
    let half = (k / 2) as i32;
    let s1: f64 = (-half..=half).map(|j| phi.powi(j.abs())).sum();
    let s2: f64 = (1..k).map(|d| 2.0 * (k - d) as f64 * phi.powi(d as i32)).sum::<f64>() + k as f64;
    let k = k as f64;
    1.0 - 2.0 * s1 / k + s2 / (k * k)
}

/// The largest lag-1 correlation [`ar_of_ratio`] returns for a high-pass window of `k`
/// samples (1): a correlation time −1/ln φ of at most k/4 samples. Beyond it the
/// remainder keeps so little of the variance that the ratio hardly changes with φ, and
/// a small error in it (or a noise that is not AR(1)) would inflate σ_s many times.
pub fn max_ar(k: usize) -> f64 {
    (-4.0 / k as f64).exp()
}

/// The lag-1 correlation φ of an AR(1) noise whose mean squared first difference over
/// mean squared high-pass remainder (window `k`) is `ratio`: the root of
/// 2·(1 − φ)/`remainder_share(φ, k)` = ratio, to 0.001, in [0, `max_ar(k)`] (the
/// bound where the ratio lies below); 0 where the ratio is that of white noise or above.
pub fn ar_of_ratio(ratio: f64, k: usize) -> f64 {
    let g = |phi: f64| 2.0 * (1.0 - phi) / remainder_share(phi, k);
    let mut best = 0.0;
    let mut last = g(0.0);
    if ratio >= last {
        return 0.0;
    }
    let top = (max_ar(k) * 1000.0).floor() as usize;
    for i in 1..=top {
        let phi = i as f64 * 1e-3;
        let v = g(phi);
        if v >= last {
            break;
        }
        last = v;
        best = phi;
        if v <= ratio {
            break;
        }
    }
    best
}

/// The largest lag-1 correlation [`ar_of_differences`] returns (1): a correlation time
/// of about 20 samples, far beyond any anti-alias filter's.
pub const MAX_DIFFERENCE_AR: f64 = 0.95;

/// The most d2/d1 an AR(1) noise gives (1): 1 + φ, as φ → 1. A smooth motion gives up
/// to 4 (d2 ≈ (2·Δ)² for a slope Δ per sample).
pub const MAX_AR_DIFFERENCE_RATIO: f64 = 2.0;

/// The lag-1 correlation φ of an AR(1) noise whose mean squared differences one and two
/// samples apart are `d1` and `d2` (1): 2σ²(1 − φ) and 2σ²(1 − φ²), so d2/d1 = 1 + φ;
/// within [0, [`MAX_DIFFERENCE_AR`]]. Unlike [`ar_of_ratio`] it needs no high-pass
/// window, and holds where the noise's correlation time approaches the window's. Where
/// d2/d1 exceeds [`MAX_AR_DIFFERENCE_RATIO`] the differences are not a noise's but the
/// slip still moving, and it gives 0: on the rig's exact relaxation-lag campaign the
/// free-rolling stretches' pooled d2/d1 is 3.8 (the slip settling after a release), which
/// the clamp had taken for φ = 0.95 and whose σ_s it had scaled up.
pub fn ar_of_differences(d1: f64, d2: f64) -> f64 {
    if d1 > 0.0 && d2.is_finite() && d2 / d1 <= MAX_AR_DIFFERENCE_RATIO {
        (d2 / d1 - 1.0).clamp(0.0, MAX_DIFFERENCE_AR)
    } else {
        0.0
    }
}

/// Corrects the slip noise for its colour. The high-pass estimate of σ_s is scaled for
/// white noise; a low-passed noise keeps less of its variance in the remainder (σ_s
/// 22 % low at 1000 Hz for a 20 Hz low-pass, 16 % at 200 Hz, as [`remainder_share`]
/// predicts). Per high-pass window, the runs' statistics are pooled into one φ (the
/// sensor's, measured over the whole campaign to ±0.01 rather than one run's ±0.1);
/// where the ratio of the high-pass remainder to the first differences puts φ at
/// [`max_ar`], the noise is more strongly coloured than that ratio can tell, and φ is
/// taken from the first and second differences instead ([`ar_of_differences`], if that
/// is larger): a 200 Hz recorder's slip noise of φ = 0.85 was held at 0.64 and σ_s 33 %
/// low (the window's remainder keeps 23 % of that noise's variance, not 51 %).
/// Where it is at least [`COLOUR_MIN_AR`], every such run's σ_s becomes
/// √(remainder mean square / share) and its lag-1 correlation that φ. Below, nothing
/// changes. Borrowed estimates ([`borrow_within_scenarios`]) are not touched.
pub fn correct_colour(noise: &mut [Result<RunNoise, NoiseError>]) {
    let mut windows: Vec<usize> = noise.iter().filter_map(|n| n.as_ref().ok()).filter(|n| !n.borrowed).map(|n| n.moments.window).collect();
    windows.sort_unstable();
    windows.dedup();
    for k in windows {
        let members = || noise.iter().filter_map(|n| n.as_ref().ok()).filter(|n| !n.borrowed && n.moments.window == k);
        let (mut r, mut rn, mut d, mut dn, mut d2, mut d2n) = (0.0, 0usize, 0.0, 0usize, 0.0, 0usize);
        for n in members() {
            r += n.moments.remainder_ss;
            rn += n.moments.remainder_n;
            d += n.moments.diff_ss;
            dn += n.moments.diff_n;
            d2 += n.moments.diff2_ss;
            d2n += n.moments.diff2_n;
        }
        if r <= 0.0 || rn == 0 || dn == 0 {
            continue;
        }
        let d1 = d / dn as f64;
        let mut phi = ar_of_ratio(d1 / (r / rn as f64), k);
        if phi >= max_ar(k) - 1e-3 && d2n > 0 {
            phi = phi.max(ar_of_differences(d1, d2 / d2n as f64));
        }
        if phi < COLOUR_MIN_AR {
            continue;
        }
        let share = remainder_share(phi, k);
        for n in noise.iter_mut().filter_map(|n| n.as_mut().ok()).filter(|n| !n.borrowed && n.moments.window == k) {
            n.slip_sigma = (n.moments.remainder_ss / (n.moments.remainder_n.max(1) as f64 * share)).sqrt();
            n.slip_ar = phi;
        }
    }
}

/// The noise of every run of a campaign, in run order: each an estimate or the reason
/// there is none, the slip offsets pooled per scenario ([`pool_scenario_offsets`]).
pub fn estimate_all(runs: &[Run]) -> Vec<Result<RunNoise, NoiseError>> {
    let refs: Vec<&Run> = runs.iter().collect();
    estimate_runs(&refs)
}

/// [`estimate_all`] for runs given by reference: each run's estimate, the slip noise
/// corrected for its colour ([`correct_colour`]), the offsets pooled per scenario, and
/// the scenario's noise for runs without an estimate ([`borrow_within_scenarios`]).
pub fn estimate_runs(runs: &[&Run]) -> Vec<Result<RunNoise, NoiseError>> {
    let mut out: Vec<Result<RunNoise, NoiseError>> = runs.iter().map(|r| estimate_run(r)).collect();
    correct_colour(&mut out);
    let mut known: Vec<Option<&mut RunNoise>> = out.iter_mut().map(|r| r.as_mut().ok()).collect();
    pool_scenario_offsets(runs, &mut known);
    borrow_within_scenarios(runs, &mut out);
    out
}

/// The median of `values` (upper middle for an even count); 0 if empty.
fn median_of(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(0.0)
}

/// Gives each run without an estimate of its own (too little free rolling, most often)
/// the noise of its scenario's runs that have one: the median slip noise σ_s, its
/// lag-1 correlation, force noise and force offset, and the scenario's slip offset ε
/// (their median, pooled by [`pool_scenario_offsets`] before). The slip sensor, the load
/// cell and the wheel are the same within a scenario; taking such a run's slip as exact
/// instead leaves it with the errors-in-variables bias of the ordinary fit (x1 +5 %
/// measured on a scenario where two of three runs had 0.3 s of free rolling, 1000 Hz,
/// low-passed slip noise). `noise[i]` is for `runs[i]`; a borrowed estimate says so
/// ([`RunNoise::borrowed`], [`borrowed_note`]). A run whose scenario has no estimate
/// keeps its error.
pub fn borrow_within_scenarios(runs: &[&Run], noise: &mut [Result<RunNoise, NoiseError>]) {
    for i in 0..runs.len() {
        if noise[i].is_ok() {
            continue;
        }
        let own: Vec<&RunNoise> = (0..runs.len())
            .filter(|&j| runs[j].scenario == runs[i].scenario)
            .filter_map(|j| noise[j].as_ref().ok().filter(|n| !n.borrowed))
            .collect();
        if own.is_empty() {
            continue;
        }
        let median = |f: fn(&RunNoise) -> f64| median_of(own.iter().map(|n| f(n)).collect());
        noise[i] = Ok(RunNoise {
            run: runs[i].name.clone(),
            slip_offset: median(|n| n.slip_offset),
            slip_sigma: median(|n| n.slip_sigma),
            force_offset_n: median(|n| n.force_offset_n),
            force_sigma_n: median(|n| n.force_sigma_n),
            slip_ar: median(|n| n.slip_ar),
            free_samples: 0,
            free_s: 0.0,
            stretches: Vec::new(),
            borrowed: true,
            moments: SlipMoments::default(),
        });
    }
}

/// Words every [`borrowed_note`] holds, for a caller that notes those runs itself.
pub const BORROWED_NOTE_WORDS: &str = "too little free rolling of their own";

/// The note for the runs (by name) that carry their scenario's noise
/// ([`borrow_within_scenarios`]), out of `total` runs; `None` without any.
pub fn borrowed_note(borrowed: &[&str], total: usize) -> Option<String> {
    if borrowed.is_empty() {
        return None;
    }
    Some(format!(
        "{} of {total} runs have {BORROWED_NOTE_WORDS} to estimate the measurement noise; the noise \
         and slip offset of their scenario's other runs stand for theirs: {}{}",
        borrowed.len(),
        borrowed.iter().take(3).map(|r| format!("'{r}'")).collect::<Vec<_>>().join(", "),
        if borrowed.len() > 3 { ", …" } else { "" }
    ))
}

/// Replaces each run's slip offset ε by its scenario's, the free-rolling samples'
/// weighted mean over the scenario's runs with an estimate (`noise[i]` for `runs[i]`),
/// where those runs' slip is noisy: the rolling-radius error belongs to the wheel at
/// the scenario's load and speed, not to one run, and one run's 0.5–1 s of free rolling
/// leaves ε uncertain by σ_s/√n ≈ 2·10⁻⁴ at σ_s = 0.003 and 200 Hz — the pooled mean
/// of three runs by √3 less. Exact slip channels keep their own (settling) offsets.
pub fn pool_scenario_offsets(runs: &[&Run], noise: &mut [Option<&mut RunNoise>]) {
    let mut scenarios: Vec<&str> = Vec::new();
    for r in runs {
        if !scenarios.contains(&r.scenario.as_str()) {
            scenarios.push(&r.scenario);
        }
    }
    for sc in scenarios {
        let members: Vec<usize> = (0..runs.len())
            .filter(|&i| runs[i].scenario == sc && noise[i].as_ref().is_some_and(|n| n.effective_slip_sigma() > 0.0))
            .collect();
        let weight: f64 = members.iter().map(|&i| noise[i].as_ref().map_or(0.0, |n| n.free_samples as f64)).sum();
        if members.len() < 2 || weight == 0.0 {
            continue;
        }
        let pooled = members.iter().map(|&i| noise[i].as_ref().map_or(0.0, |n| n.slip_offset * n.free_samples as f64)).sum::<f64>() / weight;
        for &i in &members {
            if let Some(n) = noise[i].as_mut() {
                n.slip_offset = pooled;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use qualityrail_campaign::Sample;

    /// A deterministic near-Gaussian source of unit variance (the sum of 12 uniforms − 6,
    /// from a 64-bit LCG seeded with `seed`).
    fn gaussian_source(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            (0..12)
                .map(|_| {
                    state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                })
                .sum::<f64>()
                - 6.0
        }
    }

    /// A run at 200 Hz: 1 s free rolling, a 1 s slip ramp to −0.3, 0.5 s back, 1 s free;
    /// recorded slip with offset `eps` and noise from `noise(i)`.
    fn run(eps: f64, slip_noise: &dyn Fn(usize) -> f64, force_sigma: f64) -> Run {
        let mut r = Run::new("r1", "s");
        let dt = 0.005;
        let mut state = 99u64;
        let mut uniform = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for i in 0..700 {
            let t = i as f64 * dt;
            let s = if t < 1.0 {
                0.0
            } else if t < 2.0 {
                -0.3 * (t - 1.0)
            } else if t < 2.5 {
                -0.3 * (1.0 - (t - 2.0) / 0.5)
            } else {
                0.0
            };
            let recorded = (1.0 + eps) * (1.0 + s) - 1.0 + slip_noise(i);
            r.push(Sample {
                time_s: t,
                slip: recorded,
                load_n: 20_000.0,
                speed_mps: 2.0,
                wetness: 0.0,
                force_n: 100_000.0 * s + force_sigma * uniform() * 12f64.sqrt(),
            });
        }
        r
    }

    #[test]
    fn exact_slip_has_no_noise() {
        let n = estimate_run(&run(0.0, &|_| 0.0, 50.0)).unwrap();
        assert_eq!(n.slip_sigma, 0.0);
        assert_eq!(n.slip_offset, 0.0);
        assert!(n.slip_is_exact());
        assert!((n.force_sigma_n / 50.0 - 1.0).abs() < 0.15, "{n:?}");
        assert!(n.free_s > 1.2, "{n:?}");
    }

    #[test]
    fn offset_and_noise_recovered() {
        // Deterministic ±σ√3 uniform noise of RMS 0.003.
        let mut state = 7u64;
        let noise: Vec<f64> = (0..700)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                0.003 * 12f64.sqrt() * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
            })
            .collect();
        let n = estimate_run(&run(0.0015, &|i| noise[i], 100.0)).unwrap();
        assert!((n.slip_offset - 0.0015).abs() < 3e-4, "{n:?}");
        assert!((n.slip_sigma / 0.003 - 1.0).abs() < 0.12, "{n:?}");
        assert!((n.force_sigma_n / 100.0 - 1.0).abs() < 0.15, "{n:?}");
        assert!((n.true_slip(-1.0) + 1.0).abs() < 1e-12);
        assert!(n.true_slip(n.slip_offset).abs() < 1e-15);
        assert!(!n.slip_is_exact());
    }

    #[test]
    fn too_little_free_rolling_is_an_error() {
        let mut r = run(0.0, &|_| 0.0, 50.0);
        for s in r.slip.iter_mut() {
            *s -= 0.2;
        }
        let e = estimate_run(&r).unwrap_err();
        assert!(e.0.contains("run 'r1'"), "{e}");
        let mut r = run(0.0, &|_| 0.0, 0.0);
        r.force_n.iter_mut().for_each(|f| *f = 0.0);
        assert!(estimate_run(&r).unwrap_err().0.contains("constant"));
    }

    #[test]
    fn offsets_are_pooled_per_scenario_on_a_noisy_slip_channel_only() {
        let noisy = |i: usize| 0.003 * ((i * 7919) % 13) as f64 / 6.0 - 0.003;
        let mut runs = vec![run(0.0004, &noisy, 50.0), run(0.0008, &noisy, 50.0), run(0.0004, &|_| 0.0, 50.0), run(0.0008, &|_| 0.0, 50.0)];
        for (k, r) in runs.iter_mut().enumerate() {
            r.name = format!("r{k}");
            r.scenario = if k < 2 { "noisy".into() } else { "exact".into() };
        }
        let own: Vec<RunNoise> = runs.iter().map(|r| estimate_run(r).unwrap()).collect();
        let pooled: Vec<RunNoise> = estimate_all(&runs).into_iter().map(Result::unwrap).collect();
        let mean = (own[0].slip_offset * own[0].free_samples as f64 + own[1].slip_offset * own[1].free_samples as f64)
            / (own[0].free_samples + own[1].free_samples) as f64;
        assert!((pooled[0].slip_offset - mean).abs() < 1e-15 && (pooled[1].slip_offset - mean).abs() < 1e-15);
        assert!((mean - 0.0006).abs() < 2e-4, "{mean}");
        // The exact channel keeps each run's own offset, and one below 5e-4 is not undone.
        assert_eq!((pooled[2].slip_offset, pooled[3].slip_offset), (own[2].slip_offset, own[3].slip_offset));
        assert_eq!(pooled[2].true_slip(-0.1), -0.1);
        // On the noisy channel even a small offset is undone.
        assert!((pooled[0].true_slip(mean)).abs() < 1e-15);
    }

    /// The share of white noise is 1 − 1/k; an AR(1) series of known φ has its φ and σ
    /// recovered from the two statistics the runs carry.
    #[test]
    fn the_colour_of_an_ar1_noise_is_recovered() {
        for k in [5, 9, 41] {
            assert!((remainder_share(0.0, k) - (1.0 - 1.0 / k as f64)).abs() < 1e-15);
        }
        let mut gauss = gaussian_source(7);
        let (phi, sigma, k): (f64, f64, usize) = (0.85, 0.004, 41);
        let mut x = vec![0.0; 200_000];
        for i in 1..x.len() {
            x[i] = phi * x[i - 1] + sigma * (1.0 - phi * phi).sqrt() * gauss();
        }
        let ma = moving_average(&x, k);
        let inner = k / 2..x.len() - k / 2;
        let r = inner.clone().map(|i| (x[i] - ma[i]).powi(2)).sum::<f64>() / inner.len() as f64;
        let d = x.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum::<f64>() / (x.len() - 1) as f64;
        let found = ar_of_ratio(d / r, k);
        assert!((found - phi).abs() < 0.01, "{found}");
        let s = (r / remainder_share(found, k)).sqrt();
        assert!((s / sigma - 1.0).abs() < 0.03, "{s}");
        // Scaled for white noise instead, σ is about 20 % low.
        assert!((r / (1.0 - 1.0 / k as f64)).sqrt() < 0.85 * sigma);
        assert_eq!(ar_of_ratio(2.0 / (1.0 - 1.0 / k as f64), k), 0.0, "white");
        // A ratio below what any φ up to the bound gives stops at the bound.
        assert!((ar_of_ratio(1e-3, 9) - max_ar(9)).abs() < 1e-3 && max_ar(9) < 0.65);
    }

    /// A slip noise more strongly coloured than the high-pass window can tell (φ = 0.85 at
    /// 200 Hz: the window is 9 samples, whose bound is 0.64) has its φ and σ from the
    /// first and second differences, pooled over the runs.
    #[test]
    fn a_colour_beyond_the_window_is_taken_from_the_differences() {
        let (phi, sigma) = (0.85, 0.002);
        let mut gauss = gaussian_source(11);
        let runs: Vec<Run> = (0..30)
            .map(|j| {
                let mut e = sigma * gauss();
                let noise: Vec<f64> = (0..700)
                    .map(|_| {
                        e = phi * e + sigma * (1.0 - phi * phi).sqrt() * gauss();
                        e
                    })
                    .collect();
                let mut r = run(0.0, &|i| noise[i], 50.0);
                r.name = format!("r{j}");
                r
            })
            .collect();
        let refs: Vec<&Run> = runs.iter().collect();
        let found: Vec<RunNoise> = estimate_runs(&refs).into_iter().map(|n| n.unwrap()).collect();
        assert_eq!(found[0].moments.window, 9);
        assert!(max_ar(9) < 0.65);
        assert!((found[0].slip_ar - phi).abs() < 0.03, "φ {}", found[0].slip_ar);
        let sigmas: Vec<f64> = found.iter().map(|n| n.slip_sigma).collect();
        let median = median_of(sigmas);
        assert!((median / sigma - 1.0).abs() < 0.06, "σ {median}");
        // The differences of white noise give no colour.
        assert_eq!(ar_of_differences(2.0, 2.0), 0.0);
        assert!((ar_of_differences(2.0 * (1.0 - 0.85), 2.0 * (1.0 - 0.85 * 0.85)) - 0.85).abs() < 1e-12);
    }

    /// Free rolling whose slip is still moving (a drift whose steps are themselves
    /// correlated, φ 0.5: the high-pass ratio puts φ at its bound) is not taken for a
    /// colour beyond the window: its d2/d1, 2·(1 + 0.5), is above an AR(1) noise's 2, and
    /// φ stays the ratio's.
    #[test]
    fn a_slip_still_moving_is_not_taken_for_a_colour_beyond_the_window() {
        let mut gauss = gaussian_source(5);
        let runs: Vec<Run> = (0..30)
            .map(|j| {
                let (mut step, mut x) = (0.0, 0.0);
                let noise: Vec<f64> = (0..700)
                    .map(|_| {
                        step = 0.5 * step + 2e-5 * gauss();
                        x += step;
                        x
                    })
                    .collect();
                let mut r = run(0.0, &|i| noise[i], 50.0);
                r.name = format!("r{j}");
                r
            })
            .collect();
        let refs: Vec<&Run> = runs.iter().collect();
        let (d1, d2): (f64, f64) = refs.iter().map(|r| estimate_run(r).unwrap().moments).fold((0.0, 0.0), |(a, b), m| (a + m.diff_ss / m.diff_n as f64, b + m.diff2_ss / m.diff2_n as f64));
        assert!(d2 / d1 > MAX_AR_DIFFERENCE_RATIO, "d2/d1 {}", d2 / d1);
        let found: Vec<RunNoise> = estimate_runs(&refs).into_iter().map(|n| n.unwrap()).collect();
        assert!((found[0].slip_ar - max_ar(9)).abs() < 2e-3, "φ {}", found[0].slip_ar);
        assert_eq!(ar_of_differences(1.0, 3.8), 0.0);
        assert!((ar_of_differences(1.0, 1.99) - MAX_DIFFERENCE_AR).abs() < 1e-12);
    }

    /// White slip noise is left as the high-pass estimate gave it, bit for bit.
    #[test]
    fn white_slip_noise_is_not_rescaled() {
        // A hash of the sample index, uniform in ±0.005 (σ ≈ 0.0029).
        let white = |i: usize| {
            let h = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(29).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            0.01 * ((h >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        let runs = [run(0.0, &white, 50.0), run(0.0, &white, 50.0)];
        let own: Vec<RunNoise> = runs.iter().map(|r| estimate_run(r).unwrap()).collect();
        let mut all: Vec<Result<RunNoise, NoiseError>> = own.iter().cloned().map(Ok).collect();
        correct_colour(&mut all);
        assert_eq!(all[0].as_ref().unwrap(), &own[0]);
    }

    /// A run with too little free rolling carries its scenario's noise and offset (the
    /// median of its runs with an estimate); one alone in its scenario keeps its error.
    #[test]
    fn a_run_without_free_rolling_borrows_its_scenarios_noise() {
        let noisy = |i: usize| 0.003 * ((i * 7919) % 13) as f64 / 6.0 - 0.003;
        let mut runs = vec![run(0.0006, &noisy, 50.0), run(0.0006, &noisy, 70.0), run(0.0006, &noisy, 60.0), run(0.0006, &noisy, 60.0)];
        for (k, r) in runs.iter_mut().enumerate() {
            r.name = format!("r{k}");
            r.scenario = if k < 3 { "a".into() } else { "b".into() };
        }
        // r2 and r3 start braking at once and never roll free again for 0.4 s.
        for r in &mut runs[2..] {
            let keep = r.time_s.iter().position(|&t| t >= 1.0).unwrap();
            for column in [&mut r.time_s, &mut r.slip, &mut r.load_n, &mut r.speed_mps, &mut r.wetness, &mut r.force_n] {
                column.drain(..keep);
                column.truncate(column.len() - 150);
            }
        }
        assert!(estimate_run(&runs[2]).is_err() && estimate_run(&runs[3]).is_err());
        let all = estimate_all(&runs);
        let (r0, r1) = (all[0].as_ref().unwrap(), all[1].as_ref().unwrap());
        let r2 = all[2].as_ref().expect("borrowed");
        assert!(r2.borrowed && !r0.borrowed && r2.stretches.is_empty() && r2.free_samples == 0);
        assert_eq!(r2.run, "r2");
        assert_eq!(r2.slip_offset, r0.slip_offset, "the scenario's pooled offset");
        assert_eq!(r2.force_sigma_n, r0.force_sigma_n.max(r1.force_sigma_n), "median of two: the upper");
        assert!(all[3].is_err(), "alone in its scenario");
    }
}
