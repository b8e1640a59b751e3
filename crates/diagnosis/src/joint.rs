//! The joint least-squares fit of a candidate effect together with the base model's
//! load and speed laws, in the time domain.
//!
//! A base model fitted without an effect has absorbed part of it into its laws: a lag
//! whose time constant falls with speed, heating that grows with load and speed, a
//! friction drop with sliding speed all bend the per-scenario points and so the load and
//! speed slopes of x1, y1 and y2. Freeing only the levels cannot undo that, so every
//! coefficient the base laws have (A, and the load and speed c1, c2 that are not zero)
//! is fitted again together with the effect's 1–3 parameters, on the calibration runs'
//! force samples (every [`RESIDUAL_STRIDE`]-th sample; the model is integrated at the
//! full sample rate where the effect has a state).
//!
//! The Jacobian is assembled from the points. A sample's residual depends on the laws
//! only through its own points (x1, y1, y2 at its load and speed), so three perturbed
//! predictions (every law's A of one coordinate scaled by the same small factor) give
//! every sample's ∂r/∂ln x1, ∂r/∂ln y1, ∂r/∂ln y2, which the laws' gradients chain to
//! their coefficients: once per run where the run's load and speed are constant (within
//! [`CONSTANT_SPREAD`]; summed as Cᵀ·H·C), per sample where they vary. One iteration costs 4 + (effect parameters)
//! predictions of the calibration runs, whatever the number of law coefficients (up to 30).

use std::collections::HashMap;
use std::sync::Mutex;

use rayon::prelude::*;

use qualityrail_campaign::Run;
use qualityrail_fit::lm::{self, Normal, Problem};
use qualityrail_fit::data::Condition;
use qualityrail_fit::params::{law, set_law, Coordinate};
use qualityrail_fit::surface::Axes;
use qualityrail_model::{Model, Params, Stepper};

use crate::noise::RunWeights;
use crate::series;

/// Residual stride of the least-squares fits (1 = every sample).
pub const RESIDUAL_STRIDE: usize = 4;

/// Relative step of the point perturbations (1).
const POINT_STEP: f64 = 1e-4;

/// The effect part of a joint fit: its free variables and how they enter the parameters.
pub trait EffectVariables: Sync {
    /// Start values of the effect's free variables.
    fn start(&self) -> Vec<f64>;
    /// Further start values, for an effect whose forms have separate minima (e.g. the
    /// force lag and the slip lag of a relaxation); the fit starts from each and keeps
    /// the lowest calibration cost. None by default.
    fn other_starts(&self) -> Vec<Vec<f64>> {
        Vec::new()
    }
    /// Starts tried after [`EffectVariables::other_starts`] that are only probed: each is
    /// run in full only where its probe ends below the best fit so far, whether or not the
    /// first start's fit converged ([`best_of_starts`]) — for a basin that a probe reaches.
    /// None by default.
    fn probed_starts(&self) -> Vec<Vec<f64>> {
        Vec::new()
    }
    /// Writes the effect variables `x` into `p`.
    fn apply(&self, p: &mut Params, x: &[f64]);
    /// Whether the effect needs the model integrated in time (a state).
    fn has_state(&self) -> bool;
    /// The effect variables bounded below by 0 (indices into [`EffectVariables::start`]'s
    /// vector; none by default): the fit's steps stop at 0 ([`Problem::nonnegative`]).
    fn nonnegative(&self) -> Vec<usize> {
        Vec::new()
    }
}

/// No effect: the laws alone (the base refitted in the time domain).
pub struct NoEffect;

impl EffectVariables for NoEffect {
    fn start(&self) -> Vec<f64> {
        Vec::new()
    }
    fn apply(&self, _p: &mut Params, _x: &[f64]) {}
    fn has_state(&self) -> bool {
        false
    }
}

/// Which coefficient of a law a variable is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Coefficient {
    /// A, as the relative change A = A₀·(1 + x).
    Level,
    /// Load c1 (additive).
    LoadC1,
    /// Load c2 (additive).
    LoadC2,
    /// Speed c1 (additive).
    SpeedC1,
    /// Speed c2 (additive).
    SpeedC2,
}

/// One free law coefficient.
#[derive(Clone, Copy, Debug)]
struct LawVariable {
    condition: Condition,
    coordinate: Coordinate,
    coefficient: Coefficient,
}

/// Position of `q` in [`Coordinate::ALL`] (x1 0, y1 1, y2 2): its slot among the point
/// derivatives.
fn slot(q: Coordinate) -> usize {
    Coordinate::ALL.iter().position(|c| *c == q).expect("every coordinate is in ALL")
}

/// A calibration run with its rail condition and deviations.
struct Member<'a> {
    run: &'a Run,
    condition: Condition,
    /// Deviations of the run's nominal (median) load and speed.
    dl: f64,
    dv: f64,
    /// Whether the run's load and speed stay within [`CONSTANT_SPREAD`] of the nominal
    /// (then the chain is taken once per run); otherwise it is taken per sample.
    constant: bool,
    /// Per sample, the residual's weight: the metric's whitening gain
    /// ([`crate::noise`]), so that samples whose force the slip noise hides (the steep
    /// low-slip branch) count as little as their noise allows; `None` = 1.
    gain: Option<&'a [f64]>,
}

/// Largest deviation of a sample's relative load or speed deviation from the run's nominal
/// one (1) for which the run counts as at constant load and speed: the chain's error is
/// then a few per cent of the slope terms' gradient, which only slows the convergence.
pub const CONSTANT_SPREAD: f64 = 0.02;

/// A point of the joint problem and its residuals per run (`[run] → residuals`).
type Costed = (Vec<f64>, Vec<Vec<f64>>);

/// The joint problem.
struct Joint<'a> {
    effect: &'a dyn EffectVariables,
    axes: Axes,
    base: &'a Params,
    members: Vec<Member<'a>>,
    laws: Vec<LawVariable>,
    stateless: bool,
    /// The point of the last evaluation without the normal equations and its residuals
    /// (`[run] → residuals`): the Levenberg–Marquardt solver costs a trial first
    /// ([`Problem::cost_first`]) and asks for the normal equations at the same point
    /// once it accepts it, which then need only the stepped predictions.
    last_costed: Mutex<Option<Costed>>,
}

impl Joint<'_> {
    fn effect_len(&self) -> usize {
        self.effect.start().len()
    }

    fn params(&self, x: &[f64]) -> Params {
        let mut p = self.base.clone();
        let k = self.effect_len();
        self.effect.apply(&mut p, &x[..k]);
        for (v, &value) in self.laws.iter().zip(&x[k..]) {
            let a0 = law(self.base, v.condition, v.coordinate).at_reference;
            let mut l = law(&p, v.condition, v.coordinate).clone();
            match v.coefficient {
                Coefficient::Level => l.at_reference = a0 * (1.0 + value),
                Coefficient::LoadC1 => l.load.c1 += value,
                Coefficient::LoadC2 => l.load.c2 += value,
                Coefficient::SpeedC1 => l.speed.c1 += value,
                Coefficient::SpeedC2 => l.speed.c2 += value,
            }
            set_law(&mut p, v.condition, v.coordinate, l);
        }
        p
    }

    /// The residuals (data − model) of `member`'s run at the strided samples, times the
    /// run's gains if it has any.
    fn run_residuals(&self, model: &Model, member: &Member) -> Vec<f64> {
        let (run, gain) = (member.run, member.gain);
        if !self.stateless {
            return series::strided_residuals(model, run, RESIDUAL_STRIDE, gain);
        }
        let mut stepper = Stepper::new(model);
        (0..run.len())
            .step_by(RESIDUAL_STRIDE)
            .map(|i| {
                let r = run.force_n[i] - stepper.steady_force(&series::operating(run, i));
                gain.map_or(r, |g| r * g[i])
            })
            .collect()
    }

    /// The residuals of member `r`'s run for every model of `models` (`None` = invalid
    /// set: no residuals), one model after the other (stepping them side by side along
    /// the run was slower: one model's step and state stay in registers).
    fn run_residuals_of_each(&self, models: &[Option<Model>], r: usize) -> Vec<Vec<f64>> {
        let member = &self.members[r];
        models.iter().map(|m| m.as_ref().map_or_else(Vec::new, |m| self.run_residuals(m, member))).collect()
    }

    /// The residuals of every run for every model of `models` (`None` = invalid set),
    /// a run (all models) at a time on rayon's pool, whose workers the other candidates'
    /// fits share: `[model][run] → residuals`.
    fn residuals(&self, models: &[Option<Model>]) -> Vec<Vec<Vec<f64>>> {
        let per_run: Vec<Vec<Vec<f64>>> = (0..self.members.len()).into_par_iter().map(|r| self.run_residuals_of_each(models, r)).collect();
        let mut out: Vec<Vec<Vec<f64>>> = models.iter().map(|_| Vec::with_capacity(self.members.len())).collect();
        for per_model in per_run {
            for (m, v) in per_model.into_iter().enumerate() {
                out[m].push(v);
            }
        }
        out
    }

    /// ∂ln(point)/∂(law variable `v`) for a sample of rail condition `condition` at the
    /// deviations `dl`, `dv` (0 when unrelated); `x` is the variable's value.
    fn chain(&self, condition: Condition, dl: f64, dv: f64, v: &LawVariable, x: f64, p: &Params) -> f64 {
        if v.condition != condition {
            return 0.0;
        }
        let l = law(p, v.condition, v.coordinate);
        match v.coefficient {
            Coefficient::Level => 1.0 / (1.0 + x),
            Coefficient::LoadC1 => dl / l.load.value(dl),
            Coefficient::LoadC2 => dl * dl / l.load.value(dl),
            Coefficient::SpeedC1 => dv / l.speed.value(dv),
            Coefficient::SpeedC2 => dv * dv / l.speed.value(dv),
        }
    }
}

impl Problem for Joint<'_> {
    fn parameters(&self) -> usize {
        self.effect_len() + self.laws.len()
    }

    fn evaluate(&self, x: &[f64], normal: Option<&mut Normal>) -> f64 {
        let p = self.params(x);
        let Ok(model) = Model::new(p.clone()) else {
            return f64::INFINITY;
        };
        let k = self.effect_len();
        let n = self.parameters();
        let Some(normal) = normal else {
            let mut r = self.residuals(&[Some(model)]);
            let at_x = r.swap_remove(0);
            let cost = 0.5 * at_x.iter().flatten().map(|v| v * v).sum::<f64>();
            *self.last_costed.lock().expect("cache lock") = Some((x.to_vec(), at_x));
            return cost;
        };
        // The residuals at x itself, if the last costing was at x.
        let costed = self.last_costed.lock().expect("cache lock").take().and_then(|(at, r)| same_point(&at, x).then_some(r));
        // Models: the point, k effect steps, 3 point steps. A forward step that leaves the
        // admissible set (near a bound) is taken backward instead.
        let mut steps: Vec<f64> = (0..k).map(|j| 1e-4 * x[j].abs().max(1e-2)).collect();
        steps.extend([POINT_STEP; 3]);
        let stepped = |a: usize, h: f64| -> Option<Model> {
            if a < k {
                let mut xa = x.to_vec();
                xa[a] += h;
                let pa = self.params(&xa);
                // A step inside an extension's dead zone (candidates::dead_zoned) leaves the
                // set as it is: its column is exactly zero, as for no model, without
                // integrating the same model again.
                if pa == p {
                    return None;
                }
                Model::new(pa).ok()
            } else {
                let mut pq = p.clone();
                for c in Condition::BOTH {
                    let q = Coordinate::ALL[a - k];
                    let mut l = law(&pq, c, q).clone();
                    l.at_reference *= h.exp();
                    set_law(&mut pq, c, q, l);
                }
                Model::new(pq).ok()
            }
        };
        let mut models: Vec<Option<Model>> = vec![if costed.is_some() { None } else { Some(model) }];
        for (a, h) in steps.iter_mut().enumerate() {
            let m = stepped(a, *h).or_else(|| {
                *h = -*h;
                stepped(a, *h)
            });
            models.push(m);
        }
        let mut r = self.residuals(&models);
        if let Some(at_x) = costed {
            r[0] = at_x;
        }
        let cost = 0.5 * r[0].iter().flatten().map(|v| v * v).sum::<f64>();
        // Per run: u = [∂r/∂effect (k), ∂r/∂ln x1, ∂r/∂ln y1, ∂r/∂ln y2].
        let u_len = k + 3;
        let mut h = vec![0.0; u_len * u_len];
        let mut b = vec![0.0; u_len];
        let mut c = vec![0.0; u_len * n];
        let mut u = vec![0.0; u_len];
        for (i, member) in self.members.iter().enumerate() {
            h.iter_mut().for_each(|v| *v = 0.0);
            b.iter_mut().for_each(|v| *v = 0.0);
            // Per-sample path: the variables this run's rows can touch (the effect's and its
            // condition's laws), accumulated locally and scattered after the run.
            let touched: Vec<usize> = if member.constant {
                Vec::new()
            } else {
                (0..k).chain((0..self.laws.len()).filter(|&j| self.laws[j].condition == member.condition).map(|j| k + j)).collect()
            };
            let m = touched.len();
            let mut local_h = vec![0.0; m * m];
            let mut local_b = vec![0.0; m];
            let mut row = vec![0.0; m];
            let base = &r[0][i];
            for (s, &rs) in base.iter().enumerate() {
                for (a, ua) in u.iter_mut().enumerate() {
                    let stepped = &r[1 + a][i];
                    *ua = if stepped.len() == base.len() { (stepped[s] - rs) / steps[a] } else { 0.0 };
                }
                if !member.constant {
                    // The sample's own load and speed: chain this row and add it.
                    let at = s * RESIDUAL_STRIDE;
                    let (dl, dv) = self.axes.deviations(member.run.load_n[at], member.run.speed_mps[at]);
                    for (column, &g) in touched.iter().enumerate() {
                        row[column] = if g < k {
                            u[g]
                        } else {
                            let v = &self.laws[g - k];
                            u[k + slot(v.coordinate)] * self.chain(member.condition, dl, dv, v, x[g], &p)
                        };
                    }
                    // The upper triangle: the lower one is the same products (mirrored below).
                    for a in 0..m {
                        local_b[a] += row[a] * rs;
                        for bb in a..m {
                            local_h[a * m + bb] += row[a] * row[bb];
                        }
                    }
                    continue;
                }
                for a in 0..u_len {
                    b[a] += u[a] * rs;
                    for bb in a..u_len {
                        h[a * u_len + bb] += u[a] * u[bb];
                    }
                }
            }
            // x·y = y·x exactly, so each mirrored sum is the one the full square would
            // have accumulated, bit for bit.
            if !member.constant {
                mirror_upper(&mut local_h, m);
                for (a, &ga) in touched.iter().enumerate() {
                    normal.jtr[ga] += local_b[a];
                    for (bb, &gb) in touched.iter().enumerate() {
                        normal.jtj[ga * n + gb] += local_h[a * m + bb];
                    }
                }
                continue;
            }
            mirror_upper(&mut h, u_len);
            // Chain C (u_len × n): effect variables map to themselves, points to laws.
            c.iter_mut().for_each(|v| *v = 0.0);
            for j in 0..k {
                c[j * n + j] = 1.0;
            }
            for (j, v) in self.laws.iter().enumerate() {
                c[(k + slot(v.coordinate)) * n + k + j] = self.chain(member.condition, member.dl, member.dv, v, x[k + j], &p);
            }
            // JᵀJ += Cᵀ H C, Jᵀr += Cᵀ b.
            let mut hc = vec![0.0; u_len * n];
            for a in 0..u_len {
                for col in 0..n {
                    let mut s = 0.0;
                    for bb in 0..u_len {
                        s += h[a * u_len + bb] * c[bb * n + col];
                    }
                    hc[a * n + col] = s;
                }
            }
            for row in 0..n {
                let mut s = 0.0;
                for a in 0..u_len {
                    s += c[a * n + row] * b[a];
                }
                normal.jtr[row] += s;
                for col in 0..n {
                    let mut s = 0.0;
                    for a in 0..u_len {
                        s += c[a * n + row] * hc[a * n + col];
                    }
                    normal.jtj[row * n + col] += s;
                }
            }
        }
        cost
    }

    fn feasible(&self, x: &[f64]) -> bool {
        self.params(x).validate().is_ok()
    }

    /// A trial costs one prediction of the runs alone, 4 + (effect parameters) with the
    /// normal equations; evaluations do not depend on earlier ones.
    fn cost_first(&self) -> bool {
        true
    }

    /// The effect's variables bounded below by 0 (the law variables are free).
    fn nonnegative(&self) -> Vec<usize> {
        self.effect.nonnegative()
    }
}

/// Copies the upper triangle of the row-major `n` × `n` matrix `a` onto its lower one.
fn mirror_upper(a: &mut [f64], n: usize) {
    for i in 0..n {
        for j in 0..i {
            a[i * n + j] = a[j * n + i];
        }
    }
}

/// Whether `a` and `b` are the same point bit for bit.
fn same_point(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(u, v)| u.to_bits() == v.to_bits())
}

/// Fits `effect` together with every coefficient of `base`'s laws (of the rail conditions
/// present in `runs`) to the calibration `runs`; returns the fitted parameter set, or
/// `None` if the effect's start values added to `base` are not admissible.
pub fn fit(effect: &dyn EffectVariables, base: &Params, runs: &[&Run], iterations: usize) -> Option<Params> {
    fit_weighted(effect, base, runs, &HashMap::new(), iterations)
}

/// [`fit`] with every run's residuals weighted by its whitening gains
/// (`weights[run name]`; a run not in the map has weight 1): weighted least squares for
/// a measured slip, whose noise the curve's slope turns into force noise.
///
/// The fit never ends above `base` itself: where every start's fit costs more on `runs`
/// than `base` does, `base` is returned as it is — for a candidate the refitted laws
/// without the effect (or with the base's own value of it, where the base carries it), for
/// a pair started from the first effect's fit that fit, otherwise the laws alone. A fit
/// starts from the effect switched on and may not get back to "off" within its iterations:
/// the lag's lengths are log-scaled, so on a campaign with no lag it crawls towards 0 and
/// stopped at a few millimetres, its cost up to 2.4× the laws' alone, on 37 of the second
/// independent generator's 44 campaigns of profile D and 32 of its 44 of C. A fit of the
/// laws alone (no effect variables) starts at `base` and cannot end above it, so it is not
/// compared.
pub fn fit_weighted(
    effect: &dyn EffectVariables,
    base: &Params,
    runs: &[&Run],
    weights: &HashMap<String, RunWeights>,
    iterations: usize,
) -> Option<Params> {
    let problem = joint_problem(effect, base, runs, weights);
    let from = |start: &[f64], iterations: usize| {
        let mut x0 = start.to_vec();
        x0.resize(problem.parameters(), 0.0);
        let options = lm::Options {
            max_iterations: iterations,
            relative_tolerance: 1e-6,
            initial_lambda: 1e-3,
        };
        (problem.feasible(&x0) && problem.evaluate(&x0, None).is_finite()).then(|| lm::minimize(&problem, &x0, &options))
    };
    let (start, others, probed) = (effect.start(), effect.other_starts(), effect.probed_starts());
    let laws_alone = start.is_empty() && others.is_empty() && probed.is_empty();
    let best = best_of_starts(&start, &others, &probed, iterations, from)?;
    match (!laws_alone).then(|| calibration_cost(base, runs, weights)).flatten() {
        Some(without) if without < best.cost => Some(base.clone()),
        _ => Some(problem.params(&best.x)),
    }
}

/// The calibration cost ½·Σ (gain·r)² of `p` on `runs` (every [`RESIDUAL_STRIDE`]-th
/// sample, N²): the quantity [`fit_weighted`] minimises, so that fits of different
/// effects, or from different starts, compare on the same runs. `None` if `p` is not a
/// valid parameter set.
pub fn calibration_cost(p: &Params, runs: &[&Run], weights: &HashMap<String, RunWeights>) -> Option<f64> {
    let problem = joint_problem(&NoEffect, p, runs, weights);
    let x = vec![0.0; problem.parameters()];
    let cost = problem.evaluate(&x, None);
    (problem.feasible(&x) && cost.is_finite()).then_some(cost)
}

/// The joint problem of `effect` and `base`'s laws on `runs` (module documentation).
fn joint_problem<'a>(effect: &'a dyn EffectVariables, base: &'a Params, runs: &[&'a Run], weights: &'a HashMap<String, RunWeights>) -> Joint<'a> {
    let axes = Axes::of(base);
    let members: Vec<Member> = runs
        .iter()
        .filter_map(|run| {
            let (load, speed, wet) = run.nominal()?;
            let condition = Condition::of_wetness(wet)?;
            let (dl, dv) = axes.deviations(load, speed);
            let constant = (0..run.len()).step_by(RESIDUAL_STRIDE).all(|i| {
                let (a, b) = axes.deviations(run.load_n[i], run.speed_mps[i]);
                (a - dl).abs() <= CONSTANT_SPREAD && (b - dv).abs() <= CONSTANT_SPREAD
            });
            let gain = weights.get(&run.name).filter(|w| w.gain.len() == run.len()).map(|w| w.gain.as_slice());
            Some(Member { run, condition, dl, dv, constant, gain })
        })
        .collect();
    let mut laws = Vec::new();
    for condition in Condition::BOTH {
        if !members.iter().any(|m| m.condition == condition) {
            continue;
        }
        for coordinate in Coordinate::ALL {
            let l = law(base, condition, coordinate);
            let mut add = |coefficient| laws.push(LawVariable { condition, coordinate, coefficient });
            add(Coefficient::Level);
            if l.load.c1 != 0.0 || l.load.c2 != 0.0 {
                add(Coefficient::LoadC1);
            }
            if l.load.c2 != 0.0 {
                add(Coefficient::LoadC2);
            }
            if l.speed.c1 != 0.0 || l.speed.c2 != 0.0 {
                add(Coefficient::SpeedC1);
            }
            if l.speed.c2 != 0.0 {
                add(Coefficient::SpeedC2);
            }
        }
    }
    // Stateless where nothing carries a state: neither the effect nor the base (whose
    // stateless effects, e.g. a pair's first effect fitted alone, change no state).
    let stateless = base.dynamics.relaxation_length_m == 0.0 && !base.effects.has_state() && !effect.has_state();
    Joint {
        effect,
        axes,
        base,
        members,
        laws,
        stateless,
        last_costed: Mutex::new(None),
    }
}

/// The fit from `first` (`from(start, iterations)`), replaced by the fit from another
/// start where that ends strictly lower. The first start decides admissibility (`None`
/// if it has no fit). Where the first start's fit converged, another start is first
/// probed for [`PROBE_ITERATIONS`]: only if it is already below the first start's end is
/// it run in full (from its start again). So a start in a worse basin costs a few
/// iterations, not a whole fit. Where it did not converge (its iterations ran out, or its
/// steps' gains stayed poor), its end is no minimum to hold a probe against, and every
/// one of `others` is run in full: on a towed-rig campaign with a slip lag of 0.15 m (the
/// third independent generator's, seed 4) the force-lag start crawled for 25 iterations
/// and the damped slip-lag start, whose cost after 4 iterations was still 12× above that
/// crawl's end, reached 1/555 of it in 19, so the lag was named second to a rolling
/// resistance instead of alone.
///
/// The `probed` starts come last and are probed whatever the first start's fit did: a
/// full fit from each costs as much as the first's, and where the first runs out of its
/// iterations (thermal's drift, often, on campaigns without heating) each would add one,
/// for minima that their probes reach (thermal's fast-settling starts: in the four traced
/// campaigns where they won, their probes ended within 10⁻⁵ of their full fits' costs).
/// Each probe is held against the best fit so far, the other starts' included.
pub fn best_of_starts(
    first: &[f64],
    others: &[Vec<f64>],
    probed: &[Vec<f64>],
    iterations: usize,
    from: impl Fn(&[f64], usize) -> Option<lm::Outcome>,
) -> Option<lm::Outcome> {
    let mut best = from(first, iterations)?;
    let probing = best.converged;
    let tried = others.iter().map(|s| (s, probing)).chain(probed.iter().map(|s| (s, true)));
    for (start, probe_first) in tried {
        if probe_first && from(start, PROBE_ITERATIONS.min(iterations)).is_none_or(|probe| probe.cost >= best.cost) {
            continue;
        }
        if let Some(out) = from(start, iterations).filter(|o| o.cost < best.cost) {
            best = out;
        }
    }
    Some(best)
}

/// Iterations an alternative start of a joint fit ([`EffectVariables::other_starts`],
/// [`EffectVariables::probed_starts`]) is run before it is kept or dropped. Damped steps
/// from a far start are often rejected while λ settles: on a 1000 Hz campaign with a slip
/// lag, the slip-lag start's cost was 2.7× the force-lag fit's after 2 iterations (its
/// second step rejected) and 0.4× after 4.
pub const PROBE_ITERATIONS: usize = 4;

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-well cost, ½(k²(x² − 1)² + c²(x − 1)²): the well at x = −1 costs 2c², the
    /// one at x = 1 nothing. From x = 0.3 the first Gauss–Newton steps overshoot far past
    /// x = 1 and are rejected until λ has grown.
    fn two_wells() -> impl Problem {
        let (k, c) = (10.0, 1.0);
        lm::Dense {
            parameters: 1,
            residuals: 2,
            f: move |x: &[f64], r: &mut [f64], jac: Option<&mut [f64]>| {
                r[0] = k * (x[0] * x[0] - 1.0);
                r[1] = c * (x[0] - 1.0);
                if let Some(j) = jac {
                    j[0] = 2.0 * k * x[0];
                    j[1] = c;
                }
            },
            feasible: lm::anywhere,
        }
    }

    fn fit_from(problem: &impl Problem) -> impl Fn(&[f64], usize) -> Option<lm::Outcome> + '_ {
        |start, iterations| {
            let options = lm::Options { max_iterations: iterations, relative_tolerance: 1e-12, initial_lambda: 1e-3 };
            Some(lm::minimize(problem, start, &options))
        }
    }

    #[test]
    fn another_start_whose_first_steps_are_rejected_is_kept_when_it_ends_lower() {
        let problem = two_wells();
        let from = fit_from(&problem);
        // The premise: from 0.3, the first two iterations leave the cost where it was.
        let start_cost = problem.evaluate(&[0.3], None);
        assert_eq!(from(&[0.3], 2).unwrap().cost, start_cost);
        let best = best_of_starts(&[-1.5], &[vec![0.3]], &[], 50, &from).unwrap();
        assert!((best.x[0] - 1.0).abs() < 1e-6, "kept x = {}", best.x[0]);
    }

    /// Scripted fits: the first start (0) ends unconverged at cost 10; the other (1) costs
    /// 20 after a probe's iterations and 1 after a full fit.
    fn scripted(calls: &std::cell::RefCell<Vec<(f64, usize)>>, first_converged: bool) -> impl Fn(&[f64], usize) -> Option<lm::Outcome> + '_ {
        move |start, iterations| {
            calls.borrow_mut().push((start[0], iterations));
            let (cost, converged) = if start[0] == 0.0 {
                (10.0, first_converged)
            } else if iterations <= PROBE_ITERATIONS {
                (20.0, false)
            } else {
                (1.0, true)
            };
            Some(lm::Outcome { x: start.to_vec(), cost, iterations, converged })
        }
    }

    #[test]
    fn after_a_first_fit_that_did_not_converge_the_other_starts_run_in_full() {
        let calls = std::cell::RefCell::new(Vec::new());
        let best = best_of_starts(&[0.0], &[vec![1.0]], &[], 25, scripted(&calls, false)).unwrap();
        assert_eq!(best.cost, 1.0);
        assert_eq!(*calls.borrow(), vec![(0.0, 25), (1.0, 25)]);
        // Where the first converged, the other start is probed and, above it, dropped.
        let calls = std::cell::RefCell::new(Vec::new());
        let best = best_of_starts(&[0.0], &[vec![1.0]], &[], 25, scripted(&calls, true)).unwrap();
        assert_eq!(best.cost, 10.0);
        assert_eq!(*calls.borrow(), vec![(0.0, 25), (1.0, PROBE_ITERATIONS)]);
    }

    #[test]
    fn a_probed_start_is_probed_even_after_a_first_fit_that_did_not_converge() {
        // Its probe (20) above the first's end (10): dropped after the probe.
        let calls = std::cell::RefCell::new(Vec::new());
        let best = best_of_starts(&[0.0], &[], &[vec![1.0]], 25, scripted(&calls, false)).unwrap();
        assert_eq!(best.cost, 10.0);
        assert_eq!(*calls.borrow(), vec![(0.0, 25), (1.0, PROBE_ITERATIONS)]);
        // After an other start that ran in full to 1, a probed start is held against that,
        // not against the first's end: its probe (5) below 10 but above 1, dropped.
        let calls = std::cell::RefCell::new(Vec::new());
        let fits = |start: &[f64], iterations: usize| {
            calls.borrow_mut().push((start[0], iterations));
            let cost = match (start[0], iterations <= PROBE_ITERATIONS) {
                (0.0, _) => 10.0,
                (1.0, false) => 1.0,
                (2.0, true) => 5.0,
                (2.0, false) => 0.5,
                _ => 20.0,
            };
            Some(lm::Outcome { x: start.to_vec(), cost, iterations, converged: start[0] != 0.0 })
        };
        let best = best_of_starts(&[0.0], &[vec![1.0]], &[vec![2.0]], 25, fits).unwrap();
        assert_eq!(best.cost, 1.0);
        assert_eq!(*calls.borrow(), vec![(0.0, 25), (1.0, 25), (2.0, PROBE_ITERATIONS)]);
        // A probe below the best so far is run in full from its start.
        let probe_below = |start: &[f64], iterations: usize| {
            let cost = if start[0] == 0.0 { 10.0 } else if iterations <= PROBE_ITERATIONS { 5.0 } else { 2.0 };
            Some(lm::Outcome { x: start.to_vec(), cost, iterations, converged: start[0] != 0.0 })
        };
        let best = best_of_starts(&[0.0], &[], &[vec![1.0]], 25, probe_below).unwrap();
        assert_eq!((best.cost, best.iterations), (2.0, 25));
    }

    #[test]
    fn another_start_that_ends_higher_leaves_the_first() {
        let problem = two_wells();
        let from = fit_from(&problem);
        let best = best_of_starts(&[1.5], &[vec![-1.5]], &[], 50, &from).unwrap();
        assert!((best.x[0] - 1.0).abs() < 1e-6, "kept x = {}", best.x[0]);
        assert!(best_of_starts(&[1.5], &[vec![-1.5]], &[], 50, |_, _| None).is_none());
    }
}
