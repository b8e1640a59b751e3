//! The gap metric's pieces: the noise shares of the two bands, the phase independence of
//! the Hann-window power, the high band pooled in cells, the paired t statistic and the
//! braking phases.

use qualityrail_diagnosis::metric::{paired_t, window_powers, Normal};
use qualityrail_diagnosis::phases::{classify, Phase};
use qualityrail_diagnosis::series::{low_band_samples, noise_shares, split};

#[test]
fn noise_shares_match_the_variance_of_filtered_white_noise() {
    let w = low_band_samples(0.002);
    let mut rng = Normal::new(7);
    let x: Vec<f64> = (0..400_000).map(|_| rng.sample()).collect();
    let (low, high) = split(&x, w);
    let var = |v: &[f64]| v[1000..v.len() - 1000].iter().map(|a| a * a).sum::<f64>() / (v.len() - 2000) as f64;
    let (l, h) = noise_shares(w);
    assert!((var(&low) / l - 1.0).abs() < 0.05, "low band: {} vs {l}", var(&low));
    assert!((var(&high) / h - 1.0).abs() < 0.01, "high band: {} vs {h}", var(&high));
    assert!(l < 0.05 && h > 0.95, "a narrow low band: {l}, {h}");
}

#[test]
fn window_power_of_a_tone_does_not_depend_on_its_phase() {
    let dt = 0.002;
    let win = (0.4 / dt) as usize;
    let mut powers = Vec::new();
    for k in 0..16 {
        let phase = k as f64 * std::f64::consts::PI / 8.0;
        let x: Vec<f64> = (0..win).map(|i| (2.0 * std::f64::consts::PI * 18.0 * i as f64 * dt + phase).sin()).collect();
        powers.push(window_powers(&x, win)[0].1);
    }
    for p in &powers {
        assert!((p - 0.5).abs() < 0.5 * 2e-3, "tone power {p} differs from 0.5 by more than 0.2 %");
    }
    // A rectangular window would not do: the same tone's plain mean square varies by ≈ 2 %.
    let plain: Vec<f64> = (0..16)
        .map(|k| {
            let phase = k as f64 * std::f64::consts::PI / 8.0;
            (0..win).map(|i| (2.0 * std::f64::consts::PI * 18.0 * i as f64 * dt + phase).sin().powi(2)).sum::<f64>() / win as f64
        })
        .collect();
    let spread = plain.iter().cloned().fold(f64::MIN, f64::max) - plain.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 0.01, "the rectangular spread {spread} should be visible");
}

#[test]
fn paired_t_sees_a_consistent_improvement_and_not_noise() {
    let before: Vec<f64> = (0..20).map(|i| 10.0 + (i % 3) as f64).collect();
    let better: Vec<f64> = before.iter().enumerate().map(|(i, b)| b - 2.0 - 0.1 * (i % 2) as f64).collect();
    assert!(paired_t(&before, &better) > 10.0);
    let mut rng = Normal::new(3);
    let same: Vec<f64> = before.iter().map(|b| b + 0.5 * rng.sample()).collect();
    assert!(paired_t(&before, &same).abs() < 3.0);
    assert_eq!(paired_t(&before[..2], &better[..2]), 0.0, "fewer than 3 units");
}

#[test]
fn braking_phases_follow_the_slip() {
    // free, ramp to lock, hold, release, free, second braking.
    let mut slip = vec![0.0; 10];
    slip.extend((1..=9).map(|k| -0.1 * k as f64));
    slip.extend(vec![-1.0; 5]);
    slip.extend([-0.5, -0.2, -0.05]);
    slip.extend(vec![0.0; 5]);
    slip.extend([-0.3, -0.95, -0.4, 0.0]);
    let (phases, braking) = classify(&slip);
    assert_eq!(phases[0], Phase::FreeRolling);
    assert_eq!(phases[12], Phase::Ramp);
    assert_eq!(phases[20], Phase::Hold);
    assert_eq!(phases[25], Phase::Release);
    assert_eq!(phases[28], Phase::FreeRolling);
    assert_eq!(braking[12], 0);
    // Indices: 0–9 free, 10–17 ramp, 18–23 hold (|s| ≥ 0.9), 24–26 release, 27–31 free,
    // 32 ramp, 33 hold, 34 release, 35 free.
    assert_eq!(phases[17], Phase::Ramp);
    assert_eq!(phases[18], Phase::Hold);
    assert_eq!(phases[32], Phase::Ramp);
    assert_eq!(braking[32], 1, "the second braking is counted");
    assert_eq!(phases[33], Phase::Hold);
    assert_eq!(phases[34], Phase::Release);
}

#[test]
fn a_spectral_line_is_found_and_a_smooth_decay_is_not() {
    use qualityrail_diagnosis::spectrum::line;
    let freqs: Vec<f64> = (0..=476).map(|k| 1.0 + 0.25 * k as f64).collect();
    let mut rng = Normal::new(5);
    let noise: Vec<f64> = freqs.iter().map(|_| 1.0 + 0.2 * rng.sample().abs()).collect();
    let mut with_line = noise.clone();
    let k = freqs.iter().position(|f| *f == 18.0).unwrap();
    with_line[k] = 40.0;
    with_line[k - 1] = 15.0;
    with_line[k + 1] = 12.0;
    assert_eq!(line(&freqs, &with_line), Some(18.0));
    assert_eq!(line(&freqs, &noise), None, "white noise has no line");
    // A transient's smooth 1/f² decay is not a line, though its maximum is 10⁴ × its median.
    let decay: Vec<f64> = freqs.iter().zip(&noise).map(|(f, n)| 1e4 / (f * f) * n).collect();
    assert_eq!(line(&freqs, &decay), None);
}

/// A braking run at 125 Hz: 1 s free rolling, a ramp to lock over 1 s, 2 s locked, back
/// within 0.2 s and 0.5 s free; force = white noise σ + a narrow-band random oscillation
/// (a complex AR(1) resonator at 15 Hz, 2 Hz wide: its envelope is Rayleigh, not constant)
/// of unit variance times `amplitude` past |s| = 0.2; with `tone`, a 15 Hz tone of unit
/// variance instead.
fn judder_run(k: usize, amplitude: f64, sigma: f64, tone: bool, rng: &mut Normal) -> qualityrail_campaign::Run {
    use std::f64::consts::PI;
    let dt = 0.008;
    let mut run = qualityrail_campaign::Run::new(&format!("r{k}"), if k % 2 == 0 { "a" } else { "b" });
    let (beta, f) = (PI * 2.0, 15.0);
    let (rot_re, rot_im) = ((-beta * dt).exp() * (2.0 * PI * f * dt).cos(), (-beta * dt).exp() * (2.0 * PI * f * dt).sin());
    let q = (1.0 - (-2.0 * beta * dt).exp()).sqrt();
    let (mut zr, mut zi) = (rng.sample() / 2f64.sqrt(), rng.sample() / 2f64.sqrt());
    for i in 0..588 {
        let t = i as f64 * dt;
        let s = if t < 1.0 { 0.0 } else if t < 2.0 { -(t - 1.0) } else if t < 4.0 { -1.0 } else if t < 4.2 { -(4.2 - t) / 0.2 } else { 0.0 };
        let (r, im) = (zr * rot_re - zi * rot_im, zr * rot_im + zi * rot_re);
        zr = r + q * rng.sample() / 2f64.sqrt();
        zi = im + q * rng.sample() / 2f64.sqrt();
        let env = if s.abs() > 0.2 { 1.0 } else { 0.0 };
        run.time_s.push(t);
        run.slip.push(s);
        run.load_n.push(25_000.0);
        run.speed_mps.push(2.0);
        run.wetness.push(0.0);
        let z = if tone { (2.0 * PI * f * t).sin() } else { zr };
        run.force_n.push(sigma * rng.sample() + amplitude * env * 2f64.sqrt() * z);
    }
    run
}

/// A model of [`judder_run`]: no smooth force, and a 15 Hz tone of power `tone_power` (N²)
/// past |s| = 0.2.
fn tone_prediction(run: &qualityrail_campaign::Run, tone_power: f64) -> qualityrail_diagnosis::series::Prediction {
    let oscillation_n = run
        .time_s
        .iter()
        .zip(&run.slip)
        .map(|(t, s)| if s.abs() > 0.2 { (2.0 * tone_power).sqrt() * (2.0 * std::f64::consts::PI * 15.0 * t).sin() } else { 0.0 })
        .collect();
    qualityrail_diagnosis::series::Prediction { smooth_n: vec![0.0; run.len()], oscillation_n }
}

/// The high band's cells: a random-envelope oscillation scored against a tone of its mean
/// power leaves little of its power (per window it would leave about half), a tone of half
/// the power leaves about half, none leaves all; the units' shares add up to the pool.
#[test]
fn pooled_cells_score_the_mean_power_of_a_random_oscillation() {
    use qualityrail_diagnosis::metric::{pool, pooled_gap_sq, units};
    use qualityrail_diagnosis::noise::RunWeights;
    let (amplitude, sigma) = (500.0, 50.0);
    let mut rng = Normal::new(11);
    let runs: Vec<_> = (0..12).map(|k| judder_run(k, amplitude, sigma, false, &mut rng)).collect();
    // Tone power a²/2 = amplitude² (the oscillation's variance) where it is on.
    let score = |tone_power: f64| {
        let mut all = Vec::new();
        for run in &runs {
            all.extend(units(run, &tone_prediction(run, tone_power), &RunWeights::white(sigma, run.len())));
        }
        let per_window = all.iter().flat_map(|u| u.window_excess.iter().map(|(_, e)| e.abs())).sum::<f64>()
            / all.iter().map(|u| u.windows).sum::<usize>() as f64;
        let pooled = pool(all);
        let cells: std::collections::BTreeMap<_, (f64, usize)> = pooled.iter().flat_map(|u| u.window_excess.iter()).fold(Default::default(), |mut m, (c, e)| {
            let v = m.entry(*c).or_insert((0.0, 0));
            v.0 += e;
            v.1 += 1;
            m
        });
        let by_cells: f64 = cells.values().map(|(s, _)| s.abs()).sum();
        let by_units: f64 = pooled.iter().map(|u| u.power_excess).sum();
        assert!((by_cells - by_units).abs() < 1e-9 * by_cells.max(1.0), "{by_cells} vs {by_units}");
        let windows = pooled.iter().map(|u| u.windows).sum::<usize>() as f64;
        // The high band's part of the gap², as a share of the oscillation's power over
        // every window (on in about 2.7 s of each 4.7 s run).
        let high = pooled_gap_sq(&pooled) - pooled.iter().map(|u| u.low_sq).sum::<f64>() / pooled.iter().map(|u| u.samples).sum::<usize>() as f64;
        assert!((high - by_units / windows).abs() < 1e-6 * high.abs().max(1.0));
        (high / (amplitude * amplitude), per_window / (amplitude * amplitude))
    };
    let (matched, matched_per_window) = score(amplitude * amplitude);
    let (half, _) = score(0.5 * amplitude * amplitude);
    let (missing, _) = score(0.0);
    assert!(matched_per_window > 0.2, "per window the random envelope leaves {matched_per_window}");
    assert!(matched < 0.1 && matched < 0.3 * matched_per_window, "pooled: {matched} (per window {matched_per_window})");
    assert!((0.2..0.4).contains(&half), "half the power: {half}");
    assert!((0.45..0.7).contains(&missing), "no model: {missing}");
}

/// The random-oscillation allowance: against a model of the right mean power, most of
/// what a random-envelope oscillation leaves in the pooled high band is its own scatter,
/// which the allowance counts (here 0.050 of the 0.079 left); a tone of the right power
/// leaves only the scatter of the noise's cross term with the tone (0.0027), which an exact
/// model leaves too and the allowance counts (0.0021); a model without an oscillation gets
/// none, however much the data scatter.
#[test]
fn the_random_allowance_counts_a_random_oscillations_scatter_and_not_a_tones() {
    use qualityrail_diagnosis::metric::{noise_floor_cells, pooled_gap_sq, random_allowance_sq, units};
    use qualityrail_diagnosis::noise::RunWeights;
    let (amplitude, sigma) = (500.0, 50.0);
    let mut rng = Normal::new(11);
    let random: Vec<_> = (0..12).map(|k| judder_run(k, amplitude, sigma, false, &mut rng)).collect();
    let tone: Vec<_> = (0..12).map(|k| judder_run(k, amplitude, sigma, true, &mut rng)).collect();
    // (high band's part of the gap², allowance), both as shares of the oscillation's power.
    let score = |runs: &[qualityrail_campaign::Run], tone_power: f64| {
        let weights: Vec<RunWeights> = runs.iter().map(|r| RunWeights::white(sigma, r.len())).collect();
        let (_, noise_cells) = noise_floor_cells(&runs.iter().collect::<Vec<_>>(), &weights);
        let mut all = Vec::new();
        for (run, w) in runs.iter().zip(&weights) {
            all.extend(units(run, &tone_prediction(run, tone_power), w));
        }
        let low = all.iter().map(|u| u.low_sq).sum::<f64>() / all.iter().map(|u| u.samples).sum::<usize>() as f64;
        let a2 = amplitude * amplitude;
        ((pooled_gap_sq(&all) - low) / a2, random_allowance_sq(&all, &noise_cells) / a2)
    };
    let (high, allowance) = score(&random, amplitude * amplitude);
    assert!(high > 0.01, "the random envelope leaves {high} of its power in the pooled high band");
    assert!(allowance > 0.5 * high && allowance <= high, "allowance {allowance} of the {high} left");
    let (tone_high, tone_allowance) = score(&tone, amplitude * amplitude);
    assert!(tone_high < 0.01, "a matched tone leaves {tone_high}");
    assert!(tone_allowance <= tone_high && tone_allowance < 0.1 * allowance, "a tone's allowance: {tone_allowance} of {tone_high}");
    let (missing, none) = score(&random, 0.0);
    assert!(missing > 0.4, "no model: {missing}");
    assert_eq!(none, 0.0, "no model oscillation, no allowance");
}
