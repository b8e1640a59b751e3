//! The model along a measured run: forces, the oscillatory part, the residual bands.

use qualityrail_campaign::Run;
use qualityrail_model::{Model, Operating, StepForce, Stepper, TyreState};

/// Width of each of the three centred moving averages that define the low band (s):
/// 0.1 s, first null at 10 Hz; three passes (a near-Gaussian kernel, 0.3 s support)
/// pass 0.1 % of an 18 Hz oscillation where one pass would leak 10 %.
pub const LOW_BAND_WINDOW_S: f64 = 0.1;

/// Moving-average passes of the low-band filter.
pub const LOW_BAND_PASSES: usize = 3;

/// The model's prediction for one run.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Prediction {
    /// Model force without its oscillatory (judder) part (N), per sample.
    pub smooth_n: Vec<f64>,
    /// The model's oscillatory part (N), per sample (0 without judder).
    pub oscillation_n: Vec<f64>,
}

/// The operating point of sample `i` of `run`.
#[inline]
pub fn operating(run: &Run, i: usize) -> Operating {
    Operating {
        slip: run.slip[i],
        load_n: run.load_n[i],
        speed_mps: run.speed_mps[i],
        wetness: run.wetness[i],
    }
}

/// Integrates `model` along `run` exactly as `qualityrail eval` does (initial state at
/// the first sample, zero-order hold of the previous sample's inputs over each step).
pub fn predict(model: &Model, run: &Run) -> Prediction {
    let mut out = empty_prediction(run.len());
    integrate(model, run, |i, smooth_n, oscillation_n| {
        out.smooth_n.push(smooth_n);
        out.oscillation_n[i] = oscillation_n;
    });
    out
}

/// The residuals (measured − [`predict`]'s smooth force, N) of `run` at every `stride`-th
/// sample (from the first; a stride of 0 counts as 1), each times `gain[i]` where `gain`
/// is given (one per sample): the same numbers as taken from a prediction, without
/// keeping one (a joint fit's residuals, N).
pub fn strided_residuals(model: &Model, run: &Run, stride: usize, gain: Option<&[f64]>) -> Vec<f64> {
    let stride = stride.max(1);
    let mut out = Vec::with_capacity(run.len().div_ceil(stride));
    let mut next = 0;
    integrate(model, run, |i, smooth_n, _| {
        if i == next {
            let r = run.force_n[i] - smooth_n;
            out.push(match gain {
                Some(g) => r * g[i],
                None => r,
            });
            next += stride;
        }
    });
    out
}

/// The model along `run` as [`predict`] describes it, each sample's index, smooth force
/// (N) and oscillatory part (N) handed to `each` in order.
#[inline(always)]
fn integrate(model: &Model, run: &Run, mut each: impl FnMut(usize, f64, f64)) {
    let n = run.len();
    if n == 0 {
        return;
    }
    let mut state = model.initial_state(&operating(run, 0));
    let mut stepper = Stepper::new(model);
    for i in 0..n {
        let op = operating(run, i);
        let (smooth_n, oscillation_n) = step_sample(model, &mut stepper, &mut state, &op, step_after(run, i));
        each(i, smooth_n, oscillation_n);
    }
}

/// A prediction of `n` samples with nothing pushed yet.
fn empty_prediction(n: usize) -> Prediction {
    Prediction {
        smooth_n: Vec::with_capacity(n),
        oscillation_n: vec![0.0; n],
    }
}

/// The time step (s) from sample `i` of `run` to the next one; 0 after the last.
#[inline(always)]
fn step_after(run: &Run, i: usize) -> f64 {
    if i + 1 < run.len() {
        run.time_s[i + 1] - run.time_s[i]
    } else {
        0.0
    }
}

/// One sample of a prediction: the smooth force (N) and the judder's oscillation (N) at
/// `op`, and, where a time step `h` (s) > 0 follows, the state carried to the next sample
/// (zero-order hold of `op`).
#[inline(always)]
fn step_sample(model: &Model, stepper: &mut Stepper, state: &mut TyreState, op: &Operating, h: f64) -> (f64, f64) {
    let judder = &model.params().effects.judder;
    // The state the output at sample i sees (the judder's phase and lagged slip).
    let (slip_lag, phase) = (state.slip_lag, state.judder_phase_rad);
    let o = if h > 0.0 {
        stepper.force_and_advance(state, op, h)
    } else {
        let o = model.output(state, op);
        StepForce { force_n: o.force_n, x1: o.x1 }
    };
    let mut osc = 0.0;
    if !judder.is_off() && op.load_n > 0.0 {
        let slip = if model.params().effects.relaxation_lag.is_off() { op.slip } else { slip_lag };
        osc = judder.amplitude * op.load_n * judder.weight(slip, o.x1, op.wetness) * phase.sin();
    }
    (o.force_n - osc, osc)
}

/// Centred moving average of `x` over `w` samples (shrinking at the ends): the fit's
/// own, which measures the noise with it.
pub use qualityrail_fit::noise::moving_average;

/// The low band of `x`: [`LOW_BAND_PASSES`] centred moving averages over `w` samples.
pub fn low_pass(x: &[f64], w: usize) -> Vec<f64> {
    let mut y = x.to_vec();
    for _ in 0..LOW_BAND_PASSES {
        y = moving_average(&y, w);
    }
    y
}

/// The low and high band of `x` (low = [`low_pass`], high = x − low).
pub fn split(x: &[f64], w: usize) -> (Vec<f64>, Vec<f64>) {
    let low = low_pass(x, w);
    let high = x.iter().zip(&low).map(|(a, b)| a - b).collect();
    (low, high)
}

/// The shares of white noise's variance σ² (1) that fall into the low and the high band
/// of [`split`] with width `w` (away from the ends): Σk² and 1 − 2·k₀ + Σk² for the
/// filter kernel k with centre weight k₀.
pub fn noise_shares(w: usize) -> (f64, f64) {
    // Long enough that no pass's shrinking end windows reach the kernel's support.
    let n = 2 * LOW_BAND_PASSES * w + 1;
    let mut impulse = vec![0.0; n];
    impulse[n / 2] = 1.0;
    let k = low_pass(&impulse, w);
    let sum_sq: f64 = k.iter().map(|v| v * v).sum();
    (sum_sq, 1.0 - 2.0 * k[n / 2] + sum_sq)
}

/// Number of samples of the low-band window for a run sampled at `dt_s` (s), odd, ≥ 3.
pub fn low_band_samples(dt_s: f64) -> usize {
    let w = (LOW_BAND_WINDOW_S / dt_s.max(1e-6)).round() as usize;
    (w.max(3)) | 1
}

/// The median sample step of `run` (s); 0.002 if it cannot be told.
pub fn sample_step(run: &Run) -> f64 {
    let mut d: Vec<f64> = run.time_s.windows(2).map(|w| w[1] - w[0]).filter(|h| *h > 0.0).collect();
    if d.is_empty() {
        return 0.002;
    }
    let mid = d.len() / 2;
    *d.select_nth_unstable_by(mid, f64::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use qualityrail_campaign::Sample;
    use qualityrail_model::Params;

    /// A braking of `n` samples at 500 Hz with a load that steps and a slip that ramps to lock.
    fn braking(n: usize) -> Run {
        let mut run = Run::new("dry/brake1", "dry");
        for i in 0..n {
            let t = i as f64 * 0.002;
            run.push(Sample {
                time_s: t,
                slip: -(t * 0.8).min(1.0),
                load_n: if i < n / 2 { 25_000.0 } else { 25_300.0 },
                speed_mps: 2.3,
                wetness: 0.0,
                force_n: -9_000.0 * (t * 3.0).min(1.0) + 40.0 * (i as f64 * 0.7).sin(),
            });
        }
        run
    }

    /// With no state anywhere (no relaxation length, lag, thermal or judder) but the
    /// stateless effects on, the integrated residuals are the steady forces' bit for bit:
    /// what lets a joint fit take every stride-th sample's steady force instead
    /// (`joint`'s stateless path, also where the base carries a stateless effect).
    #[test]
    fn a_stateless_models_residuals_are_its_steady_forces() {
        let run = braking(1_203);
        let mut p = Params::default_tyre();
        p.effects.rolling_resistance.coefficient = 0.004;
        p.effects.rolling_resistance.speed_coefficient_spm = 0.001;
        p.effects.sliding_velocity.drop_dry = 0.1;
        p.effects.sliding_velocity.drop_wet = 0.2;
        p.effects.asymmetry.peak_friction = 0.03;
        let model = Model::new(p).unwrap();
        let mut stepper = Stepper::new(&model);
        let steady: Vec<u64> = (0..run.len()).step_by(4).map(|i| (run.force_n[i] - stepper.steady_force(&operating(&run, i))).to_bits()).collect();
        let integrated: Vec<u64> = strided_residuals(&model, &run, 4, None).iter().map(|v| v.to_bits()).collect();
        assert_eq!(integrated, steady);
    }

    #[test]
    fn strided_residuals_are_the_predictions_residuals() {
        let run = braking(1_203);
        let gain: Vec<f64> = (0..run.len()).map(|i| 0.5 + (i % 7) as f64 * 0.1).collect();
        let mut lagged = Params::default_tyre();
        lagged.dynamics.relaxation_length_m = 0.05;
        lagged.effects.relaxation_lag.length_m = 0.02;
        lagged.effects.thermal.sensitivity_per_mj = 0.5;
        lagged.effects.judder.amplitude = 0.02;
        lagged.effects.judder.frequency_hz = 15.0;
        for params in [Params::default_tyre(), lagged] {
            let model = Model::new(params).unwrap();
            let pred = predict(&model, &run);
            for stride in [1, 4, 7] {
                for g in [None, Some(gain.as_slice())] {
                    let expected: Vec<u64> = (0..run.len())
                        .step_by(stride)
                        .map(|i| {
                            let r = run.force_n[i] - pred.smooth_n[i];
                            g.map_or(r, |g| r * g[i]).to_bits()
                        })
                        .collect();
                    let got: Vec<u64> = strided_residuals(&model, &run, stride, g).iter().map(|v| v.to_bits()).collect();
                    assert_eq!(got, expected, "stride {stride}, gain {}", g.is_some());
                }
            }
        }
    }
}
