//! Causal low-pass filters of the recorder, run on the rig's fine internal signals (and by
//! the diagnosis on a model force at the recorded rate, as a force channel's response).
//!
//! A real recorder's analogue filters act before the sampling and are causal: they delay
//! what they pass (a first-order low-pass with cut-off fc by 1/(2π·fc) at low
//! frequencies, a second-order Butterworth by √2/(2π·fc)). Both start at rest at the
//! signal's first value, as a filter that has seen the free rolling before the record.

use std::f64::consts::{FRAC_1_SQRT_2, PI};
#[cfg(test)]
use std::f64::consts::SQRT_2;

/// `x` (sampled every `h_s` s) through a first-order low-pass with cut-off `fc_hz` (Hz):
/// the exact discretisation of τ·dy/dt = x − y, τ = 1/(2π·fc), each sample held over the
/// step that ends at it.
pub fn first_order(x: &[f64], fc_hz: f64, h_s: f64) -> Vec<f64> {
    let Some(&first) = x.first() else {
        return Vec::new();
    };
    let approach = -(-2.0 * PI * fc_hz * h_s).exp_m1();
    let mut y = first;
    x.iter()
        .map(|&v| {
            y += (v - y) * approach;
            y
        })
        .collect()
}

/// The coefficients b0 (b1 = 2·b0, b2 = b0), a1, a2 of [`second_order`] at natural
/// frequency `fn_hz` (Hz), damping ratio `damping` (1) and step `h_s` (s).
fn second_order_coefficients(fn_hz: f64, damping: f64, h_s: f64) -> (f64, f64, f64) {
    let k = (PI * fn_hz * h_s).tan();
    let two_zeta = 2.0 * damping;
    let norm = 1.0 / (1.0 + two_zeta * k + k * k);
    (k * k * norm, 2.0 * (k * k - 1.0) * norm, (1.0 - two_zeta * k + k * k) * norm)
}

/// `x` (sampled every `h_s` s) through a second-order Butterworth low-pass with cut-off
/// `fc_hz` (Hz; below half the sample rate): [`second_order`] at damping 1/√2.
pub fn butterworth2(x: &[f64], fc_hz: f64, h_s: f64) -> Vec<f64> {
    second_order(x, fc_hz, FRAC_1_SQRT_2, h_s)
}

/// `x` (sampled every `h_s` s) through the second-order low-pass ω²/(s² + 2ζω·s + ω²) with
/// natural frequency `fn_hz` = ω/2π (Hz; below half the sample rate) and damping ratio
/// `damping` = ζ (1): the bilinear transform with ω pre-warped, a direct-form-I biquad.
/// ζ = 1/√2 is the Butterworth; below it the filter rings, as a force transducer's
/// mechanical resonance does (a step overshoots by exp(−πζ/√(1 − ζ²))).
pub fn second_order(x: &[f64], fn_hz: f64, damping: f64, h_s: f64) -> Vec<f64> {
    let Some(&first) = x.first() else {
        return Vec::new();
    };
    let (b0, a1, a2) = second_order_coefficients(fn_hz, damping, h_s);
    let (b1, b2) = (2.0 * b0, b0);
    let (mut x1, mut x2, mut y1, mut y2) = (first, first, first, first);
    x.iter()
        .map(|&v| {
            let y = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
            (x2, x1, y2, y1) = (x1, v, y1, y);
            y
        })
        .collect()
}

/// The group delay of [`butterworth2`] at zero frequency (samples of `h_s`), close to the
/// analogue filter's √2/(2π·fc).
pub fn butterworth2_delay_samples(fc_hz: f64, h_s: f64) -> f64 {
    second_order_delay_samples(fc_hz, FRAC_1_SQRT_2, h_s)
}

/// The group delay of [`second_order`] at zero frequency (samples of `h_s`): Σk·b_k/Σb_k −
/// Σk·a_k/Σa_k of the discrete biquad, close to the analogue filter's 2ζ/ω.
pub fn second_order_delay_samples(fn_hz: f64, damping: f64, h_s: f64) -> f64 {
    let (_, a1, a2) = second_order_coefficients(fn_hz, damping, h_s);
    1.0 - (a1 + 2.0 * a2) / (1.0 + a1 + a2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The delay (s) of a slow ramp through `filter`: how far the output lags the input
    /// once the transient has died.
    fn ramp_delay(filter: impl Fn(&[f64]) -> Vec<f64>, h: f64) -> f64 {
        let x: Vec<f64> = (0..20_000).map(|i| i as f64 * h).collect();
        let y = filter(&x);
        x.last().unwrap() - y.last().unwrap()
    }

    #[test]
    fn a_constant_passes_unchanged() {
        for y in [
            first_order(&[3.0; 50], 40.0, 1e-4),
            butterworth2(&[3.0; 50], 40.0, 1e-4),
        ] {
            assert!(y.iter().all(|v| (v - 3.0).abs() < 1e-12), "{y:?}");
        }
        assert!(
            first_order(&[], 40.0, 1e-4).is_empty() && butterworth2(&[], 40.0, 1e-4).is_empty()
        );
    }

    #[test]
    fn a_ramp_lags_by_the_filters_group_delay() {
        let (fc, h) = (50.0, 1.0 / 4000.0);
        let first = ramp_delay(|x| first_order(x, fc, h), h);
        // τ less half a step: each sample is held over the step that ends at it.
        let tau = 1.0 / (2.0 * PI * fc);
        assert!(
            (first - (tau - 0.5 * h)).abs() < 0.01 * tau,
            "first order {first} s, τ {tau} s"
        );
        let second = ramp_delay(|x| butterworth2(x, fc, h), h);
        let group = SQRT_2 / (2.0 * PI * fc);
        assert!(
            (second - group).abs() < 0.02 * group,
            "Butterworth {second} s, √2/(2π·fc) {group} s"
        );
        // the discrete filter's own delay is the ramp's lag, also at a coarse step
        for (fc, h) in [(50.0, 1.0 / 4000.0), (25.0, 0.01)] {
            let lag = ramp_delay(|x| butterworth2(x, fc, h), h) / h;
            let delay = butterworth2_delay_samples(fc, h);
            assert!((lag - delay).abs() < 1e-6 * delay, "ramp lag {lag}, delay {delay} samples");
        }
    }

    #[test]
    fn a_lightly_damped_second_order_rings_and_keeps_its_delay() {
        let (fn_hz, h) = (70.0, 1.0 / 4000.0);
        let step: Vec<f64> = (0..4000).map(|i| if i < 100 { 0.0 } else { 1.0 }).collect();
        for zeta in [0.15, 0.3, 0.5] {
            let y = second_order(&step, fn_hz, zeta, h);
            let peak = y.iter().cloned().fold(f64::MIN, f64::max);
            let overshoot = (-PI * zeta / (1.0f64 - zeta * zeta).sqrt()).exp();
            assert!((peak - 1.0 - overshoot).abs() < 0.01, "ζ {zeta}: peak {peak}, analogue overshoot {overshoot}");
            assert!((y[3999] - 1.0).abs() < 1e-9, "ζ {zeta}: it settles at the step");
            let lag = ramp_delay(|x| second_order(x, fn_hz, zeta, h), h);
            let analogue = 2.0 * zeta / (2.0 * PI * fn_hz);
            assert!((lag - analogue).abs() < 0.02 * analogue, "ζ {zeta}: ramp lag {lag} s, 2ζ/ω {analogue} s");
            assert!((lag / h - second_order_delay_samples(fn_hz, zeta, h)).abs() < 1e-6 * lag / h);
        }
    }

    #[test]
    fn the_butterworth_passes_half_the_power_at_its_cut_off() {
        let (fc, h) = (50.0, 1.0 / 4000.0);
        let n = 40_000;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * fc * i as f64 * h).sin())
            .collect();
        let y = butterworth2(&x, fc, h);
        let rms = |v: &[f64]| (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt();
        let gain = rms(&y[n / 2..]) / rms(&x[n / 2..]);
        assert!((gain - 0.5f64.sqrt()).abs() < 0.01, "gain {gain}");
    }
}
