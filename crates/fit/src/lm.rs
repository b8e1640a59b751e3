//! A small Levenberg–Marquardt least-squares solver in normal-equation form.
//!
//! A [`Problem`] returns the cost ½·Σ wᵢ·rᵢ² and, when asked, accumulates the normal
//! equations JᵀWJ and JᵀWr, so that problems with hundreds of thousands of residuals need
//! not store their Jacobian. Each iteration solves
//! `(JᵀWJ + λ·diag(JᵀWJ))·δ = −JᵀWr` (Marquardt's scaling, so the units of the
//! parameters do not matter) by Cholesky factorisation; a step that lowers the cost is
//! accepted, otherwise λ grows tenfold. After an accepted step λ follows its gain ratio
//! (the actual decrease over the Gauss–Newton model's prediction; the thresholds 0.25 and
//! 0.75 of Fletcher's 1971 rule): a tenth where the model held (≥ 0.75), twice where it
//! overstated the decrease (< 0.25), unchanged between. With λ shrunk after every accepted
//! step, a large-residual fit (a model far from its data, whose residuals' curvature the
//! Gauss–Newton model leaves out) kept λ at its floor while its steps overshot along one
//! direction, each accepted, each removing a small share of what was left. The fit ends
//! when an accepted step, one after which the model held at least fairly (gain ≥ 0.25),
//! lowers the cost by less than the relative tolerance, or when λ passes 10¹⁴ after a
//! rejected step (no step lowers the cost any more; converged only if the last accepted
//! step's gain was not poor). A step into an infeasible
//! region ([`Problem::feasible`]) or to a non-finite cost counts as a failed step.
//! A problem whose cost alone is cheaper than its normal equations can say so
//! ([`Problem::cost_first`]): its trial points are then costed alone, and the normal
//! equations formed only at accepted points that the next iteration needs. Variables a
//! problem bounds below by 0 ([`Problem::nonnegative`]) take steps that keep them there
//! (active sets on the step's quadratic model).

/// Normal equations of a least-squares problem at one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Normal {
    /// Number of parameters n.
    pub n: usize,
    /// JᵀWJ, row-major n × n.
    pub jtj: Vec<f64>,
    /// JᵀWr, length n.
    pub jtr: Vec<f64>,
}

impl Normal {
    /// Zero normal equations for `n` parameters.
    pub fn zeros(n: usize) -> Normal {
        Normal {
            n,
            jtj: vec![0.0; n * n],
            jtr: vec![0.0; n],
        }
    }

    /// Sets everything to zero.
    pub fn clear(&mut self) {
        self.jtj.iter_mut().for_each(|v| *v = 0.0);
        self.jtr.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Adds one residual `r` with gradient row `j` (∂r/∂x) and weight `w`.
    #[inline]
    pub fn add(&mut self, j: &[f64], r: f64, w: f64) {
        let n = self.n;
        for a in 0..n {
            let wa = w * j[a];
            if wa == 0.0 {
                continue;
            }
            self.jtr[a] += wa * r;
            let row = &mut self.jtj[a * n..(a + 1) * n];
            for b in 0..n {
                row[b] += wa * j[b];
            }
        }
    }
}

/// A least-squares problem.
pub trait Problem {
    /// Number of parameters.
    fn parameters(&self) -> usize;

    /// The cost ½·Σ wᵢ·rᵢ² at `x`; if `normal` is given (cleared by the caller), adds
    /// JᵀWJ and JᵀWr at `x` to it.
    fn evaluate(&self, x: &[f64], normal: Option<&mut Normal>) -> f64;

    /// Whether `x` is an admissible point (default: always).
    fn feasible(&self, _x: &[f64]) -> bool {
        true
    }

    /// Whether [`minimize`] may cost a trial point alone (`normal` = `None`) and form the
    /// normal equations only once the step is accepted: for problems whose cost alone
    /// is cheaper and equal bit for bit to the cost with the normal equations, and whose
    /// evaluations do not depend on earlier ones (no warm starts), so that the
    /// iterates are the same either way (default: false).
    fn cost_first(&self) -> bool {
        false
    }

    /// The variables bounded below by 0 (indices below [`Problem::parameters`]; default
    /// none). [`minimize`]'s steps keep them at or above 0: a variable whose step would take
    /// it below is held at 0 while the others are solved again, and let go where the step's
    /// model says the cost falls as it rises. (A variable whose cost is even in it, such as
    /// a magnitude |x|, otherwise oscillates about 0 where its optimum lies there, every
    /// step across 0 mispredicted by the linearisation.)
    fn nonnegative(&self) -> Vec<usize> {
        Vec::new()
    }
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Largest number of iterations (accepted or rejected steps).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub relative_tolerance: f64,
    /// Initial damping λ.
    pub initial_lambda: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 200,
            relative_tolerance: 1e-10,
            initial_lambda: 1e-3,
        }
    }
}

/// Result of [`minimize`].
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The best point found.
    pub x: Vec<f64>,
    /// Its cost ½·Σ wᵢ·rᵢ².
    pub cost: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether the fit ended at a minimum: the relative tolerance met, a zero cost or
    /// gradient, or no step lowering the cost any more (λ past 10¹⁴) after a last accepted
    /// step whose gain was not poor; false when the iterations ran out or the steps' gains
    /// stayed poor (derivatives that do not describe the cost).
    pub converged: bool,
}

/// Solves the symmetric positive definite system `a·x = b` (row-major n × n) by
/// Cholesky factorisation; `None` if `a` is not positive definite.
pub fn solve_spd(a: &[f64], b: &[f64]) -> Option<Vec<f64>> {
    let n = b.len();
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let mut sum = a[i * n + j];
            for k in 0..j {
                sum -= l[i * n + k] * l[j * n + k];
            }
            if i == j {
                if sum.is_nan() || sum <= 0.0 || sum.is_infinite() {
                    return None;
                }
                l[i * n + i] = sum.sqrt();
            } else {
                l[i * n + j] = sum / l[j * n + j];
            }
        }
    }
    let mut y = vec![0.0; n];
    for i in 0..n {
        let mut sum = b[i];
        for k in 0..i {
            sum -= l[i * n + k] * y[k];
        }
        y[i] = sum / l[i * n + i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let mut sum = y[i];
        for k in i + 1..n {
            sum -= l[k * n + i] * x[k];
        }
        x[i] = sum / l[i * n + i];
    }
    Some(x)
}

/// The step `a·δ = b` from `x` with the `nonnegative` variables kept at or above 0: the
/// minimum of the step's quadratic model ½·δᵀ·a·δ − bᵀ·δ over x + δ ≥ 0 in those variables,
/// by active sets. A variable whose step would take it below 0 is held at its bound (δ =
/// −x, so at 0; the one going furthest below first) and the others solved again; a held
/// variable whose model gradient (a·δ − b) is negative (the cost falls as it rises) is let
/// go again. Without such variables, [`solve_spd`]'s step as it is. `None` if a system is
/// not positive definite.
fn bounded_step(a: &[f64], b: &[f64], x: &[f64], nonnegative: &[usize]) -> Option<Vec<f64>> {
    let n = b.len();
    let mut held: Vec<Option<f64>> = vec![None; n];
    let mut step = solve_spd(a, b)?;
    // Each pass holds or lets go one variable; a few passes per bounded variable end any
    // real case (the last step, clipped at the bounds, if not).
    for _ in 0..4 * nonnegative.len() + 4 {
        let gradient = |i: usize| (0..n).map(|j| a[i * n + j] * step[j]).sum::<f64>() - b[i];
        let let_go = nonnegative
            .iter()
            .copied()
            .filter(|&i| held[i].is_some())
            .map(|i| (i, gradient(i)))
            .filter(|&(_, g)| g < 0.0)
            .min_by(|p, q| p.1.total_cmp(&q.1));
        let below = nonnegative
            .iter()
            .copied()
            .filter(|&i| held[i].is_none() && x[i] + step[i] < 0.0)
            .min_by(|&i, &j| (x[i] + step[i]).total_cmp(&(x[j] + step[j])));
        match (let_go, below) {
            (Some((i, _)), _) => held[i] = None,
            (None, Some(i)) => held[i] = Some(-x[i]),
            (None, None) => return Some(step),
        }
        step = solve_held(a, b, &held)?;
    }
    for &i in nonnegative {
        if x[i] + step[i] < 0.0 {
            step[i] = -x[i];
        }
    }
    Some(step)
}

/// `a·δ = b` with the variables `held` at their given δ: their rows and columns of `a`
/// replaced by the identity's and the others' right-hand sides less their part.
fn solve_held(a: &[f64], b: &[f64], held: &[Option<f64>]) -> Option<Vec<f64>> {
    if held.iter().all(Option::is_none) {
        return solve_spd(a, b);
    }
    let n = b.len();
    let (mut a_held, mut b_held) = (a.to_vec(), b.to_vec());
    for (i, d) in held.iter().enumerate() {
        let Some(d) = *d else { continue };
        for j in 0..n {
            if held[j].is_none() {
                b_held[j] -= a[j * n + i] * d;
            }
            a_held[i * n + j] = 0.0;
            a_held[j * n + i] = 0.0;
        }
        a_held[i * n + i] = 1.0;
        b_held[i] = d;
    }
    solve_spd(&a_held, &b_held)
}

/// Minimises `problem` from `x0` (which must be feasible with a finite cost).
pub fn minimize(problem: &dyn Problem, x0: &[f64], options: &Options) -> Outcome {
    let n = problem.parameters();
    let cost_first = problem.cost_first();
    let nonnegative = problem.nonnegative();
    assert!(nonnegative.iter().all(|&i| i < n), "Problem::nonnegative names a variable beyond the {n} parameters: {nonnegative:?}");
    let mut x = x0.to_vec();
    let mut normal = Normal::zeros(n);
    let mut cost = problem.evaluate(&x, Some(&mut normal));
    // Whether `normal` holds the normal equations at `x` (with `cost_first`, they are
    // formed when an iteration first needs them).
    let mut normal_at_x = true;
    let mut trial_normal = Normal::zeros(n);
    let mut lambda = options.initial_lambda;
    let mut converged = false;
    let mut iterations = 0;
    // The gain ratio of the last accepted step (+∞ before any).
    let mut last_gain = f64::INFINITY;
    while iterations < options.max_iterations {
        iterations += 1;
        if cost == 0.0 {
            converged = true;
            break;
        }
        if !normal_at_x {
            normal.clear();
            problem.evaluate(&x, Some(&mut normal));
            normal_at_x = true;
        }
        if normal.jtr.iter().all(|&g| g == 0.0) {
            converged = true;
            break;
        }
        let mut a = normal.jtj.clone();
        for i in 0..n {
            let d = normal.jtj[i * n + i];
            a[i * n + i] = d + lambda * if d > 0.0 { d } else { 1e-12 };
        }
        let minus_g: Vec<f64> = normal.jtr.iter().map(|g| -g).collect();
        let Some(step) = bounded_step(&a, &minus_g, &x, &nonnegative) else {
            lambda *= 10.0;
            continue;
        };
        let predicted = predicted_decrease(&normal, &step);
        let trial: Vec<f64> = x.iter().zip(&step).map(|(a, b)| a + b).collect();
        let trial_cost = if !problem.feasible(&trial) {
            f64::INFINITY
        } else if cost_first {
            problem.evaluate(&trial, None)
        } else {
            trial_normal.clear();
            problem.evaluate(&trial, Some(&mut trial_normal))
        };
        if trial_cost.is_finite() && trial_cost < cost {
            let decrease = (cost - trial_cost) / cost;
            // A prediction that is no decrease says nothing of the model (an active set's
            // step can, in principle, give one): counted as a model that held.
            let gain = if predicted > 0.0 { (cost - trial_cost) / predicted } else { f64::INFINITY };
            x = trial;
            cost = trial_cost;
            if cost_first {
                normal_at_x = false;
            } else {
                std::mem::swap(&mut normal, &mut trial_normal);
            }
            lambda = damping_after(lambda, gain);
            last_gain = gain;
            // After a step whose gain was poor the decrease is small because the model
            // overstated it (and λ has grown), not because the cost is at its minimum.
            if decrease < options.relative_tolerance && !poor(gain) {
                converged = true;
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e14 {
                // No step lowers the cost any more: a (local) minimum to working precision,
                // if the model held at the last accepted step; after a poor one (λ may
                // have grown there) the derivatives do not describe the cost.
                converged = !poor(last_gain);
                break;
            }
        }
    }
    Outcome {
        x,
        cost,
        iterations,
        converged,
    }
}

/// The decrease of the cost that the Gauss–Newton model at `normal`'s point predicts for
/// `step` (every variable's, a held one's included): −(gᵀδ + ½·δᵀ(JᵀWJ)δ), g = JᵀWr, with
/// the undamped JᵀWJ — the model of the cost itself, not of the damped system the step
/// solved.
fn predicted_decrease(normal: &Normal, step: &[f64]) -> f64 {
    let n = normal.n;
    let mut linear = 0.0;
    let mut quadratic = 0.0;
    for i in 0..n {
        linear += normal.jtr[i] * step[i];
        let row = &normal.jtj[i * n..(i + 1) * n];
        quadratic += step[i] * row.iter().zip(step).map(|(a, d)| a * d).sum::<f64>();
    }
    -(linear + 0.5 * quadratic)
}

/// Gain ratio at or above which the model held ([`damping_after`]).
const GOOD_GAIN: f64 = 0.75;
/// Gain ratio below which the model overstated the decrease ([`damping_after`]; such a
/// step does not end the fit by the relative tolerance).
const POOR_GAIN: f64 = 0.25;

/// Whether an accepted step's gain ratio says the model overstated the decrease (below
/// [`POOR_GAIN`]; NaN is not).
fn poor(gain: f64) -> bool {
    gain < POOR_GAIN
}

/// λ after an accepted step whose actual decrease was `gain` times the predicted one: a
/// tenth of it (at least 10⁻¹²) where the model held (a gain of at least [`GOOD_GAIN`], +∞
/// or NaN), twice it where the model overstated the decrease (below [`POOR_GAIN`]),
/// unchanged between.
fn damping_after(lambda: f64, gain: f64) -> f64 {
    if gain >= GOOD_GAIN || gain.is_nan() {
        (lambda * 0.1).max(1e-12)
    } else if poor(gain) {
        lambda * 2.0
    } else {
        lambda
    }
}

/// A problem given by a closure that fills the residuals and their Jacobian rows, for
/// small problems (up to a few thousand residuals).
pub struct Dense<F>
where
    F: Fn(&[f64], &mut [f64], Option<&mut [f64]>),
{
    /// Number of parameters.
    pub parameters: usize,
    /// Number of residuals.
    pub residuals: usize,
    /// `f(x, r, jac)`: writes the residuals into `r` and, if `jac` is given, the
    /// Jacobian row-major (residuals × parameters) into it.
    pub f: F,
    /// Admissible points.
    pub feasible: fn(&[f64]) -> bool,
}

impl<F> Problem for Dense<F>
where
    F: Fn(&[f64], &mut [f64], Option<&mut [f64]>),
{
    fn parameters(&self) -> usize {
        self.parameters
    }

    fn evaluate(&self, x: &[f64], normal: Option<&mut Normal>) -> f64 {
        let mut r = vec![0.0; self.residuals];
        match normal {
            None => (self.f)(x, &mut r, None),
            Some(normal) => {
                let mut jac = vec![0.0; self.residuals * self.parameters];
                (self.f)(x, &mut r, Some(&mut jac));
                for (i, ri) in r.iter().enumerate() {
                    normal.add(
                        &jac[i * self.parameters..(i + 1) * self.parameters],
                        *ri,
                        1.0,
                    );
                }
            }
        }
        0.5 * r.iter().map(|v| v * v).sum::<f64>()
    }

    fn feasible(&self, x: &[f64]) -> bool {
        (self.feasible)(x)
    }
}

/// Accepts every point.
pub fn anywhere(_x: &[f64]) -> bool {
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves() {
        let a = [4.0, 2.0, 2.0, 3.0];
        let x = solve_spd(&a, &[2.0, 1.0]).unwrap();
        assert!((4.0 * x[0] + 2.0 * x[1] - 2.0).abs() < 1e-12);
        assert!((2.0 * x[0] + 3.0 * x[1] - 1.0).abs() < 1e-12);
        assert!(solve_spd(&[1.0, 2.0, 2.0, 1.0], &[1.0, 1.0]).is_none());
    }

    #[test]
    fn rosenbrock() {
        // r = (10·(y − x²), 1 − x): minimum 0 at (1, 1).
        let p = Dense {
            parameters: 2,
            residuals: 2,
            f: |x: &[f64], r: &mut [f64], j: Option<&mut [f64]>| {
                r[0] = 10.0 * (x[1] - x[0] * x[0]);
                r[1] = 1.0 - x[0];
                if let Some(j) = j {
                    j.copy_from_slice(&[-20.0 * x[0], 10.0, -1.0, 0.0]);
                }
            },
            feasible: anywhere,
        };
        let out = minimize(&p, &[-1.2, 1.0], &Options::default());
        assert!(out.converged);
        assert!(
            (out.x[0] - 1.0).abs() < 1e-6 && (out.x[1] - 1.0).abs() < 1e-6,
            "{out:?}"
        );
    }

    #[test]
    fn a_large_residual_fit_whose_steps_overshoot_converges_in_few_iterations() {
        // r = (x, x²/2 + 0.9): minimum ½·0.81 at x = 0, where the second residual's
        // curvature (1 × 0.9) makes the cost's curvature 1.9 against JᵀJ's 1, so every
        // Gauss–Newton step overshoots by 0.9 of the error: each is accepted and leaves
        // 0.81 of the excess cost. With λ shrunk after every accepted step that took 90
        // iterations to the tolerance; λ grown by the gain ratio damps the overshoot (33).
        let p = Dense {
            parameters: 1,
            residuals: 2,
            f: |x: &[f64], r: &mut [f64], j: Option<&mut [f64]>| {
                r[0] = x[0];
                r[1] = 0.5 * x[0] * x[0] + 0.9;
                if let Some(j) = j {
                    j.copy_from_slice(&[1.0, x[0]]);
                }
            },
            feasible: anywhere,
        };
        let out = minimize(&p, &[1.0], &Options::default());
        assert!(out.converged && out.x[0].abs() < 1e-4, "{out:?}");
        assert!(out.iterations <= 45, "{out:?}");
    }

    #[test]
    fn wrong_derivatives_do_not_end_in_a_converged_fit_away_from_the_minimum() {
        // r = x (minimum 0 at 0), its Jacobian reported rotated by 80°: every step is a weak
        // descent that the model overstates (gain < 0.25), so λ doubles and the decreases
        // fall; those small decreases must not be taken for convergence.
        let (c, s) = (80f64.to_radians().cos(), 80f64.to_radians().sin());
        let p = Dense {
            parameters: 2,
            residuals: 2,
            f: move |x: &[f64], r: &mut [f64], j: Option<&mut [f64]>| {
                r.copy_from_slice(x);
                if let Some(j) = j {
                    j.copy_from_slice(&[c, -s, s, c]);
                }
            },
            feasible: anywhere,
        };
        // (Within 40 iterations λ stays far from where the decreases drown in rounding;
        // without the guard on the tolerance the fit ended, "converged", at iteration 21.)
        let options = Options { max_iterations: 40, relative_tolerance: 1e-6, initial_lambda: 1e-3 };
        let out = minimize(&p, &[1.0, 2.0], &options);
        assert!(!out.converged && out.iterations == 40, "{out:?}");
    }

    #[test]
    fn a_linear_problems_prediction_is_its_decrease() {
        // r = A·x − y: the Gauss–Newton model is the cost itself, for any step.
        let a = [[1.0, 2.0], [3.0, -1.0], [0.5, 4.0]];
        let y = [1.0, -2.0, 0.5];
        let cost = |x: &[f64]| -> f64 { (0..3).map(|i| (a[i][0] * x[0] + a[i][1] * x[1] - y[i]).powi(2)).sum::<f64>() * 0.5 };
        let x = [0.3, -0.7];
        let mut normal = Normal::zeros(2);
        for i in 0..3 {
            normal.add(&a[i], a[i][0] * x[0] + a[i][1] * x[1] - y[i], 1.0);
        }
        for step in [[0.1, 0.2], [-1.0, 0.5], [2.0, -3.0]] {
            let moved = [x[0] + step[0], x[1] + step[1]];
            let actual = cost(&x) - cost(&moved);
            assert!((predicted_decrease(&normal, &step) - actual).abs() < 1e-12 * cost(&x).max(1.0), "{step:?}");
        }
    }

    #[test]
    fn the_damping_follows_the_gain_ratio() {
        assert_eq!(damping_after(1e-3, 0.75), 1e-3 * 0.1);
        assert_eq!(damping_after(1e-3, 0.25), 1e-3);
        assert_eq!(damping_after(1e-3, 0.9), 1e-3 * 0.1);
        assert_eq!(damping_after(1e-3, f64::INFINITY), 1e-3 * 0.1);
        assert_eq!(damping_after(1e-3, f64::NAN), 1e-3 * 0.1);
        assert_eq!(damping_after(1e-12, 1.0), 1e-12);
        assert_eq!(damping_after(1e-3, 0.5), 1e-3);
        assert_eq!(damping_after(1e-3, 0.1), 2e-3);
    }

    /// A problem that counts the normal equations formed, costing trials alone or not.
    struct Counted<P: Problem> {
        inner: P,
        cost_first: bool,
        normals: std::cell::Cell<usize>,
    }

    impl<P: Problem> Problem for Counted<P> {
        fn parameters(&self) -> usize {
            self.inner.parameters()
        }
        fn evaluate(&self, x: &[f64], normal: Option<&mut Normal>) -> f64 {
            if normal.is_some() {
                self.normals.set(self.normals.get() + 1);
            }
            self.inner.evaluate(x, normal)
        }
        fn feasible(&self, x: &[f64]) -> bool {
            self.inner.feasible(x)
        }
        fn cost_first(&self) -> bool {
            self.cost_first
        }
    }

    #[test]
    fn costing_trials_first_takes_the_same_steps_with_fewer_normal_equations() {
        // Rosenbrock from its usual start rejects steps on the way (λ grows), and the
        // normal equations at the last point are not needed.
        let rosenbrock = || Dense {
            parameters: 2,
            residuals: 2,
            f: |x: &[f64], r: &mut [f64], j: Option<&mut [f64]>| {
                r[0] = 10.0 * (x[1] - x[0] * x[0]);
                r[1] = 1.0 - x[0];
                if let Some(j) = j {
                    j.copy_from_slice(&[-20.0 * x[0], 10.0, -1.0, 0.0]);
                }
            },
            feasible: |x: &[f64]| x[0] > -1.5,
        };
        let run = |cost_first| {
            let p = Counted { inner: rosenbrock(), cost_first, normals: std::cell::Cell::new(0) };
            let out = minimize(&p, &[-1.2, 1.0], &Options { max_iterations: 60, ..Options::default() });
            (out, p.normals.get())
        };
        let ((eager, eager_normals), (lazy, lazy_normals)) = (run(false), run(true));
        assert_eq!(lazy.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), eager.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        assert_eq!(lazy.cost.to_bits(), eager.cost.to_bits());
        assert_eq!((lazy.iterations, lazy.converged), (eager.iterations, eager.converged));
        assert!(lazy_normals < eager_normals, "{lazy_normals} normal equations costing first, {eager_normals} without");
    }

    /// A problem with the variables `bounded` bounded below by 0.
    struct Bounded<P: Problem> {
        inner: P,
        bounded: Vec<usize>,
    }

    impl<P: Problem> Problem for Bounded<P> {
        fn parameters(&self) -> usize {
            self.inner.parameters()
        }
        fn evaluate(&self, x: &[f64], normal: Option<&mut Normal>) -> f64 {
            self.inner.evaluate(x, normal)
        }
        fn nonnegative(&self) -> Vec<usize> {
            self.bounded.clone()
        }
    }

    /// A magnitude |x0| whose optimum is at 0 (the cost falls towards negative x0, where
    /// |x0| cannot follow), coupled to x1: residuals |x0| + 0.5 and x1 − 2 + 0.3·|x0|.
    fn magnitude_at_zero() -> impl Problem {
        Dense {
            parameters: 2,
            residuals: 2,
            f: |x: &[f64], r: &mut [f64], j: Option<&mut [f64]>| {
                let sign = if x[0] < 0.0 { -1.0 } else { 1.0 };
                r[0] = x[0].abs() + 0.5;
                r[1] = x[1] - 2.0 + 0.3 * x[0].abs();
                if let Some(j) = j {
                    j.copy_from_slice(&[sign, 0.0, 0.3 * sign, 1.0]);
                }
            },
            feasible: anywhere,
        }
    }

    #[test]
    fn a_bounded_variable_stops_at_zero_and_the_others_converge() {
        // The joint fits' settings.
        let options = Options { max_iterations: 25, relative_tolerance: 1e-6, initial_lambda: 1e-3 };
        let bounded = Bounded { inner: magnitude_at_zero(), bounded: vec![0] };
        for start in [[0.8, 0.0], [0.0, 5.0]] {
            let out = minimize(&bounded, &start, &options);
            assert!(out.converged, "from {start:?}: {out:?}");
            assert_eq!(out.x[0], 0.0, "from {start:?}: {out:?}");
            assert!((out.x[1] - 2.0).abs() < 1e-6, "from {start:?}: {out:?}");
            assert!(out.iterations <= 6, "from {start:?}: {out:?}");
        }
        // Unbounded, the steps across 0 are mispredicted (the premise of the bound): the
        // magnitude is left oscillating about 0 rather than at it.
        let free = minimize(&magnitude_at_zero(), &[0.8, 0.0], &options);
        assert!(free.x[0] != 0.0 && free.iterations > 6, "{free:?}");
    }

    #[test]
    fn bounded_steps_keep_the_bounded_variables_at_or_above_zero() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let b = [1.0, -2.0, 0.5];
        let plain = solve_spd(&a, &b).unwrap();
        let close = |u: &[f64], v: &[f64]| u.iter().zip(v).all(|(p, q)| (p - q).abs() <= 1e-15 * (1.0 + q.abs()));
        // x1 at 0 with its step pointing below: held there, the others solved without it.
        let held = bounded_step(&a, &b, &[0.0; 3], &[1]).unwrap();
        let without = solve_spd(&[4.0, 0.5, 0.5, 2.0], &[1.0, 0.5]).unwrap();
        assert_eq!(held[1], 0.0);
        assert!(close(&held, &[without[0], 0.0, without[1]]), "{held:?}");
        // x1 above 0 by less than its step down: it stops at 0 and the others are solved
        // with it there.
        assert!(plain[1] < -0.1);
        let stopped = bounded_step(&a, &b, &[0.0, 0.1, 0.0], &[1]).unwrap();
        let rest = solve_spd(&[4.0, 0.5, 0.5, 2.0], &[1.0 + 0.1, 0.5 + 0.2 * 0.1]).unwrap();
        assert_eq!(stopped[1], -0.1);
        assert!(close(&stopped, &[rest[0], -0.1, rest[1]]), "{stopped:?}");
        // Two coupled bounded variables at 0, both pointing below unconstrained: holding
        // the one going furthest below lets the other rise (the model's minimum over the
        // bounds is [0, 0.5, 1]; holding both at once gave [0, 0, 1]).
        let a = [1.0, -0.9, 0.0, -0.9, 1.0, 0.0, 0.0, 0.0, 1.0];
        let b = [-1.0, 0.5, 1.0];
        let free = solve_spd(&a, &b).unwrap();
        assert!(free[0] < 0.0 && free[1] < 0.0, "{free:?}");
        let both = bounded_step(&a, &b, &[0.0; 3], &[0, 1]).unwrap();
        assert!(close(&both, &[0.0, 0.5, 1.0]), "{both:?}");
        // An unbounded variable is never held.
        assert!(bounded_step(&a, &b, &[0.0; 3], &[]).unwrap()[0] < 0.0);
    }

    #[test]
    fn exponential_fit() {
        // Noise-free y = 2·exp(−0.7·t): recovered exactly.
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.25).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (-0.7 * t).exp()).collect();
        let p = Dense {
            parameters: 2,
            residuals: t.len(),
            f: |x: &[f64], r: &mut [f64], j: Option<&mut [f64]>| {
                let mut jac = j;
                for i in 0..t.len() {
                    let e = (-x[1] * t[i]).exp();
                    r[i] = x[0] * e - y[i];
                    if let Some(j) = jac.as_deref_mut() {
                        j[2 * i] = e;
                        j[2 * i + 1] = -x[0] * t[i] * e;
                    }
                }
            },
            feasible: anywhere,
        };
        let out = minimize(&p, &[1.0, 0.1], &Options::default());
        assert!(
            (out.x[0] - 2.0).abs() < 1e-8 && (out.x[1] - 0.7).abs() < 1e-8,
            "{out:?}"
        );
    }
}
