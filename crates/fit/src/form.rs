//! The bootstrap's level 3: a model-form term for errors common to every scenario of a
//! campaign, sized from the fit's own systematic residuals.
//!
//! Resampling runs (level 1) and scenario residuals (level 2) cannot see an error shared
//! by every scenario, such as a deviation of the real curve from QUALITYRAIL's
//! parabola-and-line shape: it biases all points alike. Part of such a deviation is
//! absorbed by the three defining points of each scenario (that part moves the points
//! and leaves no trace); the rest stays in the curve residual. The rest is what the data
//! reveal, and it is what this term measures.
//!
//! The deviation is modelled, in friction per peak friction and as a function of |slip|,
//! as `δ(s)/y1 = Σₖ aₖ·sin(kπ·min(|s|, 1))·sign(s)`, k = 1..[`HALF_WAVES`] (smooth, zero
//! at rest and at lock), with the aₖ independent, mean 0, variance σ², the same for
//! every scenario of the campaign (both conditions). For each fit scenario j:
//!
//! - `G_j` (3 × K): the change of its defining points per unit aₖ, from the linearised
//!   step-1 least squares at the nominal points: `G = (JᵀWJ)⁻¹JᵀW·φ`, J = ∂μ/∂(x1, y1, y2)
//!   at its samples, W the errors-in-variables weights `1/(var μ + (dμ/ds)²·var s)` (1 with
//!   an exactly recorded slip), scaled by the scenario's y1;
//! - `v_jk(b)`: the visible part `φₖ − J·Gₖ/y1`, averaged in bins b of |slip|;
//! - `R_j(b)`: its residual `sign(s)·(μ − μ̃(s))/y1`, averaged in the same bins over all
//!   its runs with the same weights, against the nominal curve μ̃ as the slip channel
//!   sees it (the curve averaged over the slip noise, so that the noise's smoothing of
//!   the peak is not taken for form error), then projected by least squares onto the
//!   span of its visible shapes v_j1..v_jK: only what a deviation of this family could
//!   have left counts (a residual of another shape, e.g. a narrow one where the slip
//!   changes fast, is not form error of this kind). Samples within
//!   [`NOISE_CUT`] slip-noise deviations of zero slip are left out.
//!
//! Then `E[R_j(b)·R_l(b)] = σ²·Σₖ v_jk(b)·v_lk(b)` for two different scenarios j ≠ l
//! (the projection of `V_j·a` onto the span of `V_j` is itself): their noise and their
//! own errors (slip offset, ramps — level 2's business) are independent and drop out of
//! the cross products, while the common deviation stays. The method-of-moments
//! estimate is
//!
//! `σ̂² = max(0, Σ_b Σ_{j≠l} R_j(b)·R_l(b) / Σ_b Σ_{j≠l} Σₖ v_jk(b)·v_lk(b))`.
//!
//! Each bootstrap replicate draws `a* ~ N(0, σ̂²·I)` once for the campaign and adds
//! `G_j·a*` to every scenario's points before the laws are fitted. Without common
//! systematic residuals (a rig whose curve is a QUALITYRAIL curve) σ̂ is near 0 and the
//! term vanishes.
//!
//! Assumptions, stated as such: the deviation is smooth in |slip| with up to
//! [`HALF_WAVES`] half-waves over the slip range (the synthetic rig's form deviation is
//! of this family, so on rig data the shape model is right by construction; a real rig
//! need not be), its coefficients are exchangeable (isotropic), and the linearisation
//! holds (deviations of a few per mille of the peak). Other campaign-wide errors (a
//! channel skew, the anti-alias filter, the slip noise where the slip changes fast)
//! leave residuals too; the part of them that looks like such a deviation enters σ̂ and
//! is carried through the same shapes, as if it were form error (on the `realistic`
//! rig profile this makes the term several times larger than the form deviation alone
//! would; see the README's coverage table).

// The index loops spell out the sums of the formulas above over samples, bins and shapes.
#![allow(clippy::needless_range_loop)]

use qualityrail_campaign::scenario;
use qualityrail_campaign::Campaign;
use qualityrail_model::curve::Curve;
use qualityrail_model::DefiningPoints;

use std::collections::HashMap;

use crate::data::ScenarioData;
use crate::pipeline::Fit;

/// Number of half-waves K of the deviation's shapes sin(kπ|s|), k = 1..K.
pub const HALF_WAVES: usize = 3;
/// Number of equal |slip| bins over [0, 1] in which residuals are averaged.
pub const BINS: usize = 40;
/// Samples with |slip| within this many slip-noise standard deviations of 0 are left
/// out of the residual bins (1): there the recorded slip of a free-rolling wheel (true
/// slip 0) is noise, and the residual against the curve at the recorded slip is
/// −(dμ/ds)·|noise|, not form error.
pub const NOISE_CUT: f64 = 5.0;
/// Fewest samples of a scenario in a bin for the bin to count for that scenario.
pub const MIN_BIN_SAMPLES: usize = 20;

/// The model-form term of a nominal fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FormTerm {
    /// σ̂: standard deviation of each shape coefficient aₖ (1, per unit peak friction).
    pub sigma: f64,
    /// Per fit scenario: the change of (x1, y1, y2) per unit aₖ, `[k][coordinate]` (1).
    pub shifts: HashMap<String, [[f64; 3]; HALF_WAVES]>,
    /// Numerator of σ̂² (the cross products of the residuals, 1).
    pub cross_residual: f64,
    /// Denominator of σ̂² (the cross products of the visible shapes, 1).
    pub cross_visible: f64,
}

impl FormTerm {
    /// The term that adds nothing.
    pub fn zero() -> FormTerm {
        FormTerm { sigma: 0.0, shifts: HashMap::new(), cross_residual: 0.0, cross_visible: 0.0 }
    }

    /// The change of scenario `name`'s point coordinate `c` (0 = x1, 1 = y1, 2 = y2) for
    /// shape coefficients `a` (1); 0 for a scenario the term does not know.
    pub fn shift(&self, name: &str, c: usize, a: &[f64; HALF_WAVES]) -> f64 {
        self.shifts.get(name).map_or(0.0, |g| (0..HALF_WAVES).map(|k| a[k] * g[k][c]).sum())
    }
}

/// Shape k (0-based) at slip s: sin((k+1)π·min(|s|, 1))·sign(s) (1).
fn shape(k: usize, s: f64) -> f64 {
    ((k + 1) as f64 * std::f64::consts::PI * s.abs().min(1.0)).sin() * s.signum()
}

/// The bin of |s|, if within [0, 1].
fn bin(s: f64) -> Option<usize> {
    let u = s.abs();
    (u <= 1.0).then(|| ((u * BINS as f64) as usize).min(BINS - 1))
}

/// Solves the 3 × 3 system `a·x = b` by Cramer's rule; `None` if singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let mut x = [0.0; 3];
    for (i, xi) in x.iter_mut().enumerate() {
        let mut m = a;
        for r in 0..3 {
            m[r][i] = b[r];
        }
        *xi = det(m) / d;
    }
    Some(x)
}

/// What one scenario contributes: its binned residual, binned visible shapes and point
/// shifts.
struct ScenarioTerm {
    /// R(b), `None` where the bin has too few samples.
    residual: Vec<Option<f64>>,
    /// v_k(b), `[k][b]` (0 where the bin has too few samples).
    visible: [Vec<f64>; HALF_WAVES],
    /// Change of (x1, y1, y2) per unit aₖ.
    shifts: [[f64; 3]; HALF_WAVES],
}

/// The residual average of μ(s + e) over the slip noise e ~ N(0, var): three-point
/// Gauss–Hermite rule (exact for cubics).
fn mu_seen(curve: &Curve, s: f64, var: f64) -> f64 {
    if var <= 0.0 {
        return curve.mu_and_slope(s).0;
    }
    let h = (3.0 * var).sqrt();
    (4.0 * curve.mu_and_slope(s).0 + curve.mu_and_slope(s + h).0 + curve.mu_and_slope(s - h).0) / 6.0
}

/// The contribution of one scenario with nominal points `points`; `None` if its
/// linearised fit is singular.
fn scenario_term(data: &ScenarioData, points: DefiningPoints) -> Option<ScenarioTerm> {
    let curve = Curve::new(points);
    let noisy = data.noisy_slip();
    let n = data.len();
    // Weighted normal equations for (x1, y1, y2) and their right-hand sides per shape.
    let mut jtj = [[0.0; 3]; 3];
    let mut jtp = [[0.0; 3]; HALF_WAVES];
    let mut weight = vec![0.0; n];
    for i in 0..n {
        let s = data.slip[i];
        let sens = curve.sensitivity(s);
        let w = if noisy {
            let l = data.load[i];
            let slope = curve.mu_and_slope(s).1;
            1.0 / (data.force_var[i] / (l * l) + slope * slope * data.slip_var[i])
        } else {
            1.0
        };
        if !w.is_finite() {
            continue;
        }
        weight[i] = w;
        for r in 0..3 {
            for c in 0..3 {
                jtj[r][c] += w * sens.mu[r] * sens.mu[c];
            }
            for (k, row) in jtp.iter_mut().enumerate() {
                row[r] += w * sens.mu[r] * shape(k, s);
            }
        }
    }
    let mut g = [[0.0; 3]; HALF_WAVES];
    for k in 0..HALF_WAVES {
        g[k] = solve3(jtj, jtp[k])?;
    }
    // Bin means, weighted as the fit weighs the samples (errors in variables):
    // residual and visible shapes, sign-folded.
    let mut count = vec![0usize; BINS];
    let mut total = vec![0.0; BINS];
    let mut res = vec![0.0; BINS];
    let mut vis: [Vec<f64>; HALF_WAVES] = std::array::from_fn(|_| vec![0.0; BINS]);
    for i in 0..n {
        let s = data.slip[i];
        let var = if noisy { data.slip_var[i] } else { 0.0 };
        // Near rest the recorded slip is mostly noise around the free rolling's s = 0,
        // and a residual against it is the noise's, not the curve's.
        if s.abs() <= NOISE_CUT * var.sqrt() {
            continue;
        }
        let Some(b) = bin(s).filter(|_| weight[i] > 0.0 && s != 0.0) else { continue };
        let (sign, w) = (s.signum(), weight[i]);
        let sens = curve.sensitivity(s);
        let mu = data.force[i] / data.load[i];
        count[b] += 1;
        total[b] += w;
        res[b] += w * sign * (mu - mu_seen(&curve, s, var)) / points.y1;
        for k in 0..HALF_WAVES {
            let absorbed: f64 = (0..3).map(|c| sens.mu[c] * g[k][c]).sum();
            vis[k][b] += w * sign * (shape(k, s) - absorbed);
        }
    }
    let residual = (0..BINS).map(|b| (count[b] >= MIN_BIN_SAMPLES).then(|| res[b] / total[b])).collect();
    for v in &mut vis {
        for b in 0..BINS {
            v[b] = if count[b] >= MIN_BIN_SAMPLES { v[b] / total[b] } else { 0.0 };
        }
    }
    let shifts = std::array::from_fn(|k| std::array::from_fn(|c| points.y1 * g[k][c]));
    Some(ScenarioTerm { residual, visible: vis, shifts })
}

/// Replaces a scenario's binned residual by its least-squares projection onto the span
/// of its visible shapes (over the bins it has): the part of the residual a form
/// deviation could have left. Unchanged if the shapes' Gram matrix is singular.
fn project(t: &mut ScenarioTerm) {
    let mut gram = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for (b, r) in t.residual.iter().enumerate() {
        let Some(r) = r else { continue };
        for k in 0..HALF_WAVES {
            rhs[k] += t.visible[k][b] * r;
            for m in 0..HALF_WAVES {
                gram[k][m] += t.visible[k][b] * t.visible[m][b];
            }
        }
    }
    let Some(c) = solve3(gram, rhs) else { return };
    for (b, r) in t.residual.iter_mut().enumerate() {
        if let Some(r) = r {
            *r = (0..HALF_WAVES).map(|k| c[k] * t.visible[k][b]).sum();
        }
    }
}

/// The model-form term of `nominal`, the fit of `campaign` (see the module
/// documentation). Scenarios whose linearised fit is singular are left out; with fewer
/// than two scenarios the term is zero.
pub fn form_term(campaign: &Campaign, nominal: &Fit) -> FormTerm {
    let groups = scenario::group(campaign);
    let terms: Vec<(String, ScenarioTerm)> = nominal
        .scenarios
        .iter()
        .filter_map(|f| {
            let g = groups.iter().find(|g| g.name == f.name)?;
            let data = ScenarioData::gather_measured(campaign, g, &nominal.noise);
            Some((f.name.clone(), scenario_term(&data, f.extracted.points)?))
        })
        .collect();
    if terms.len() < 2 {
        return FormTerm::zero();
    }
    let mut terms = terms;
    for (_, t) in &mut terms {
        project(t);
    }
    // Σ_{j≠l} x_j·x_l = (Σ x)² − Σ x², bin by bin over the scenarios present in the bin.
    let (mut num, mut den) = (0.0, 0.0);
    for b in 0..BINS {
        let present: Vec<&ScenarioTerm> = terms.iter().map(|(_, t)| t).filter(|t| t.residual[b].is_some()).collect();
        if present.len() < 2 {
            continue;
        }
        let r: Vec<f64> = present.iter().map(|t| t.residual[b].unwrap_or(0.0)).collect();
        let (sum, sq) = (r.iter().sum::<f64>(), r.iter().map(|x| x * x).sum::<f64>());
        num += sum * sum - sq;
        for k in 0..HALF_WAVES {
            let v: Vec<f64> = present.iter().map(|t| t.visible[k][b]).collect();
            let (sum, sq) = (v.iter().sum::<f64>(), v.iter().map(|x| x * x).sum::<f64>());
            den += sum * sum - sq;
        }
    }
    let sigma = if den > 0.0 && num > 0.0 { (num / den).sqrt() } else { 0.0 };
    FormTerm {
        sigma,
        shifts: terms.into_iter().map(|(name, t)| (name, t.shifts)).collect(),
        cross_residual: num,
        cross_visible: den,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve3_solves() {
        let a = [[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 4.0]];
        let x = solve3(a, [3.0, 5.0, 5.0]).unwrap();
        for (xi, want) in x.iter().zip([1.0, 1.0, 1.0]) {
            assert!((xi - want).abs() < 1e-12, "{x:?}");
        }
        assert!(solve3([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]], [1.0, 2.0, 3.0]).is_none());
    }

    #[test]
    fn shapes_vanish_at_rest_and_lock_and_are_odd() {
        for k in 0..HALF_WAVES {
            assert_eq!(shape(k, 0.0), 0.0);
            assert!(shape(k, 1.0).abs() < 1e-12);
            assert!((shape(k, 0.3) + shape(k, -0.3)).abs() < 1e-15);
        }
    }

    #[test]
    fn noise_average_of_the_curve_lowers_the_peak() {
        let curve = Curve::new(DefiningPoints { x1: 0.15, y1: 0.3, y2: 0.32 });
        let plain = mu_seen(&curve, 0.15, 0.0);
        let seen = mu_seen(&curve, 0.15, 0.003f64.powi(2));
        assert_eq!(plain, curve.mu_and_slope(0.15).0);
        assert!(seen < plain && plain - seen < 1e-3, "{plain} {seen}");
    }
}
