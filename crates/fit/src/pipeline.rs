//! The whole fit of a campaign: points per scenario, surfaces per condition and
//! coordinate, assembly into a valid parameter set, optional refinement.

use std::fmt;

use rayon::prelude::*;

use qualityrail_campaign::scenario::{self, Scenario};
use qualityrail_campaign::Campaign;
use qualityrail_model::params::Scaling;
use qualityrail_model::Params;

use crate::data::{Condition, ScenarioData};
use crate::noise::{borrowed_note, estimate_all, RunNoise};
use crate::params::{law, set_law, Coordinate};
use crate::points::{extract, Extracted};
use crate::refine::{refine, Refinement};
use crate::surface::{self, Axes, Choice, Form, Forms, Observation};

/// What the fit is asked to do.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FitOptions {
    /// Names of the scenarios held out: not used in the fit at all.
    pub holdout: Vec<String>,
    /// Whether to refine all coefficients by direct least squares on the raw samples
    /// (robustly unless `plain_refinement`).
    pub refine: bool,
    /// Whether that refinement is by plain least squares, every sample at full weight,
    /// instead of robustly (Huber weights, as step 1; the default): for a caller whose own
    /// measure of the fit is least squares (the diagnosis's gap), so that a robust base
    /// does not leave it a least-squares improvement to credit to whatever it fits next.
    pub plain_refinement: bool,
    /// Whether to take the recorded slip as exact: no noise estimate from free rolling,
    /// no offset correction, ordinary least squares (the fit before measured inputs).
    pub exact_inputs: bool,
}

/// The stage a progress report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Defining points per scenario (one step per scenario).
    Points,
    /// Direct least-squares refinement (one step per condition).
    Refinement,
}

/// A fit that cannot be done, with the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct FitError(pub String);

impl fmt::Display for FitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FitError {}

/// The points of one fit scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioFit {
    /// The scenario's name.
    pub name: String,
    /// Its rail condition.
    pub condition: Condition,
    /// Nominal load (N).
    pub load_n: f64,
    /// Nominal speed (m/s).
    pub speed_mps: f64,
    /// The defining points taken from its samples.
    pub extracted: Extracted,
}

/// The fitted law of one coordinate on one condition.
#[derive(Clone, Debug, PartialEq)]
pub struct LawFit {
    /// The condition.
    pub condition: Condition,
    /// The coordinate.
    pub coordinate: Coordinate,
    /// The forms chosen by cross-validation (or forced) and the law.
    pub choice: Choice,
    /// Whether a quadratic choice was replaced by a linear one because the parameter
    /// set was invalid with it.
    pub forced_linear: bool,
    /// The per-scenario values the law was fitted to.
    pub observations: Vec<(String, Observation)>,
}

/// The result of [`fit_campaign`].
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The fitted, validated parameter set.
    pub params: Params,
    /// The fit scenarios with their points, in campaign order.
    pub scenarios: Vec<ScenarioFit>,
    /// The held-out scenarios (not used).
    pub held_out: Vec<String>,
    /// The laws, dry then wet, x1, y1, y2.
    pub laws: Vec<LawFit>,
    /// The refinements done (empty without refinement).
    pub refinements: Vec<Refinement>,
    /// Remarks for the report (scenarios left out, template values kept, …).
    pub notes: Vec<String>,
    /// The measurement noise of every campaign run, in run order (`None` where it could
    /// not be estimated, or with [`FitOptions::exact_inputs`]).
    pub noise: Vec<Option<RunNoise>>,
}

impl Fit {
    /// The forms of the three laws of `condition`, if it was fitted.
    pub fn forms(&self, condition: Condition) -> Option<[Forms; 3]> {
        let laws: Vec<Forms> = self
            .laws
            .iter()
            .filter(|l| l.condition == condition)
            .map(|l| l.choice.forms)
            .collect();
        laws.try_into().ok()
    }

    /// Number of coefficients fitted (over every fitted law).
    pub fn coefficients(&self) -> usize {
        self.laws
            .iter()
            .map(|l| l.choice.forms.coefficients())
            .sum()
    }
}

/// The names of the validation tests among `scenarios` (names starting `val_`): the
/// default hold-out.
pub fn default_holdout(scenarios: &[Scenario]) -> Vec<String> {
    scenarios
        .iter()
        .filter(|s| s.is_validation())
        .map(|s| s.name.clone())
        .collect()
}

/// The condition and coordinate a validation error's field (e.g. `dry.y1.load`) names.
fn law_of_field(field: &str) -> Option<(Condition, Coordinate, Option<&str>)> {
    let mut parts = field.split('.');
    let condition = match parts.next()? {
        "dry" => Condition::Dry,
        "wet" => Condition::Wet,
        _ => return None,
    };
    let coordinate = match parts.next()? {
        "x1" => Coordinate::X1,
        "y1" => Coordinate::Y1,
        "y2" => Coordinate::Y2,
        _ => return None,
    };
    Some((condition, coordinate, parts.next()))
}

/// Fits the QUALITYRAIL parameters to `campaign`.
///
/// `template` supplies what the data cannot: the reference load and speed, the validity
/// ranges and the dynamics; its surface coefficients are replaced (those of a condition
/// without data are kept, with a note) and its scaling factors are reset to 1.
/// `progress(stage, done, total)` is called as work proceeds.
pub fn fit_campaign(
    campaign: &Campaign,
    template: &Params,
    options: &FitOptions,
    progress: &mut dyn FnMut(Stage, usize, usize),
) -> Result<Fit, FitError> {
    fit_campaign_adjusted(campaign, template, options, progress, &|_, _, value| value)
}

/// [`fit_campaign`] with the step-2 observations passed through `adjust(scenario,
/// coordinate, value) -> value` (1) before the laws are fitted: the hook of the
/// bootstrap's scenario-level residuals ([`crate::bootstrap`]). The identity gives
/// [`fit_campaign`]; [`ScenarioFit::extracted`] keeps the unadjusted points.
pub fn fit_campaign_adjusted(
    campaign: &Campaign,
    template: &Params,
    options: &FitOptions,
    progress: &mut dyn FnMut(Stage, usize, usize),
    adjust: &(dyn Fn(&str, Coordinate, f64) -> f64 + Sync),
) -> Result<Fit, FitError> {
    let scenarios = scenario::group(campaign);
    if scenarios.len() == 1 {
        let s = &scenarios[0];
        return Err(FitError(format!(
            "{}: only one scenario ('{}', {} runs, {} samples{}): the fit needs several loads and \
             speeds per rail condition (at least 2 scenarios each)",
            campaign.source,
            s.name,
            s.runs.len(),
            s.samples,
            campaign
                .runs
                .get(s.runs[0])
                .map_or(String::new(), |r| if r.first_line > 0 {
                    format!(", from line {}", r.first_line)
                } else {
                    String::new()
                })
        )));
    }
    let held = scenario::select(&scenarios, &options.holdout, &campaign.source)
        .map_err(|e| FitError(e.to_string()))?;
    let fit_set: Vec<&Scenario> = scenarios
        .iter()
        .enumerate()
        .filter(|(i, _)| !held.contains(i))
        .map(|(_, s)| s)
        .collect();
    if fit_set.is_empty() {
        return Err(FitError(format!(
            "{}: every scenario is held out; nothing is left to fit",
            campaign.source
        )));
    }
    let mut notes = Vec::new();
    let axes = Axes::of(template);
    notes.extend(outside_validity(&scenarios, &axes));
    let noise = run_noise(campaign, options, &mut notes);

    // Step 1: points per scenario (extracted in parallel, taken in the fit set's order).
    let mut fits = Vec::new();
    let mut data_of: Vec<(Condition, ScenarioData)> = Vec::new();
    progress(Stage::Points, 0, fit_set.len());
    let extractions: Vec<Option<(ScenarioData, Option<Extracted>)>> = fit_set
        .par_iter()
        .map(|s| {
            Condition::of_wetness(s.wetness).map(|_| {
                let data = ScenarioData::gather_measured(campaign, s, &noise);
                let extracted = extract(&data);
                (data, extracted)
            })
        })
        .collect();
    for (k, (s, extraction)) in fit_set.iter().zip(extractions).enumerate() {
        progress(Stage::Points, k, fit_set.len());
        let (Some(condition), Some((data, extracted))) = (Condition::of_wetness(s.wetness), extraction) else {
            notes.push(format!(
                "scenario '{}' (wetness {}) left out: the surfaces are fitted to dry (0) and wet (1) scenarios",
                s.name, s.wetness
            ));
            continue;
        };
        match extracted {
            Some(extracted) => {
                fits.push(ScenarioFit {
                    name: s.name.clone(),
                    condition,
                    load_n: s.load_n,
                    speed_mps: s.speed_mps,
                    extracted,
                });
                data_of.push((condition, data));
            }
            None => notes.push(format!(
                "scenario '{}' left out: fewer than 10 samples with slip",
                s.name
            )),
        }
    }
    progress(Stage::Points, fit_set.len(), fit_set.len());

    // Step 2: laws per condition and coordinate.
    let mut params = template.clone();
    params.scaling = Scaling::default();
    let mut laws: Vec<LawFit> = Vec::new();
    for condition in Condition::BOTH {
        let members: Vec<&ScenarioFit> = fits.iter().filter(|f| f.condition == condition).collect();
        match members.len() {
            0 => {
                notes.push(format!("no {} scenarios: the [{}] surfaces are the template's", condition.name(), condition.name()));
                continue;
            }
            1 => {
                return Err(FitError(format!(
                    "{}: only one {} scenario ('{}') in the fit: the fit needs several loads and speeds per \
                     rail condition (at least 2 scenarios each)",
                    campaign.source,
                    condition.name(),
                    members[0].name
                )))
            }
            _ => {}
        }
        for coordinate in Coordinate::ALL {
            let observations: Vec<(String, Observation)> = members
                .iter()
                .map(|f| {
                    let (dl, dv) = axes.deviations(f.load_n, f.speed_mps);
                    (
                        f.name.clone(),
                        Observation {
                            dl,
                            dv,
                            value: adjust(&f.name, coordinate, coordinate.of(&f.extracted.points)),
                        },
                    )
                })
                .collect();
            let obs: Vec<Observation> = observations.iter().map(|(_, o)| *o).collect();
            let choice = surface::choose(&obs).map_err(|e| {
                FitError(format!(
                    "{}: {} {}: {e}",
                    campaign.source,
                    condition.name(),
                    coordinate.name()
                ))
            })?;
            for (what, form) in [("load", choice.forms.load), ("speed", choice.forms.speed)] {
                if form == Form::Constant {
                    notes.push(format!(
                        "{}.{}: the {} scenarios have a single {what} level: constant {what} factor",
                        condition.name(),
                        coordinate.name(),
                        condition.name()
                    ));
                }
            }
            set_law(&mut params, condition, coordinate, choice.law.clone());
            laws.push(LawFit {
                condition,
                coordinate,
                choice,
                forced_linear: false,
                observations,
            });
        }
    }

    // Assembly: a chosen factor that makes the set invalid becomes one step simpler.
    for _ in 0..=laws.len() * 4 {
        let Err(e) = params.validate() else { break };
        let Some((condition, coordinate, factor)) = law_of_field(&e.field) else {
            return Err(FitError(format!("the fitted parameters are invalid: {e}")));
        };
        // One step simpler: quadratic → linear → constant (a linear factor too steep for a
        // valid set, e.g. friction falling faster than 1/load, is dropped). The field's own
        // factor first, then its law's both factors; a constraint that still fails with
        // that law constant (the tangent point needs y2 < 2·y1/x1) simplifies the other
        // laws of the condition, y1 then x1 then y2.
        let linear = |f: Form| match f {
            Form::Quadratic => Form::Linear,
            Form::Linear => Form::Constant,
            Form::Constant => Form::Constant,
        };
        let simpler = |forms: Forms, factor: Option<&str>| match factor {
            Some("load") => Forms { load: linear(forms.load), ..forms },
            Some("speed") => Forms { speed: linear(forms.speed), ..forms },
            _ => Forms { load: linear(forms.load), speed: linear(forms.speed) },
        };
        let attempts = [
            (coordinate, factor),
            (coordinate, None),
            (Coordinate::Y1, None),
            (Coordinate::X1, None),
            (Coordinate::Y2, None),
        ];
        let step = attempts.iter().find_map(|&(c, f)| {
            let i = laws.iter().position(|l| l.condition == condition && l.coordinate == c)?;
            let forms = simpler(laws[i].choice.forms, f);
            (forms != laws[i].choice.forms).then_some((i, forms))
        });
        let Some((i, forms)) = step else {
            return Err(FitError(format!("the fitted parameters are invalid: {e}")));
        };
        let law = &mut laws[i];
        let obs: Vec<Observation> = law.observations.iter().map(|(_, o)| *o).collect();
        law.choice = surface::fit_forced(&obs, forms)
            .expect("a linear law has fewer coefficients than the quadratic one");
        law.forced_linear = true;
        notes.push(format!(
            "{}.{}: the chosen form gave an invalid parameter set ({e}); refitted with {} load / {} speed factors",
            law.condition.name(),
            law.coordinate.name(),
            forms.load.name(),
            forms.speed.name()
        ));
        set_law(&mut params, law.condition, law.coordinate, law.choice.law.clone());
    }
    params
        .validate()
        .map_err(|e| FitError(format!("the fitted parameters are invalid: {e}")))?;

    // Step 3 (optional): direct least squares on the raw samples.
    let mut refinements = Vec::new();
    if options.refine {
        let conditions: Vec<Condition> = Condition::BOTH
            .into_iter()
            .filter(|c| laws.iter().any(|l| l.condition == *c))
            .collect();
        // Each condition's refinement reads and changes that condition's laws only (and
        // the reference), so they run in parallel from the same set; their results are
        // then validated and taken in order, as one after the other would.
        progress(Stage::Refinement, 0, conditions.len());
        let refined: Vec<Option<(Params, Refinement)>> = conditions
            .par_iter()
            .map(|&condition| {
                let forms: [Forms; 3] = std::array::from_fn(|i| {
                    laws.iter()
                        .find(|l| l.condition == condition && l.coordinate == Coordinate::ALL[i])
                        .expect("law fitted")
                        .choice
                        .forms
                });
                let data: Vec<&ScenarioData> = data_of
                    .iter()
                    .filter(|(c, _)| *c == condition)
                    .map(|(_, d)| d)
                    .collect();
                refine(&params, condition, forms, &data, !options.plain_refinement)
            })
            .collect();
        for (k, (&condition, result)) in conditions.iter().zip(refined).enumerate() {
            progress(Stage::Refinement, k, conditions.len());
            // The refined laws of this condition on the set as refined so far.
            let result = result.map(|(laws_refined, report)| (with_laws_of(&params, &laws_refined, condition), report));
            match result {
                Some((refined, report)) => match refined.validate() {
                    Ok(()) if report.cost[1] <= report.cost[0] => {
                        params = refined;
                        refinements.push(report);
                    }
                    Ok(()) => notes.push(format!(
                        "{}: the refinement did not lower its objective (the weighted one, when robust); kept the surfaces",
                        condition.name()
                    )),
                    Err(e) => notes.push(format!(
                        "{}: the refined set is invalid ({e}); kept the surfaces",
                        condition.name()
                    )),
                },
                None => notes.push(format!(
                    "{}: no refinement (no usable samples)",
                    condition.name()
                )),
            }
        }
        progress(Stage::Refinement, conditions.len(), conditions.len());
    }

    Ok(Fit {
        params,
        scenarios: fits,
        held_out: held.iter().map(|&i| scenarios[i].name.clone()).collect(),
        laws,
        refinements,
        notes,
        noise,
    })
}

/// `params` with the three laws of `condition` taken from `from`.
fn with_laws_of(params: &Params, from: &Params, condition: Condition) -> Params {
    let mut out = params.clone();
    for c in Coordinate::ALL {
        set_law(&mut out, condition, c, law(from, condition, c).clone());
    }
    out
}

/// The note naming the scenarios whose nominal load or speed lies outside the
/// template's validity ranges, where the laws hold the inputs at the range's edge (so
/// such a scenario is fitted as if at the edge); `None` if all lie inside.
fn outside_validity(scenarios: &[Scenario], axes: &Axes) -> Option<String> {
    let (load_lo, load_hi) = axes.load_range_n;
    let (speed_lo, speed_hi) = axes.speed_range_mps;
    let outside: Vec<String> = scenarios
        .iter()
        .filter_map(|s| {
            let speed = s.speed_mps.abs();
            let load_out = !(load_lo..=load_hi).contains(&s.load_n);
            let speed_out = !(speed_lo..=speed_hi).contains(&speed);
            (load_out || speed_out).then(|| format!("'{}' ({:.0} N, {:.3} m/s)", s.name, s.load_n, speed))
        })
        .collect();
    if outside.is_empty() {
        return None;
    }
    let shown = outside.iter().take(3).cloned().collect::<Vec<_>>().join(", ");
    let more = if outside.len() > 3 { format!(" and {} more", outside.len() - 3) } else { String::new() };
    Some(format!(
        "{} of {} scenarios lie outside the validity ranges of the template (load {load_lo}–{load_hi} N, speed \
         {speed_lo}–{speed_hi} m/s): {shown}{more}; the laws hold the inputs at the range's edge, so these are \
         fitted as if there — check the units (load_N in N, speed_mps in m/s) or widen [validity] in a template \
         (--template)",
        outside.len(),
        scenarios.len()
    ))
}

/// Words the note on runs without a noise estimate holds ([`run_noise`]), for a caller
/// that notes those runs itself.
pub const NO_ESTIMATE_NOTE_WORDS: &str = "have no noise estimate";

/// The measurement noise of every run of `campaign` (none with `exact_inputs`); a note
/// names the runs without one and says what their samples are fitted with.
fn run_noise(campaign: &Campaign, options: &FitOptions, notes: &mut Vec<String>) -> Vec<Option<RunNoise>> {
    if options.exact_inputs {
        return vec![None; campaign.runs.len()];
    }
    let all = estimate_all(&campaign.runs);
    let borrowed: Vec<&str> = all.iter().filter_map(|r| r.as_ref().ok().filter(|n| n.borrowed).map(|n| n.run.as_str())).collect();
    notes.extend(borrowed_note(&borrowed, all.len()));
    let failed: Vec<String> = all.iter().filter_map(|r| r.as_ref().err().map(|e| e.0.clone())).collect();
    if !failed.is_empty() {
        notes.push(format!(
            "{} of {} runs {NO_ESTIMATE_NOTE_WORDS}, so their slip is taken as recorded (no offset correction, no slip noise): {}{}",
            failed.len(),
            all.len(),
            failed.iter().take(3).cloned().collect::<Vec<_>>().join("; "),
            if failed.len() > 3 { "; …" } else { "" }
        ));
    }
    all.into_iter().map(Result::ok).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(name: &str, load_n: f64, speed_mps: f64) -> Scenario {
        Scenario { name: name.into(), load_n, speed_mps, wetness: 0.0, runs: vec![0], samples: 100 }
    }

    /// Speeds written in km/h into the m/s column lie above the default validity range
    /// (0.5–5 m/s): the note names them; scenarios inside give none.
    #[test]
    fn scenarios_outside_the_validity_ranges_are_named() {
        let axes = Axes::of(&Params::default_tyre());
        let inside = [scenario("a", 18_500.0, 1.1), scenario("b", 30_500.0, -4.5)];
        assert_eq!(outside_validity(&inside, &axes), None);
        let kmh = [scenario("a", 18_500.0, 4.0), scenario("b", 18_500.0, 8.4), scenario("c", 40_000.0, 2.0)];
        let note = outside_validity(&kmh, &axes).expect("a note");
        assert!(note.starts_with("2 of 3 scenarios lie outside the validity ranges"), "{note}");
        assert!(note.contains("'b' (18500 N, 8.400 m/s), 'c' (40000 N, 2.000 m/s)"), "{note}");
    }
}
