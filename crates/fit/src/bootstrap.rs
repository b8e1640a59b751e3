//! Uncertainty of the fit by a three-level bootstrap that follows the data's structure:
//! whole runs within scenarios, scenario-level residuals of the load/speed laws, and a
//! campaign-level model-form term ([`crate::form`]).
//!
//! The samples of one run are not independent: they share the run's noise realisation,
//! ramp and free-rolling segment (slip offset and noise estimate). Resampling single
//! samples would treat ~30 000 correlated samples per scenario as independent and give
//! intervals far too narrow. The fit itself has two levels: step 1 turns a scenario's
//! runs into one defining-point triple, step 2 fits the laws to those triples at the
//! scenarios' fixed loads and speeds (the test matrix is a fixed design). A replicate
//! therefore
//!
//! 1. draws, within each scenario, as many runs as it has, with replacement (the run is
//!    the unit that is replicated on the rig), and repeats step 1 on them; and
//! 2. multiplies each scenario's step-1 value of x1, y1, y2 by `1 + r`, `r` drawn with
//!    replacement from the nominal fit's centred relative residuals of that law (one
//!    law = one condition and coordinate), widened by `√(n/(n − p))` for the `p`
//!    coefficients fitted to `n` scenarios (the fixed-design residual bootstrap); and
//! 3. adds to every scenario's points the shift of a smooth model-form deviation of the
//!    curve drawn once for the campaign ([`crate::form`]).
//!
//! Level 2 carries what is shared by all runs of a scenario and so invisible to level 1:
//! the scenario's slip offset estimate, its ramp shapes, the extraction's error at that
//! load and speed. The laws are then fitted to the adjusted values with the whole step 2
//! (form choice by cross-validation included), so the spread also carries the
//! uncertainty of the chosen forms. The residuals also hold the within-scenario scatter
//! that level 1 already resamples; on the rig that is 10–20 % of their variance, so the
//! intervals err on the wide side by a few per cent.
//!
//! With `n` runs per scenario (3 on the rig) level 1 alone would give the spread with
//! divisor `n` instead of `n − 1`; the residual level dominates the spread on the rig,
//! so no further correction is applied.
//!
//! What no resampling can show is an error common to every scenario of a campaign, such
//! as a model-form deviation of the real curve from QUALITYRAIL's parabola-and-line
//! shape. Level 3 ([`crate::form`]) carries what the data reveal of it: the curve
//! residual common to different scenarios sizes a random smooth deviation (drawn once
//! per replicate for the whole campaign), whose effect on every scenario's points is
//! added to them. On data whose curve is a QUALITYRAIL curve the term is near zero.
//!
//! Replicates are fitted in parallel (rayon); each replicate's random stream depends only
//! on the seed and its index, so the result does not depend on the number of threads.

use qualityrail_campaign::scenario;
use qualityrail_campaign::Campaign;
use qualityrail_model::params::COEFFICIENTS;
use qualityrail_model::Params;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use std::collections::HashMap;

use crate::data::Condition;
use crate::form::{form_term, FormTerm, HALF_WAVES};
use crate::params::Coordinate;
use crate::pipeline::{fit_campaign_adjusted, Fit, FitError, FitOptions};
use crate::surface::law_value;

/// A bootstrap of a fit: the replicates' parameter sets, in replicate order.
#[derive(Clone, Debug)]
pub struct Bootstrap {
    /// The fitted parameter set of every replicate that could be fitted, with its index.
    pub replicates: Vec<(usize, Params)>,
    /// The replicates that could not be fitted: index and reason.
    pub failed: Vec<(usize, String)>,
    /// Smallest number of runs in a resampled scenario (1).
    pub runs_per_scenario: usize,
    /// Level 3, the model-form term ([`FormTerm::zero`] when left out).
    pub form: FormTerm,
}

/// Which levels a bootstrap resamples beyond level 1 (whole runs, always).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Levels {
    /// Level 2: the scenario-level residuals of the laws.
    pub scenario_residuals: bool,
    /// Level 3: the campaign-level model-form term ([`crate::form`]).
    pub form: bool,
}

impl Default for Levels {
    /// All three levels.
    fn default() -> Self {
        Levels { scenario_residuals: true, form: true }
    }
}

/// The random stream of replicate `index` for `seed` (independent of the thread count).
fn replicate_rng(seed: u64, index: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64 + 1);
    rng
}

/// A run-level resample of `campaign`: every scenario keeps its number of runs, drawn
/// from its own runs with replacement. A run drawn more than once is renamed
/// `<name>~<k>` for its k-th extra copy (k ≥ 1), so the runs stay distinct by name.
pub fn resample_runs(campaign: &Campaign, seed: u64, index: usize) -> Campaign {
    let mut rng = replicate_rng(seed, index);
    let mut runs = Vec::with_capacity(campaign.runs.len());
    for group in scenario::group(campaign) {
        let n = group.runs.len();
        let mut copies = vec![0usize; n];
        for _ in 0..n {
            let k = rng.random_range(0..n);
            let mut run = campaign.runs[group.runs[k]].clone();
            if copies[k] > 0 {
                run.name = format!("{}~{}", run.name, copies[k]);
            }
            copies[k] += 1;
            runs.push(run);
        }
    }
    Campaign {
        source: format!("{} (run bootstrap, seed {seed}, replicate {index})", campaign.source),
        runs,
        scenario_column: campaign.scenario_column,
        skipped: campaign.skipped.clone(),
        time_order: campaign.time_order.clone(),
    }
}

/// The centred relative residuals of every fitted law of `nominal`, widened by
/// `√(n/(n − p))`: by (condition, coordinate), in the law's scenario order.
pub fn law_residuals(nominal: &Fit) -> HashMap<(Condition, Coordinate), Vec<f64>> {
    let mut out = HashMap::new();
    for law in &nominal.laws {
        let r: Vec<f64> = law
            .observations
            .iter()
            .map(|(_, o)| o.value / law_value(&law.choice.law, o.dl, o.dv) - 1.0)
            .collect();
        let (n, p) = (r.len(), law.choice.forms.coefficients());
        let mean = r.iter().sum::<f64>() / n.max(1) as f64;
        let widen = if n > p { (n as f64 / (n - p) as f64).sqrt() } else { 1.0 };
        out.insert((law.condition, law.coordinate), r.iter().map(|x| widen * (x - mean)).collect());
    }
    out
}

/// The scenario-level factors `1 + r` of replicate `index`: for every scenario of
/// `nominal` and coordinate, a residual of its law drawn with replacement.
fn residual_factors(nominal: &Fit, residuals: &HashMap<(Condition, Coordinate), Vec<f64>>, seed: u64, index: usize) -> HashMap<(String, Coordinate), f64> {
    // A stream of its own, so that level 1's draws do not depend on level 2.
    let mut rng = replicate_rng(seed ^ 0x5CE7_A410_0000_0000, index);
    let mut out = HashMap::new();
    for s in &nominal.scenarios {
        for c in Coordinate::ALL {
            if let Some(r) = residuals.get(&(s.condition, c)).filter(|r| !r.is_empty()) {
                out.insert((s.name.clone(), c), 1.0 + r[rng.random_range(0..r.len())]);
            }
        }
    }
    out
}

/// The shape coefficients a* ~ N(0, σ²) of replicate `index` (Box–Muller, own stream).
fn form_draw(sigma: f64, seed: u64, index: usize) -> [f64; HALF_WAVES] {
    let mut rng = replicate_rng(seed ^ 0xF0A3_0000_0000_0000, index);
    std::array::from_fn(|_| {
        let u: f64 = 1.0 - rng.random::<f64>();
        let v: f64 = rng.random::<f64>();
        sigma * (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    })
}

/// Fits `replicates` three-level resamples of `campaign` (see the module documentation)
/// in parallel with `options` and `template`, as [`crate::fit_campaign`] does (`nominal` is the
/// fit of the whole campaign with the same options; its law residuals are level 2, its
/// curve residuals common to the scenarios size level 3). `progress(done)` is called
/// from the worker threads as replicates finish. Fails only when no replicate could be
/// fitted.
pub fn bootstrap(
    campaign: &Campaign,
    template: &Params,
    options: &FitOptions,
    nominal: &Fit,
    replicates: usize,
    seed: u64,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Bootstrap, FitError> {
    bootstrap_levels(campaign, template, options, nominal, replicates, seed, Levels::default(), progress)
}

/// [`bootstrap`] with the levels beyond level 1 chosen by `levels` (for comparisons).
#[allow(clippy::too_many_arguments)]
pub fn bootstrap_levels(
    campaign: &Campaign,
    template: &Params,
    options: &FitOptions,
    nominal: &Fit,
    replicates: usize,
    seed: u64,
    levels: Levels,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Bootstrap, FitError> {
    let done = std::sync::atomic::AtomicUsize::new(0);
    let residuals = if levels.scenario_residuals { law_residuals(nominal) } else { HashMap::new() };
    let form = if levels.form { form_term(campaign, nominal) } else { FormTerm::zero() };
    let results: Vec<(usize, Result<Params, FitError>)> = (0..replicates)
        .into_par_iter()
        .map(|i| {
            let sample = resample_runs(campaign, seed, i);
            let factors = residual_factors(nominal, &residuals, seed, i);
            let a = form_draw(form.sigma, seed, i);
            let adjust = |name: &str, c: Coordinate, v: f64| {
                let k = Coordinate::ALL.iter().position(|x| *x == c).unwrap_or(0);
                v * factors.get(&(name.to_string(), c)).copied().unwrap_or(1.0) + form.shift(name, k, &a)
            };
            let fit = fit_campaign_adjusted(&sample, template, options, &mut |_, _, _| {}, &adjust).map(|f| f.params);
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            (i, fit)
        })
        .collect();
    let mut out = Bootstrap {
        replicates: Vec::new(),
        failed: Vec::new(),
        runs_per_scenario: scenario::group(campaign).iter().map(|g| g.runs.len()).min().unwrap_or(0),
        form,
    };
    for (i, r) in results {
        match r {
            Ok(p) => out.replicates.push((i, p)),
            Err(e) => out.failed.push((i, e.0)),
        }
    }
    if out.replicates.is_empty() && replicates > 0 {
        return Err(FitError(format!(
            "{}: none of the {replicates} bootstrap replicates could be fitted (first: {})",
            campaign.source,
            out.failed.first().map_or("", |f| f.1.as_str())
        )));
    }
    Ok(out)
}

/// The uncertainty of one coefficient.
#[derive(Clone, Debug, PartialEq)]
pub struct CoefficientInterval {
    /// Dotted coefficient name (as in `qualityrail_model::params::COEFFICIENTS`).
    pub name: &'static str,
    /// Unit of the coefficient (`"1"`, `"N"`, `"m/s"`, …).
    pub unit: &'static str,
    /// The nominal fit's value (coefficient's unit).
    pub estimate: f64,
    /// Bootstrap standard error (coefficient's unit).
    pub std_error: f64,
    /// Lower end of the interval (coefficient's unit).
    pub lower: f64,
    /// Upper end of the interval (coefficient's unit).
    pub upper: f64,
}

impl CoefficientInterval {
    /// Whether `value` lies in the closed interval.
    pub fn contains(&self, value: f64) -> bool {
        self.lower <= value && value <= self.upper
    }
}

/// The `q`-quantile (0–1) of sorted `v` by linear interpolation (type 7).
fn quantile(v: &[f64], q: f64) -> f64 {
    let h = q * (v.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// Percentile intervals of central probability `level` (e.g. 0.9) of the surface
/// coefficients (`dry.*`, `wet.*`) over the replicates. Coefficients that are the same in
/// every replicate (template values, factors fixed at 0) get a zero-width interval at
/// the estimate. `nominal` is the fit of the full campaign.
pub fn intervals(nominal: &Params, boot: &Bootstrap, level: f64) -> Vec<CoefficientInterval> {
    let (qa, qb) = ((1.0 - level) / 2.0, (1.0 + level) / 2.0);
    COEFFICIENTS
        .iter()
        .filter(|c| c.name.starts_with("dry.") || c.name.starts_with("wet."))
        .map(|c| {
            let estimate = (c.get)(nominal);
            let mut v: Vec<f64> = boot.replicates.iter().map(|(_, p)| (c.get)(p)).collect();
            if v.is_empty() {
                return CoefficientInterval { name: c.name, unit: c.unit, estimate, std_error: f64::NAN, lower: f64::NAN, upper: f64::NAN };
            }
            v.sort_by(f64::total_cmp);
            let median = quantile(&v, 0.5);
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len().max(2) - 1) as f64;
            CoefficientInterval {
                name: c.name,
                unit: c.unit,
                estimate,
                std_error: var.sqrt(),
                lower: median + (quantile(&v, qa) - median),
                upper: median + (quantile(&v, qb) - median),
            }
        })
        .collect()
}

/// The replicates' values of a derived quantity `f` (e.g. a defining point at one load
/// and speed) and its interval of central probability `level`, corrected as in
/// [`intervals`]: `(lower, upper)`. `None` without replicates.
pub fn derived_interval(boot: &Bootstrap, level: f64, f: &dyn Fn(&Params) -> f64) -> Option<(f64, f64)> {
    let mut v: Vec<f64> = boot.replicates.iter().map(|(_, p)| f(p)).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let median = quantile(&v, 0.5);
    Some((
        median + (quantile(&v, (1.0 - level) / 2.0) - median),
        median + (quantile(&v, (1.0 + level) / 2.0) - median),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.0);
        assert_eq!(quantile(&v, 0.05), 0.2);
    }
}
