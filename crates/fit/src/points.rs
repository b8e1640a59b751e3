//! Step 1 of the fit: the defining points B(x1, y1) and C(1, y2) of one scenario, taken
//! from its raw samples.
//!
//! The friction coefficient of each sample, μᵢ = Fᵢ/Fzᵢ, is fitted with the QUALITYRAIL
//! curve μ(s; x1, y1, y2) by iteratively reweighted least squares with Huber weights:
//! a plain least-squares fit, then two rounds in which residuals beyond 1.345 robust
//! standard deviations (1.4826 × median absolute deviation) are down-weighted in
//! proportion. Using the whole curve, rather than reading the largest sample and the
//! lock plateau, keeps the estimate robust against noise and against oscillations: a
//! spike or a judder cycle cannot move a peak that thousands of samples define, and B
//! is found even where it is not on the curve (a dry curve rising to lock touches the
//! parabola at x0 < x1, so the largest force is at C, not at B).

use qualityrail_model::curve::Curve;
use qualityrail_model::DefiningPoints;

use std::cell::RefCell;


use crate::data::ScenarioData;
use crate::eiv;
use crate::lm::{self, Normal, Problem};

/// Smallest and largest peak slip accepted during the fit (1).
pub const X1_RANGE: (f64, f64) = (0.005, 0.95);
/// Huber tuning constant, in robust standard deviations (1).
pub const HUBER_K: f64 = 1.345;
/// Number of reweighting rounds after the plain least-squares fit.
pub const REWEIGHTING_ROUNDS: usize = 2;

/// The points of one scenario and how well they fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Extracted {
    /// The defining points (1).
    pub points: DefiningPoints,
    /// RMS force error of the fitted curve over the scenario's samples (N).
    pub rmse_n: f64,
    /// Number of samples used.
    pub samples: usize,
}

/// The curve fit of one scenario as a least-squares problem in (x1, y1, y2).
struct CurveProblem<'a> {
    slip: &'a [f64],
    mu: &'a [f64],
    weight: &'a [f64],
    /// With a measured (noisy) slip: per sample the variances of μ (a) and of the slip
    /// (b), and the latent slips, warm-started from one evaluation to the next.
    eiv: Option<Eiv<'a>>,
}

/// The errors-in-variables part of a [`CurveProblem`] (see [`crate::eiv`]).
struct Eiv<'a> {
    mu_var: &'a [f64],
    slip_var: &'a [f64],
    latent: &'a RefCell<Vec<f64>>,
}

/// Whether `p` = [x1, y1, y2] is a usable point set: x1 within [`X1_RANGE`], positive
/// friction, a real tangent point.
fn feasible(p: &[f64]) -> bool {
    let points = DefiningPoints {
        x1: p[0],
        y1: p[1],
        y2: p[2],
    };
    p[0] >= X1_RANGE.0 && p[0] <= X1_RANGE.1 && points.tangent_slip().is_some()
}

impl Problem for CurveProblem<'_> {
    fn parameters(&self) -> usize {
        3
    }

    fn evaluate(&self, x: &[f64], mut normal: Option<&mut Normal>) -> f64 {
        let curve = Curve::new(DefiningPoints {
            x1: x[0],
            y1: x[1],
            y2: x[2],
        });
        let partials = curve.mu_partials();
        let mut cost = 0.0;
        if let Some(eiv) = &self.eiv {
            let mut latent = eiv.latent.borrow_mut();
            for i in 0..self.slip.len() {
                let l = eiv::latent(&curve, self.slip[i], self.mu[i], 1.0, eiv.mu_var[i], eiv.slip_var[i], latent[i]);
                latent[i] = l.slip;
                let w = self.weight[i];
                cost += 0.5 * w * l.cost;
                if let Some(n) = normal.as_deref_mut() {
                    n.add(&partials.at(l.slip), l.residual, w * l.weight);
                }
            }
            return cost;
        }
        for i in 0..self.slip.len() {
            let s = self.slip[i];
            let r = curve.mu_and_slope(s).0 - self.mu[i];
            let w = self.weight[i];
            cost += 0.5 * w * r * r;
            if let Some(n) = normal.as_deref_mut() {
                n.add(&partials.at(s), r, w);
            }
        }
        cost
    }

    fn feasible(&self, x: &[f64]) -> bool {
        feasible(x)
    }
}

/// The median of `v` (reorders it); 0 for an empty slice.
fn median_in_place(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// A starting point from the folded data (t = |s|, m = μ·sign s): y2 from the lock
/// plateau, y1 from the largest median in slip bins up to 0.6, x1 from the initial
/// slope 2·y1/x1 of the samples below 3 % slip.
fn initial_guess(slip: &[f64], mu: &[f64]) -> [f64; 3] {
    const BINS: usize = 60;
    let mut bins: Vec<Vec<f64>> = vec![Vec::new(); BINS];
    let mut lock = Vec::new();
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (&s, &m) in slip.iter().zip(mu) {
        let t = s.abs();
        let m = if s < 0.0 { -m } else { m };
        if t >= 0.98 {
            lock.push(m);
        } else if t < 0.6 {
            bins[((t / 0.6) * BINS as f64) as usize].push(m);
        }
        if t > 1e-4 && t < 0.03 {
            sxy += t * m;
            sxx += t * t;
        }
    }
    let y1 = bins
        .iter_mut()
        .filter(|b| b.len() >= 5)
        .map(|b| median_in_place(b))
        .fold(0.0f64, f64::max)
        .max(0.05);
    let y2 = if lock.len() >= 5 {
        median_in_place(&mut lock).max(0.02)
    } else {
        y1
    };
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let x1 = if slope > 0.0 {
        (2.0 * y1 / slope).clamp(0.02, 0.6)
    } else {
        0.15
    };
    let guess = [x1, y1, y2];
    if feasible(&guess) {
        guess
    } else {
        // y2 far above what the parabola allows: start from a flat curve instead.
        [x1, y1, y1]
    }
}

/// The robust curve fit of `slip`, `mu` from the start `x0`: least squares, then
/// [`REWEIGHTING_ROUNDS`] rounds of Huber reweighting. With `mu_var` (variance of μ per
/// sample) and `slip_var` (of the slip) non-empty, by errors in variables
/// ([`crate::eiv`]). Returns the points [x1, y1, y2].
fn robust_fit(slip: &[f64], mu: &[f64], mu_var: &[f64], slip_var: &[f64], x0: &[f64]) -> Vec<f64> {
    let mut weight = vec![1.0; mu.len()];
    let mut x = x0.to_vec();
    let options = lm::Options { relative_tolerance: 1e-8, ..lm::Options::default() };
    let latent = RefCell::new(slip.to_vec());
    for round in 0..=REWEIGHTING_ROUNDS {
        let problem = CurveProblem {
            slip,
            mu,
            weight: &weight,
            eiv: (!mu_var.is_empty()).then_some(Eiv { mu_var, slip_var, latent: &latent }),
        };
        x = lm::minimize(&problem, &x, &options).x;
        if round == REWEIGHTING_ROUNDS {
            break;
        }
        let curve = Curve::new(DefiningPoints {
            x1: x[0],
            y1: x[1],
            y2: x[2],
        });
        let residuals: Vec<f64> = if mu_var.is_empty() {
            slip.iter()
                .zip(mu)
                .map(|(&s, &m)| curve.mu_and_slope(s).0 - m)
                .collect()
        } else {
            let latent = latent.borrow();
            (0..mu.len())
                .map(|i| eiv::latent(&curve, slip[i], mu[i], 1.0, mu_var[i], slip_var[i], latent[i]).standardised)
                .collect()
        };
        if !huber_weights(&residuals, &mut weight) {
            break;
        }
    }
    x
}

/// Sets `weight` to the Huber weights of `residuals`: 1 within [`HUBER_K`] robust
/// standard deviations (1.4826 × the median absolute residual), falling as 1/|residual|
/// beyond. False, `weight` untouched, when that scale is not positive (an exact fit).
pub(crate) fn huber_weights(residuals: &[f64], weight: &mut [f64]) -> bool {
    let mut abs: Vec<f64> = residuals.iter().map(|r| r.abs()).collect();
    let scale = 1.4826 * median_in_place(&mut abs);
    if scale <= 0.0 {
        return false;
    }
    let c = HUBER_K * scale;
    for (w, r) in weight.iter_mut().zip(residuals) {
        *w = if r.abs() <= c { 1.0 } else { c / r.abs() };
    }
    true
}

/// Fits the defining points to the samples of one scenario (see the module
/// documentation). With a measured slip ([`ScenarioData::noisy_slip`]) the fit is by
/// errors in variables ([`crate::eiv`]). `None` if the scenario has
/// too few samples off zero slip (< 10).
pub fn extract(data: &ScenarioData) -> Option<Extracted> {
    let useful = data.slip.iter().filter(|s| s.abs() > 1e-4).count();
    if useful < 10 {
        return None;
    }
    let mu: Vec<f64> = data
        .force
        .iter()
        .zip(&data.load)
        .map(|(f, l)| f / l)
        .collect();
    let x0 = initial_guess(&data.slip, &mu);
    // With a measured slip: errors in variables, μ's variance from the force's.
    let mu_var: Vec<f64> = if data.noisy_slip() {
        data.force_var.iter().zip(&data.load).map(|(v, l)| v / (l * l)).collect()
    } else {
        Vec::new()
    };
    let x = robust_fit(&data.slip, &mu, &mu_var, &data.slip_var, &x0);
    let points = DefiningPoints {
        x1: x[0],
        y1: x[1],
        y2: x[2],
    };
    let curve = Curve::new(points);
    let sse: f64 = (0..data.len())
        .map(|i| {
            let e = curve.mu_and_slope(data.slip[i]).0 * data.load[i] - data.force[i];
            e * e
        })
        .sum();
    Some(Extracted {
        points,
        rmse_n: (sse / data.len() as f64).sqrt(),
        samples: data.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of a curve on a slip sweep with deterministic pseudo-noise and spikes.
    fn synthetic(points: DefiningPoints, noise: f64, spikes: bool) -> ScenarioData {
        let load = 25_000.0;
        let mut d = ScenarioData {
            name: "t".into(),
            load_n: load,
            speed_mps: 2.0,
            wetness: 0.0,
            ..Default::default()
        };
        let mut state = 12345u64;
        for i in 0..4000 {
            let s = -(i as f64 / 3999.0).powf(1.5);
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let mut f = points.mu(s) * load + noise * u * 3.46;
            if spikes && i % 97 == 0 {
                f += 5000.0;
            }
            d.slip.push(s);
            d.load.push(load);
            d.speed.push(2.0);
            d.wet.push(0.0);
            d.force.push(f);
        }
        d
    }

    #[test]
    fn recovers_exact_points() {
        for truth in [
            DefiningPoints {
                x1: 0.15,
                y1: 0.6,
                y2: 0.65,
            },
            DefiningPoints {
                x1: 0.12,
                y1: 0.4,
                y2: 0.3,
            },
        ] {
            let e = extract(&synthetic(truth, 0.0, false)).unwrap();
            assert!((e.points.x1 - truth.x1).abs() < 1e-6, "{e:?}");
            assert!((e.points.y1 - truth.y1).abs() < 1e-6, "{e:?}");
            assert!((e.points.y2 - truth.y2).abs() < 1e-6, "{e:?}");
        }
    }

    #[test]
    fn robust_to_noise_and_spikes() {
        let truth = DefiningPoints {
            x1: 0.12,
            y1: 0.4,
            y2: 0.3,
        };
        let e = extract(&synthetic(truth, 100.0, true)).unwrap();
        for (got, want) in [
            (e.points.x1, truth.x1),
            (e.points.y1, truth.y1),
            (e.points.y2, truth.y2),
        ] {
            assert!((got / want - 1.0).abs() < 0.01, "{e:?}");
        }
    }
}
