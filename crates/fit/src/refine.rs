//! Step 3 (optional) of the fit: direct least squares on the raw samples.
//!
//! Starting from the surfaces of step 2, all coefficients of one rail condition (the
//! three laws x1, y1, y2 in their chosen forms, 9–15 numbers) are adjusted together to
//! minimise ½·Σ (Fz·μ(s; x1, y1, y2 at the sample's load and speed) − F)² over every
//! sample of the fit scenarios, in newtons (with a measured slip, the errors-in-variables
//! cost of [`crate::eiv`] instead), robustly as step 1: each sample's term carries a Huber
//! weight ([`crate::points::huber_weights`]), set first from the residuals of the step-2
//! surfaces, then once more from those of the first fit, which is then fitted again.
//! Samples are grouped by their (load, speed),
//! to [`GROUP_RESOLUTION`]: within a group the points are the same (the force scale is
//! each sample's own load), so the normal equations are accumulated per group as a 3 × 3
//! matrix in (x1, y1, y2) and chained through the surfaces' gradient, which keeps an
//! iteration at one curve evaluation per sample.

use std::cell::RefCell;
use std::collections::HashMap;

use qualityrail_model::curve::Curve;
use qualityrail_model::params::PointLaw;
use qualityrail_model::{DefiningPoints, Params};

use crate::data::{Condition, ScenarioData};
use crate::eiv;
use crate::lm::{self, Normal, Problem};
use crate::params::{law, set_law, Coordinate};
use crate::points::{self, X1_RANGE};
use crate::surface::{gradient, law_value, pack, unpack, Axes, Forms};

/// Samples at one (load, speed), to [`GROUP_RESOLUTION`].
struct Group {
    dl: f64,
    dv: f64,
    /// Each sample's own vertical load (N), the force scale.
    load_n: Vec<f64>,
    slip: Vec<f64>,
    force: Vec<f64>,
    /// Each sample's slip noise variance (1) and force noise variance (N²); used only
    /// when the problem is an errors-in-variables one.
    slip_var: Vec<f64>,
    force_var: Vec<f64>,
    /// The latent slips of the errors-in-variables fit, warm-started.
    latent: RefCell<Vec<f64>>,
    /// Each sample's robust (Huber) weight (1), 1 until the first reweighting.
    weight: Vec<f64>,
}

/// Resolution of the grouping (1): samples whose relative load and speed deviations agree
/// to this share the points of the group's first sample. A measured (noisy) load would
/// otherwise make every sample its own group; the points' error is then below 10⁻³ of
/// their load and speed slopes.
pub const GROUP_RESOLUTION: f64 = 1e-3;

/// The refinement of one condition as a least-squares problem.
struct RawProblem {
    forms: [Forms; 3],
    groups: Vec<Group>,
    /// Whether the slip is measured with noise: errors in variables ([`crate::eiv`]).
    eiv: bool,
}

impl RawProblem {
    /// The three laws of the coefficient vector `x` (laid out law after law).
    fn laws(&self, x: &[f64]) -> [PointLaw; 3] {
        let mut k = 0;
        self.forms.map(|f| {
            let n = f.coefficients();
            let law = unpack(&x[k..k + n], f);
            k += n;
            law
        })
    }

    fn points(laws: &[PointLaw; 3], g: &Group) -> DefiningPoints {
        DefiningPoints {
            x1: law_value(&laws[0], g.dl, g.dv),
            y1: law_value(&laws[1], g.dl, g.dv),
            y2: law_value(&laws[2], g.dl, g.dv),
        }
    }

    fn usable(p: &DefiningPoints) -> bool {
        p.x1 >= X1_RANGE.0 && p.x1 <= X1_RANGE.1 && p.tangent_slip().is_some()
    }

    /// Each sample's residual at `x`, group by group: the standardised
    /// errors-in-variables one (1) with a measured slip, the residual in μ (1) otherwise, as
    /// step 1 takes it (a force residual would give the high loads' samples, whose noise is
    /// larger, less weight).
    fn standardised(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let laws = self.laws(x);
        self.groups
            .iter()
            .map(|g| {
                let curve = Curve::new(Self::points(&laws, g));
                if self.eiv {
                    let latent = g.latent.borrow();
                    (0..g.slip.len())
                        .map(|i| eiv::latent(&curve, g.slip[i], g.force[i], g.load_n[i], g.force_var[i], g.slip_var[i], latent[i]).standardised)
                        .collect()
                } else {
                    g.slip.iter().zip(&g.force).zip(&g.load_n).map(|((&s, &f), &l)| curve.mu_and_slope(s).0 - f / l).collect()
                }
            })
            .collect()
    }

    /// Sets the samples' Huber weights from their residuals at `x`
    /// ([`points::huber_weights`], as step 1 does); false, the weights as they were, when
    /// the residuals' scale is zero (an exact fit).
    fn reweight(&mut self, x: &[f64]) -> bool {
        let residuals: Vec<f64> = self.standardised(x).into_iter().flatten().collect();
        let mut weight = vec![1.0; residuals.len()];
        if !points::huber_weights(&residuals, &mut weight) {
            return false;
        }
        let mut rest = &weight[..];
        for g in &mut self.groups {
            let (mine, others) = rest.split_at(g.weight.len());
            g.weight.copy_from_slice(mine);
            rest = others;
        }
        true
    }
}

impl Problem for RawProblem {
    fn parameters(&self) -> usize {
        self.forms.iter().map(|f| f.coefficients()).sum()
    }

    fn evaluate(&self, x: &[f64], mut normal: Option<&mut Normal>) -> f64 {
        let n = self.parameters();
        let laws = self.laws(x);
        let mut cost = 0.0;
        let mut chain = vec![0.0; 3 * n];
        for g in &self.groups {
            let p = Self::points(&laws, g);
            let curve = Curve::new(p);
            let partials = curve.mu_partials();
            let mut h = [[0.0; 3]; 3];
            let mut b = [0.0; 3];
            if self.eiv {
                let mut latent = g.latent.borrow_mut();
                for i in 0..g.slip.len() {
                    let load = g.load_n[i];
                    let l = eiv::latent(&curve, g.slip[i], g.force[i], load, g.force_var[i], g.slip_var[i], latent[i]);
                    latent[i] = l.slip;
                    let w = g.weight[i];
                    cost += 0.5 * w * l.cost;
                    if normal.is_some() {
                        let j = partials.at(l.slip).map(|d| d * load);
                        for a in 0..3 {
                            b[a] += w * l.weight * j[a] * l.residual;
                            for c in 0..3 {
                                h[a][c] += w * l.weight * j[a] * j[c];
                            }
                        }
                    }
                }
            }
            for (((&s, &f), &load), &w) in g.slip.iter().zip(&g.force).zip(&g.load_n).zip(&g.weight).filter(|_| !self.eiv) {
                let r = load * curve.mu_and_slope(s).0 - f;
                cost += 0.5 * w * r * r;
                if normal.is_some() {
                    let j = partials.at(s).map(|d| d * load);
                    for a in 0..3 {
                        b[a] += w * j[a] * r;
                        for c in 0..3 {
                            h[a][c] += w * j[a] * j[c];
                        }
                    }
                }
            }
            if let Some(normal) = normal.as_deref_mut() {
                // chain = ∂(x1, y1, y2)/∂x, 3 × n, block per law.
                chain.iter_mut().for_each(|v| *v = 0.0);
                let mut k = 0;
                for (c, (law, forms)) in laws.iter().zip(self.forms).enumerate() {
                    let m = forms.coefficients();
                    gradient(law, forms, g.dl, g.dv, &mut chain[c * n + k..c * n + k + m]);
                    k += m;
                }
                for i in 0..n {
                    let gi = [chain[i], chain[n + i], chain[2 * n + i]];
                    normal.jtr[i] += gi[0] * b[0] + gi[1] * b[1] + gi[2] * b[2];
                    for j in 0..n {
                        let gj = [chain[j], chain[n + j], chain[2 * n + j]];
                        let mut v = 0.0;
                        for a in 0..3 {
                            for c in 0..3 {
                                v += gi[a] * h[a][c] * gj[c];
                            }
                        }
                        normal.jtj[i * n + j] += v;
                    }
                }
            }
        }
        cost
    }

    fn feasible(&self, x: &[f64]) -> bool {
        let laws = self.laws(x);
        self.groups
            .iter()
            .all(|g| Self::usable(&Self::points(&laws, g)))
    }
}

/// What the refinement of one condition did.
#[derive(Clone, Debug, PartialEq)]
pub struct Refinement {
    /// The condition.
    pub condition: Condition,
    /// Samples used.
    pub samples: usize,
    /// RMS force error over those samples before (N).
    pub rmse_before_n: f64,
    /// RMS force error after (N).
    pub rmse_after_n: f64,
    /// The objective before and after, both under the Huber weights the fit ended with (all
    /// 1 for a plain refinement):
    /// ½·Σ wᵢ·residualᵢ² in N² for an exactly recorded slip, ½·Σ wᵢ·cᵢ (1, [`crate::eiv`])
    /// for a measured one. The refinement is kept only if it did not rise (with Huber
    /// weights a sanity check: the weights come from the first fit's residuals).
    pub cost: [f64; 2],
    /// Levenberg–Marquardt iterations, both fits together.
    pub iterations: usize,
}

/// Refines the `condition` surfaces of `params` (laws in `forms`, ordered x1, y1, y2) on
/// the raw samples of `data` (the fit scenarios of that condition), with Huber weights
/// where `robust` (see the module documentation), by plain least squares otherwise.
/// Returns the refined parameters (not yet validated) and what was done; `None` without
/// samples.
pub fn refine(
    params: &Params,
    condition: Condition,
    forms: [Forms; 3],
    data: &[&ScenarioData],
    robust: bool,
) -> Option<(Params, Refinement)> {
    let axes = Axes::of(params);
    let mut index: HashMap<(i64, i64), usize> = HashMap::new();
    let mut groups: Vec<Group> = Vec::new();
    let eiv = data.iter().any(|d| d.noisy_slip());
    let fallback_var = {
        let mut v: Vec<f64> = data.iter().flat_map(|d| d.force_var.iter().copied()).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(1.0)
    };
    for d in data {
        let noisy = d.noisy_slip();
        for i in 0..d.len() {
            let (dl, dv) = axes.deviations(d.load[i], d.speed[i]);
            let key = ((dl / GROUP_RESOLUTION).round() as i64, (dv / GROUP_RESOLUTION).round() as i64);
            let g = *index.entry(key).or_insert_with(|| {
                groups.push(Group {
                    dl,
                    dv,
                    load_n: Vec::new(),
                    slip: Vec::new(),
                    force: Vec::new(),
                    slip_var: Vec::new(),
                    force_var: Vec::new(),
                    latent: RefCell::new(Vec::new()),
                    weight: Vec::new(),
                });
                groups.len() - 1
            });
            groups[g].load_n.push(d.load[i]);
            groups[g].slip.push(d.slip[i]);
            groups[g].force.push(d.force[i]);
            groups[g].weight.push(1.0);
            if eiv {
                groups[g].slip_var.push(if noisy { d.slip_var[i] } else { 0.0 });
                groups[g].force_var.push(d.force_var.get(i).copied().unwrap_or(fallback_var));
                groups[g].latent.get_mut().push(d.slip[i]);
            }
        }
    }
    let samples: usize = groups.iter().map(|g| g.slip.len()).sum();
    if samples == 0 {
        return None;
    }
    let mut problem = RawProblem { forms, groups, eiv };
    let x0: Vec<f64> = Coordinate::ALL
        .iter()
        .zip(forms)
        .flat_map(|(&c, f)| pack(law(params, condition, c), f))
        .collect();
    if !problem.feasible(&x0) {
        return None;
    }
    // Robust as step 1 is: Huber weights from the residuals of the surfaces (a robust
    // start, their points are step 1's), a fit, then the weights again from its residuals
    // and a last fit. Samples far off the curve (a recorder's filter smearing the fast
    // run through the peak to lock-up) would otherwise pull the laws of every scenario:
    // x1 by 3–10 % on the fourth independent generator's recorder H, whose step-1 points
    // were within 1.7 %.
    let mut cost0 = problem.evaluate(&x0, None); // also warm-starts the latent slips at x0
    let options = lm::Options { max_iterations: 100, ..Default::default() };
    if robust {
        problem.reweight(&x0);
    }
    let mut out = lm::minimize(&problem, &x0, &options);
    let mut iterations = out.iterations;
    if robust && problem.reweight(&out.x) {
        out = lm::minimize(&problem, &out.x, &options);
        iterations += out.iterations;
    }
    if robust {
        // The objective before, under the weights the fit ended with.
        cost0 = problem.evaluate(&x0, None);
    }
    let laws = problem.laws(&out.x);
    let mut refined = params.clone();
    for (c, l) in Coordinate::ALL.iter().zip(laws) {
        set_law(&mut refined, condition, *c, l);
    }
    // The plain RMS force error at the recorded slips, for the report.
    let rmse = |x: &[f64]| {
        let laws = problem.laws(x);
        let mut sq = 0.0;
        for g in &problem.groups {
            let curve = Curve::new(RawProblem::points(&laws, g));
            for ((&s, &f), &load) in g.slip.iter().zip(&g.force).zip(&g.load_n) {
                let r = load * curve.mu_and_slope(s).0 - f;
                sq += r * r;
            }
        }
        (sq / samples as f64).sqrt()
    };
    Some((
        refined,
        Refinement {
            condition,
            samples,
            rmse_before_n: rmse(&x0),
            rmse_after_n: rmse(&out.x),
            cost: [cost0, out.cost],
            iterations,
        },
    ))
}
