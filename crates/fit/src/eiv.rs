//! Errors in variables: fitting a curve to samples whose slip is measured with noise.
//!
//! Regressing the measured force on a noisy measured slip flattens the curve where it is
//! steep: in free rolling the true slip is 0 and the force 0, but the recorded slip
//! scatters by σ_s while the force does not follow it, so ordinary least squares pulls
//! the initial slope 2·y1/x1 down (x1 up). The consistent estimate is orthogonal-distance
//! regression with the two noise variances known (here: measured in free rolling,
//! [`crate::noise`]): every sample i has a latent true slip ŝᵢ, and the cost
//!
//! ```text
//! cᵢ = (yᵢ − f(ŝᵢ))² / a  +  (sᵢ − ŝᵢ)² / b          a = σ_F², b = σ_s²
//! ```
//!
//! is minimised over ŝᵢ for every sample (a 1-D Newton iteration from the previous ŝᵢ,
//! [`latent`]) and over the curve's parameters θ. By the envelope theorem
//! the gradient of Σ cᵢ in θ is Σ −2·(yᵢ − f(ŝᵢ))·∂f/∂θ(ŝᵢ)/a; with the effective
//! variance Dᵢ = a + f′(ŝᵢ)²·b this is the normal-equation form of a residual
//! rᵢ = (f(ŝᵢ) − yᵢ)·Dᵢ/a of weight 1/Dᵢ, whose JᵀWJ = Σ ∂f∂fᵀ/Dᵢ is the reduced
//! problem's Gauss–Newton matrix. For a straight line this is Deming regression, which is
//! consistent; for the QUALITYRAIL curve the remaining bias is of the order σ_s² times
//! the curvature, far below the ordinary fit's.
//!
//! The true slip is bounded by the wheel: ŝ ∈ [−1, 1] (lock, motor limit).

use qualityrail_model::curve::Curve;

/// Newton iterations of the latent slip per evaluation (warm-started; at most).
pub const LATENT_ITERATIONS: usize = 6;

/// One sample's errors-in-variables solution against a curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Latent {
    /// The latent true slip ŝ (1).
    pub slip: f64,
    /// The cost cᵢ at ŝ (1, in units of the variances).
    pub cost: f64,
    /// The residual for the normal equations, (f(ŝ) − y)·D/a (units of y).
    pub residual: f64,
    /// Its weight 1/D (1/units of y²).
    pub weight: f64,
    /// The standardised residual (y − f(ŝ))·√D/a (1): ≈ N(0, 1) for an exact model.
    pub standardised: f64,
}

/// Solves the latent slip of one sample: measured slip `s` (1) and value `y`, model
/// value `scale·μ(ŝ)` of `curve`, variance `a` of y (> 0) and `b` of the slip (≥ 0),
/// started from `start` (1). With b = 0 the latent slip is the measured one and the
/// residual the ordinary one (weight 1/a).
pub fn latent(curve: &Curve, s: f64, y: f64, scale: f64, a: f64, b: f64, start: f64) -> Latent {
    if b <= 0.0 {
        let f = scale * curve.mu_and_slope(s).0;
        let r = f - y;
        return Latent {
            slip: s,
            cost: r * r / a,
            residual: r,
            weight: 1.0 / a,
            standardised: -r / a.sqrt(),
        };
    }
    let reach = 8.0 * b.sqrt();
    // Each Newton step waits on one division only (the step's, written with a·b cleared
    // from its fractions); the reciprocals serve the result after the iterations.
    let (inv_a, inv_b) = (1.0 / a, 1.0 / b);
    let mut x = start.clamp(s - reach, s + reach).clamp(-1.0, 1.0);
    // The parabola's second derivative magnitude |μ''| = 2·y1/x1² (1), for |ŝ| < x0; the
    // straight part has none.
    let bend = scale * 2.0 * curve.points.y1 / (curve.points.x1 * curve.points.x1);
    for _ in 0..LATENT_ITERATIONS {
        let (mu, slope) = curve.mu_and_slope(x);
        let (f, g) = (scale * mu, scale * slope);
        let f2 = if x.abs() < curve.x0 { -bend.copysign(x) } else { 0.0 };
        // Newton on cᵢ, both derivatives multiplied through by a·b/2; where the residual's
        // term takes the curvature below half the Gauss–Newton one (towards a concave
        // cost), the Gauss–Newton curvature stands instead.
        let gauss_newton = g * g * b + a;
        let newton = gauss_newton - (y - f) * f2 * b;
        let h = if newton > 0.5 * gauss_newton { newton } else { gauss_newton };
        let step = ((y - f) * g * b + (s - x) * a) / h;
        let next = (x + step).clamp(s - reach, s + reach).clamp(-1.0, 1.0);
        let moved = (next - x).abs();
        x = next;
        if moved < 1e-12 {
            break;
        }
    }
    let (mu, slope) = curve.mu_and_slope(x);
    let (f, g) = (scale * mu, scale * slope);
    let d = a + g * g * b;
    let r = f - y;
    Latent {
        slip: x,
        cost: r * r * inv_a + (s - x) * (s - x) * inv_b,
        residual: r * d * inv_a,
        weight: 1.0 / d,
        standardised: -r * d.sqrt() * inv_a,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use qualityrail_model::DefiningPoints;

    #[test]
    fn exact_slip_is_the_ordinary_residual() {
        let c = Curve::new(DefiningPoints { x1: 0.15, y1: 0.6, y2: 0.5 });
        let l = latent(&c, -0.1, -0.5, 1.0, 1e-4, 0.0, 0.0);
        assert_eq!(l.slip, -0.1);
        assert_eq!(l.residual, c.mu_and_slope(-0.1).0 + 0.5);
        assert_eq!(l.weight, 1e4);
    }

    #[test]
    fn latent_slip_is_the_orthogonal_foot() {
        // On the parabola, a point off the curve: the latent slip minimises the cost.
        let c = Curve::new(DefiningPoints { x1: 0.15, y1: 0.6, y2: 0.5 });
        let (s, y, a, b) = (-0.05, -0.3, 1e-4, 9e-6);
        let l = latent(&c, s, y, 1.0, a, b, s);
        let cost = |x: f64| (y - c.mu_and_slope(x).0).powi(2) / a + (s - x).powi(2) / b;
        for dx in [-1e-4, 1e-4] {
            assert!(cost(l.slip + dx) >= l.cost - 1e-9, "{l:?}");
        }
        assert!((cost(l.slip) - l.cost).abs() < 1e-12);
        // The residual and weight reproduce the envelope gradient's factor (f − y)/a.
        let f = c.mu_and_slope(l.slip).0;
        assert!((l.residual * l.weight - (f - y) / a).abs() < 1e-9 * (f - y).abs() / a);
    }

    /// A sample far off the curve (a model that misses the data, as the base fit of a
    /// campaign with an unmodelled effect does), started away from its latent slip: the
    /// Gauss–Newton iteration converges only linearly there and had not reached the
    /// minimum within its iterations, so the cost moved from one evaluation to the next
    /// and the fits around it crawled; the Newton iteration reaches it.
    #[test]
    fn a_sample_far_off_the_curve_reaches_its_latent_minimum() {
        let c = Curve::new(DefiningPoints { x1: 0.15, y1: 0.6, y2: 0.5 });
        let (s, y, a, b) = (-0.1, -0.7, 1e-4, 1.6e-5);
        let l = latent(&c, s, y, 1.0, a, b, s + 0.005);
        let cost = |x: f64| (y - c.mu_and_slope(x).0).powi(2) / a + (s - x).powi(2) / b;
        let h = 1e-7;
        let derivative = (cost(l.slip + h) - cost(l.slip - h)) / (2.0 * h);
        assert!(derivative.abs() < 1e-3, "cost derivative {derivative} at {l:?}");
        assert!(cost(l.slip + 1e-5) >= l.cost && cost(l.slip - 1e-5) >= l.cost, "{l:?}");
    }

    #[test]
    fn deming_is_unbiased_where_ordinary_least_squares_is_not() {
        // A cloud at true slip 0 (free rolling) plus a ramp: the slope through the cloud
        // must not be pulled towards 0 by the slip noise.
        let c = |k: f64| Curve::new(DefiningPoints { x1: 2.0 * 0.6 / k, y1: 0.6, y2: 0.6 });
        let mut state = 3u64;
        let mut normal = move || {
            let mut u = || {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64
            };
            let (p, q) = (u().max(1e-300), u());
            (-2.0 * p.ln()).sqrt() * (2.0 * std::f64::consts::PI * q).cos()
        };
        let (sa, sb) = (0.01, 0.003);
        let mut data = Vec::new();
        for i in 0..4000 {
            let t = if i < 2000 { 0.0 } else { -0.03 * (i - 2000) as f64 / 2000.0 };
            let y = c(8.0).mu_and_slope(t).0 + sa * normal();
            data.push((t + sb * normal(), y));
        }
        let total = |k: f64, b: f64| -> f64 {
            let curve = c(k);
            data.iter().map(|&(s, y)| latent(&curve, s, y, 1.0, sa * sa, b, s).cost).sum()
        };
        let best = |b: f64| {
            (0..400).map(|i| 6.0 + i as f64 * 0.01).min_by(|p, q| total(*p, b).total_cmp(&total(*q, b))).unwrap()
        };
        let ols = best(0.0);
        let eiv = best(sb * sb);
        assert!(ols < 7.6, "ordinary least squares is biased low here: {ols}");
        assert!((eiv - 8.0).abs() < 0.2, "errors in variables: {eiv}");
    }
}
