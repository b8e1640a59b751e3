//! The force channel's response against the slip channel's: a recorder whose force passes
//! a low-pass that the slip does not (an amplifier's or an anti-alias filter on the force
//! alone, beside a slip from a gated wheel encoder; or one averaging filter on every
//! channel, which the curve does not commute with) records the fast transients smoothed —
//! a lock-up within a few samples, the force's passage back over the peak at a release —
//! where the curve at the recorded slip is sharp. The curve of a smoothed slip still
//! reaches the peak force; the smoothed force does not.
//!
//! The response is a second-order low-pass — a Butterworth (an anti-alias or amplifier
//! filter), or a lightly damped resonance (a force transducer's or hub dynamometer's
//! mechanical mode, which rings after a lock-up or a release) — with its group delay at
//! zero frequency taken out ([`filtered`]), so that it changes the transients alone: a delay
//! between the channels is the channel delay's ([`crate::candidates::fit_delay`]). It is
//! applied to the model's force in the fast transients only ([`in_transients`]), so the
//! prediction's noise elsewhere (the slip noise through the curve's slope, which the floor
//! and the whitening assume) stays as it is. It is a property of the recording, like the
//! noise, not of the tyre: its cut-off is fitted once per campaign with the base model on
//! the calibration runs ([`fit_response`]): a Butterworth from 0.2 to 0.4 of the sample rate
//! (an anti-alias filter's range, above a relaxation lag's time constants) or a resonance
//! from 0.1 to 0.3 of it and above [`MIN_RESONANCE_HZ`], and taken only where it
//! removes a good share of the runs' systematic residual ([`MIN_EXCESS_SHARE`]); every
//! held-out score — base, refit, candidates, pairs — then uses it ([`crate::diagnose::diagnose`]).
//! Only the smooth force is filtered: a model oscillation (judder) is fitted to the
//! recorded band power, which carries the filter's attenuation already. The candidates'
//! joint fits on the calibration runs do not filter.

use std::collections::HashMap;

use rayon::prelude::*;

use qualityrail_campaign::rig::filter;
use qualityrail_campaign::Run;
use qualityrail_model::Model;

use crate::candidates;
use crate::noise::RunWeights;
use crate::series::{predict, sample_step};

/// Cut-offs of the Butterworth responses tried (fractions of the campaign's sample rate,
/// 1): from a fifth of the rate (above it, clear of a relaxation lag's time constants) to
/// 0.4 of it, where the filter hardly changes a sampled signal.
pub const CUTOFF_FRACTIONS: [f64; 4] = [0.2, 0.25, 0.3, 0.4];

/// Natural frequencies of the resonant responses tried (fractions of the sample rate, 1).
pub const RESONANCE_FRACTIONS: [f64; 4] = [0.1, 0.15, 0.2, 0.3];

/// Damping ratios of the resonant responses tried (1): a step overshoots by 53 %.
pub const RESONANCE_DAMPINGS: [f64; 1] = [0.2];

/// Natural frequency a resonant response must exceed (Hz): above the judder band (8–25 Hz)
/// and a relaxation lag's time constants, so that a ringing force channel is not taken
/// for a tyre's own dynamics. Compared with a margin of 10⁻⁶ of it, so that a fraction of
/// the sample rate that falls on it (0.2 of 200 Hz) is left out whatever the rounding of
/// the sample step.
pub const MIN_RESONANCE_HZ: f64 = 40.0;

/// Decay times 1/(ζω) of a resonance's ringing within which it acts around a fast change
/// ([`Response::reach`]): e⁻⁵, 0.7 % of the ringing, is left.
pub const RINGING_DECAY_TIMES: f64 = 5.0;

/// A force channel's response against the slip's: the second-order low-pass
/// ω²/(s² + 2ζω·s + ω²) ([`filter::second_order`]) with its delay taken out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// Natural frequency ω/2π (Hz); the cut-off of a Butterworth.
    pub hz: f64,
    /// Damping ratio ζ (1): 1/√2 for a Butterworth, below it a resonance.
    pub damping: f64,
}

impl Response {
    /// The Butterworth low-pass at `cutoff_hz` (Hz).
    pub fn butterworth(cutoff_hz: f64) -> Response {
        Response { hz: cutoff_hz, damping: std::f64::consts::FRAC_1_SQRT_2 }
    }

    /// The responses tried at sample step `dt_s` (s), in order: the Butterworths of
    /// [`CUTOFF_FRACTIONS`], then the resonances of [`RESONANCE_FRACTIONS`] ×
    /// [`RESONANCE_DAMPINGS`] above [`MIN_RESONANCE_HZ`].
    pub fn tried(dt_s: f64) -> Vec<Response> {
        let butterworths = CUTOFF_FRACTIONS.iter().map(|f| Response::butterworth(f / dt_s));
        let resonances = RESONANCE_FRACTIONS
            .iter()
            .map(|f| f / dt_s)
            .filter(|&hz| hz > MIN_RESONANCE_HZ * (1.0 + 1e-6))
            .flat_map(|hz| RESONANCE_DAMPINGS.iter().map(move |&damping| Response { hz, damping }));
        butterworths.chain(resonances).collect()
    }

    /// Whether it passes a sampled signal at step `dt_s` (s) as it is: a natural frequency
    /// at or above 0.45 × the sample rate, or none.
    fn passes(&self, dt_s: f64) -> bool {
        self.hz * dt_s >= 0.45 || self.hz <= 0.0 || dt_s <= 0.0
    }

    /// Samples (of `dt_s`) around a fast change within which the response acts: 1.5
    /// periods of its natural frequency, or [`RINGING_DECAY_TIMES`] of its ringing's decay
    /// times 1/(ζω) where those are longer (never for a Butterworth: 1.1 periods).
    fn reach(&self, dt_s: f64) -> usize {
        let periods = 1.5 / (self.hz * dt_s);
        let decay = RINGING_DECAY_TIMES / (self.damping * 2.0 * std::f64::consts::PI * self.hz * dt_s);
        periods.max(decay).ceil() as usize
    }
}

/// Least relative fall of the calibration runs' whitened cost for a cut-off to be taken
/// (1): below it the prediction is scored unfiltered.
pub const MIN_COST_GAIN: f64 = 0.02;

/// Least share of the calibration runs' excess cost over their noise's (the whitened
/// cost less σ_F² per sample) that a cut-off must remove to be taken (1). A tyre effect
/// the base lacks makes most of the excess, and a filter that smooths its transients takes
/// a few per cent of it (a relaxation lag: 0.3–4.6 % on our rigs and the second
/// independent generator's), where a force channel's own filter is a large share of a clean
/// campaign's (11–22 % on that generator's 25 Hz recorder, 29 % on `realistic`'s averaging
/// recorder).
pub const MIN_EXCESS_SHARE: f64 = 0.1;

/// `force` (N, one run's model force at sample step `dt_s`, s) as a force channel with the
/// `response` records it ([`filter::second_order`], for a Butterworth the rig's recorder
/// filter: started at rest on the first sample), less the filter's group delay at zero
/// frequency (≈ 2ζ/ω; √2/(2π·fc) for a Butterworth): read that much later by linear
/// interpolation (`candidates::read_at`, held at the last sample). A natural frequency at
/// or above 0.45 × the sample rate returns `force` as it is.
pub fn filtered(force: &[f64], response: Response, dt_s: f64) -> Vec<f64> {
    if force.is_empty() || response.passes(dt_s) {
        return force.to_vec();
    }
    let y = filter::second_order(force, response.hz, response.damping, dt_s);
    let advance = filter::second_order_delay_samples(response.hz, response.damping, dt_s);
    (0..y.len()).map(|i| candidates::read_at(&y, i as f64 + advance)).collect()
}

/// Least sample-to-sample change of the prediction, in standard deviations of the change
/// its input noise gives ([`RunWeights`]: the force noise and the slip noise through the
/// curve's slope, taken as white: √2·σ; a low-passed slip noise changes less from sample to
/// sample, so the threshold is then the stricter), for a sample to be a fast transient (1).
pub const TRANSIENT_SIGMAS: f64 = 8.0;

/// `force` (N, one run's model force) with the force channel's `response` applied in the
/// fast transients alone: where the prediction changes from one sample to the next by
/// more than [`TRANSIENT_SIGMAS`] standard deviations of its noise (`weights`), and within
/// the response's reach around such a sample (1.5 periods of its natural frequency, longer
/// for a resonance whose ringing lasts longer), [`filtered`]; elsewhere the prediction as
/// it is, so that its noise (the slip noise through the slope, which the floor and the
/// whitening assume) is not filtered away. Without `weights` (no noise model for the run),
/// without a positive frequency and step, or at a natural frequency of 0.45 × the sample
/// rate or more, `force` as it is.
pub fn in_transients(force: &[f64], response: Response, dt_s: f64, weights: Option<&RunWeights>) -> Vec<f64> {
    let n = force.len();
    let Some(w) = weights.filter(|_| n >= 2 && !response.passes(dt_s)) else {
        return force.to_vec();
    };
    let smooth = filtered(force, response, dt_s);
    let reach = response.reach(dt_s);
    let mut mark = vec![false; n];
    for i in 0..n - 1 {
        let slope = w.slope_n.get(i).copied().unwrap_or(0.0);
        let force_sigma = w.force_sigma_at(i);
        let noise = (force_sigma * force_sigma + (slope * w.slip_sigma).powi(2)).sqrt();
        if (force[i + 1] - force[i]).abs() > TRANSIENT_SIGMAS * std::f64::consts::SQRT_2 * noise {
            let (a, b) = (i.saturating_sub(reach), (i + 1 + reach).min(n - 1));
            mark[a..=b].iter_mut().for_each(|m| *m = true);
        }
    }
    (0..n).map(|i| if mark[i] { smooth[i] } else { force[i] }).collect()
}

/// The force channel's response that fits `model`'s prediction best on the calibration
/// `runs` (least whitened sum of squares over every sample, `weights` the runs' gains and
/// force noise), every prediction moved by the channel delay that suits the unfiltered one
/// best ([`candidates::least_cost_delay`]; the response keeps no delay of its own), so
/// that a filter is not taken for a delay's share of the transients: one of
/// [`Response::tried`] at the first run's sample rate, or `None` when none lowers the
/// unfiltered cost by [`MIN_COST_GAIN`] of it and by [`MIN_EXCESS_SHARE`] of its excess
/// over the noise's (or there are no runs).
pub fn fit_response(model: &Model, runs: &[&Run], weights: &HashMap<String, RunWeights>) -> Option<Response> {
    let runs: Vec<&Run> = runs.iter().copied().filter(|r| r.len() >= 2).collect();
    let dt = sample_step(runs.first()?);
    let preds: Vec<Vec<f64>> = runs.par_iter().map(|run| predict(model, run).smooth_n).collect();
    let (delay, _) = candidates::least_cost_delay(&runs, preds.clone(), weights, candidates::RESIDUAL_STRIDE).ok()?;
    let noise_cost: f64 = runs.iter().map(|run| weights.get(&run.name).map_or(0.0, |w| w.sigma_n * w.sigma_n * run.len() as f64)).sum();
    let cost_at = |response: Option<Response>| -> f64 {
        let recorded: Vec<Vec<f64>> = runs.par_iter().zip(&preds).map(|(run, p)| recorded(p.clone(), response, run, weights.get(&run.name))).collect();
        candidates::delayed_cost(&runs, recorded, weights, delay)
    };
    let unfiltered = cost_at(None);
    // Costed in parallel, chosen in order (the first on a tie), as a serial loop would.
    let costs: Vec<(Response, f64)> = Response::tried(dt).into_par_iter().map(|r| (r, cost_at(Some(r)))).collect();
    let (best, best_cost) = costs.into_iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
    let gain = unfiltered - best_cost;
    let excess = unfiltered - noise_cost;
    (gain > 0.0 && gain >= MIN_COST_GAIN * unfiltered && gain >= MIN_EXCESS_SHARE * excess).then_some(best)
}

/// The model's smooth force `force` (N) along `run` as the recorder's force channel gives
/// it: its fast transients through `response` ([`in_transients`], with the run's noise
/// model `weights`) when there is one, else `force` as it is.
pub fn recorded(force: Vec<f64>, response: Option<Response>, run: &Run, weights: Option<&RunWeights>) -> Vec<f64> {
    match response {
        Some(r) if run.len() >= 2 => in_transients(&force, r, sample_step(run), weights),
        _ => force,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metric::Normal;
    use qualityrail_model::Params;

    const DT: f64 = 0.01;

    /// A braking run sampled every `dt` s at 25 kN and 2.3 m/s: free rolling, a ramp to 30 %
    /// slip, a lock-up within two samples, a held lock, a release within two samples, free
    /// rolling (100 samples each); three times. The force is left empty.
    fn braking_run_at(name: &str, wetness: f64, dt: f64) -> Run {
        let mut run = Run::new(name, "s");
        let mut slip = Vec::new();
        for _ in 0..3 {
            slip.extend(std::iter::repeat_n(0.0, 100));
            slip.extend((0..100).map(|i| -0.3 * i as f64 / 100.0));
            slip.extend([-0.65, -1.0]);
            slip.extend(std::iter::repeat_n(-1.0, 100));
            slip.extend([-0.5, -0.05]);
        }
        slip.extend(std::iter::repeat_n(0.0, 100));
        for (i, s) in slip.into_iter().enumerate() {
            run.time_s.push(i as f64 * dt);
            run.slip.push(s);
            run.load_n.push(25_000.0);
            run.speed_mps.push(2.3);
            run.wetness.push(wetness);
        }
        run
    }

    /// Runs sampled every `dt` s whose recorded force is the model's, through `response`
    /// (its delay taken out) if any, plus white noise of 30 N; with white weights.
    fn recorded_runs_at(model: &Model, response: Option<Response>, dt: f64) -> (Vec<Run>, HashMap<String, RunWeights>) {
        let mut rng = Normal::new(7);
        let mut runs = Vec::new();
        let mut weights = HashMap::new();
        for (k, wet) in [0.0, 1.0, 0.0, 1.0].into_iter().enumerate() {
            let mut run = braking_run_at(&format!("r{k}"), wet, dt);
            let pred = predict(model, &run).smooth_n;
            let clean = match response {
                Some(r) => filtered(&pred, r, dt),
                None => pred,
            };
            run.force_n = clean.iter().map(|f| f + 30.0 * rng.sample()).collect();
            weights.insert(run.name.clone(), RunWeights::white(30.0, run.len()));
            runs.push(run);
        }
        (runs, weights)
    }

    /// [`recorded_runs_at`] at 100 Hz behind a Butterworth at `cutoff_hz` if any.
    fn recorded_runs(model: &Model, cutoff_hz: Option<f64>) -> (Vec<Run>, HashMap<String, RunWeights>) {
        recorded_runs_at(model, cutoff_hz.map(Response::butterworth), DT)
    }

    #[test]
    fn the_response_passes_slow_courses_undelayed_and_smooths_a_step() {
        let ramp: Vec<f64> = (0..400).map(|i| 5.0 * i as f64).collect();
        let out = filtered(&ramp, Response::butterworth(25.0), DT);
        // past the start, a ramp comes out where it went in: the delay is taken out
        for i in 50..390 {
            assert!((out[i] - ramp[i]).abs() < 0.05 * 5.0, "sample {i}: {} against {}", out[i], ramp[i]);
        }
        let step: Vec<f64> = (0..200).map(|i| if i < 100 { 0.0 } else { 1000.0 }).collect();
        let out = filtered(&step, Response::butterworth(25.0), DT);
        assert!(out[99] > 50.0 && out[100] < 950.0, "the step is smoothed: {} {}", out[99], out[100]);
        assert!((out[150] - 1000.0).abs() < 1.0 && out[50].abs() < 1.0);
        // at 0.45 of the sample rate and above, nothing is filtered
        assert_eq!(filtered(&step, Response::butterworth(45.0), DT), step);
    }

    #[test]
    fn only_the_transients_are_filtered_and_the_noise_elsewhere_is_kept() {
        let mut rng = Normal::new(3);
        let force: Vec<f64> = (0..400).map(|i| if i < 200 { 0.0 } else { 5000.0 } + 20.0 * rng.sample()).collect();
        let w = RunWeights::white(20.0, force.len());
        let out = in_transients(&force, Response::butterworth(25.0), DT, Some(&w));
        // 1.5 periods of 25 Hz at 100 Hz: 6 samples either side of the step (199 → 200)
        for i in (0..193).chain(207..400) {
            assert_eq!(out[i], force[i], "sample {i} is no transient");
        }
        for i in 193..207 {
            assert_ne!(out[i], force[i], "sample {i} is in the transient");
        }
        assert!(out[199] > 100.0, "the sample before the step is smoothed: {}", out[199]);
        assert_eq!(in_transients(&force, Response::butterworth(25.0), DT, None), force, "no noise model, no filter");
    }

    #[test]
    fn the_cutoff_of_a_filtered_force_channel_is_found_and_none_without_one() {
        let model = Model::new(Params::default_tyre()).unwrap();
        let (runs, weights) = recorded_runs(&model, Some(25.0));
        let refs: Vec<&Run> = runs.iter().collect();
        // the grid's step either side of the truth (the delay search moves the prediction
        // by a fraction of a sample in the noise)
        let found = fit_response(&model, &refs, &weights).expect("a cut-off");
        assert!((20.0 - 1e-9..=30.0 + 1e-9).contains(&found.hz) && found.damping == std::f64::consts::FRAC_1_SQRT_2, "{found:?}");
        let (runs, weights) = recorded_runs(&model, None);
        let refs: Vec<&Run> = runs.iter().collect();
        assert_eq!(fit_response(&model, &refs, &weights), None);
    }

    /// A causal anti-alias filter on the force alone (25 Hz at 100 Hz) smooths the
    /// transients and delays the force by its group delay (0.9 samples); the delay is
    /// profiled out and a response found. Its cut-off comes out above the truth's (40 Hz
    /// here): the delay's sub-sample part is read from a smoothed course
    /// ([`candidates::shifted`]), which smooths the transients a little itself.
    #[test]
    fn a_causal_filter_on_the_force_is_found_through_its_delay() {
        let model = Model::new(Params::default_tyre()).unwrap();
        let (mut runs, weights) = recorded_runs(&model, None);
        let mut rng = Normal::new(11);
        for run in &mut runs {
            let pred = predict(&model, run).smooth_n;
            run.force_n = filter::butterworth2(&pred, 25.0, DT).iter().map(|f| f + 30.0 * rng.sample()).collect();
        }
        let refs: Vec<&Run> = runs.iter().collect();
        assert!(fit_response(&model, &refs, &weights).is_some(), "a response on a causally filtered force");
    }

    /// A force transducer's resonance at 75 Hz with ζ = 0.2 at 500 Hz rings after every
    /// lock-up and release; the response found is a resonance near it, and at 100 Hz,
    /// where no resonance from 40 Hz up lies below the 0.3 of the rate, only Butterworths
    /// are tried.
    #[test]
    fn a_ringing_force_channel_is_found_as_a_resonance() {
        let model = Model::new(Params::default_tyre()).unwrap();
        let dt = 0.002;
        let (runs, weights) = recorded_runs_at(&model, Some(Response { hz: 75.0, damping: 0.2 }), dt);
        let refs: Vec<&Run> = runs.iter().collect();
        let found = fit_response(&model, &refs, &weights).expect("a response");
        assert!(found.damping < 0.5 && (50.0..=100.0).contains(&found.hz), "{found:?}");
        let (runs, weights) = recorded_runs_at(&model, None, dt);
        let refs: Vec<&Run> = runs.iter().collect();
        assert_eq!(fit_response(&model, &refs, &weights), None);
        assert!(Response::tried(DT).iter().all(|r| r.damping == std::f64::consts::FRAC_1_SQRT_2));
        assert_eq!(Response::tried(dt).len(), 4 + 4);
        let at_200 = Response::tried(0.005);
        assert_eq!(at_200.len(), 4 + 1, "0.2 of 200 Hz is not above 40 Hz: {at_200:?}");
        assert!((at_200[4].hz - 60.0).abs() < 1e-9);
    }
}
