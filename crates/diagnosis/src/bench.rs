//! The check on rig campaigns whose effect is withheld: for every effect at a level and a
//! seed, the virtual rig makes a campaign with that effect (driving runs added for
//! asymmetry, which only driving data can show), the base model is fitted on the
//! calibration scenarios and the diagnosis runs on the default held-out scenarios. Clean
//! campaigns must give `none`; `load_oscillation` (outside the library) must not give a
//! library effect.
//!
//! The oracle ("refitting with the true effect's form") is the rig's own truth without
//! noise: its held-out gap is the best any refit of the true form can reach, so
//! `oracle_shrink` bounds the achievable shrink from above. With a measurement profile
//! the oracle is the same rig run with every noise off ([`Measurement::without_noise`] and
//! no constant force noise): it keeps what is truth- or recorder-side and deterministic —
//! the form deviation, the anti-alias filter and decimation, the skew, the slip offset,
//! the rig type and ramp shapes — so its force channel is exactly the recorded force
//! without noise.

use std::time::Instant;

use qualityrail_campaign::rig::{simulate, test_matrix, Measurement, Profile, RigConfig};
use qualityrail_campaign::scenario;
use qualityrail_campaign::{effects, Effect, Effects, Run};
use qualityrail_model::Params;
use serde::Serialize;

use crate::diagnose::{diagnose, Diagnosis, Options};
use crate::metric::{pooled_gap_sq, units};
use crate::phases::Phase;
use crate::series::Prediction;

/// One bench case's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    /// The injected effect's name, or `clean`.
    pub effect: String,
    /// Its level (1).
    pub level: f64,
    /// The rig seed.
    pub seed: u64,
    /// The verdict.
    pub verdict: String,
    /// Whether the verdict is right (the effect; `none` on clean; no library effect for
    /// an effect outside the library).
    pub correct: bool,
    /// Whether WHERE overlaps the injected region (true when not applicable).
    pub localised: bool,
    /// Held-out shrink of the verdict (1).
    pub shrink: f64,
    /// Held-out shrink of the true effect's candidate, whatever the verdict (1).
    pub true_candidate_shrink: f64,
    /// Held-out shrink of the noiseless truth (1), the oracle.
    pub oracle_shrink: f64,
    /// Gaps (1): before, after, floor.
    pub gaps: [f64; 3],
    /// Seconds of the diagnosis.
    pub seconds: f64,
    /// Every candidate, best first: (effect, shrink, t statistic, significant).
    pub candidates: Vec<(String, f64, f64, bool)>,
}

/// Whether `d`'s WHERE overlaps the region `effect` acts in.
pub fn localised(effect: Option<Effect>, d: &Diagnosis) -> bool {
    let w = &d.where_;
    match effect {
        None => true,
        Some(Effect::LoadOscillation) => w
            .frequency_hz
            .is_some_and(|f| (f - effects::LOAD_OSCILLATION_FREQUENCY_HZ).abs() < 0.5),
        Some(Effect::RollingResistance) => w.any && w.slip_min < 0.03,
        Some(Effect::RelaxationLag) => {
            w.any && (w.phases.contains(&Phase::Ramp) || w.phases.contains(&Phase::Release))
        }
        Some(Effect::Judder) => {
            w.any
                && w.condition != "wet"
                && w.slip_max > 0.3
                && w.frequency_hz.is_some_and(|f| (f - effects::JUDDER_FREQUENCY_HZ).abs() < 3.0)
        }
        Some(Effect::Thermal) => w.any && w.slip_max > 0.2,
        Some(Effect::SlidingVelocity) => w.any && w.condition != "dry" && w.slip_max > 0.3,
        Some(Effect::Asymmetry) => w.any && w.direction != "braking",
    }
}

/// How the bench's rig differs from the default rig (to check that the diagnosis does
/// not lean on one rig's fingerprints).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RigVariant {
    /// Measurement profile (sample rate, constant force noise, [`Measurement`]); `None` =
    /// the default rig (`exact`).
    pub profile: Option<Profile>,
    /// Sample rate (Hz), overriding the profile's; `None` = the profile's.
    pub sample_rate_hz: Option<f64>,
    /// Constant force noise RMS (N), overriding the profile's; `None` = the profile's.
    pub force_noise_n: Option<f64>,
    /// Driving runs in every campaign, not only in the asymmetry cases.
    pub drive_always: bool,
}

/// The oracle's rig: `config` with every noise off (constant and load-proportional force
/// noise, slip, speed and load noise) and everything else kept, so that its force
/// channel is the data's recorded force without the noise.
pub fn oracle_config(config: &RigConfig) -> RigConfig {
    RigConfig {
        force_noise_n: 0.0,
        measurement: Measurement::without_noise(&config.measurement),
        ..config.clone()
    }
}

/// Runs one case: `effect` (None = clean) at `level` with rig seed `seed` on the default
/// rig.
pub fn run_case(effect: Option<Effect>, level: f64, seed: u64) -> Result<CaseResult, String> {
    run_case_on(effect, level, seed, &RigVariant::default())
}

/// Runs one case on the rig changed by `variant`.
pub fn run_case_on(effect: Option<Effect>, level: f64, seed: u64, variant: &RigVariant) -> Result<CaseResult, String> {
    let mut fx = Effects::default();
    if let Some(e) = effect {
        fx.set(e, level);
    }
    let default = match &variant.profile {
        Some(p) => p.apply(RigConfig::default()),
        None => RigConfig::default(),
    };
    let config = RigConfig {
        seed,
        effects: fx,
        drive: variant.drive_always || effect == Some(Effect::Asymmetry),
        sample_rate_hz: variant.sample_rate_hz.unwrap_or(default.sample_rate_hz),
        force_noise_n: variant.force_noise_n.unwrap_or(default.force_noise_n),
        ..default
    };
    let truth = Params::default_tyre();
    let specs = test_matrix();
    let campaign = simulate(&truth, &config, &specs).map_err(|e| e.to_string())?;
    let start = Instant::now();
    let d = diagnose(&campaign, &Options::default(), &mut |_, _, _| {})?;
    let seconds = start.elapsed().as_secs_f64();
    // Oracle: the noiseless truth on the held-out runs, recorded as the data were.
    let clean = simulate(&truth, &oracle_config(&config), &specs).map_err(|e| e.to_string())?;
    let groups = scenario::group(&campaign);
    let held = scenario::select(&groups, &d.holdout, "bench").map_err(|e| e.to_string())?;
    let runs: Vec<(&Run, &Run)> = held
        .iter()
        .flat_map(|&i| groups[i].runs.iter().map(|&r| (&campaign.runs[r], &clean.runs[r])))
        .collect();
    let mut all = Vec::new();
    for (data, truth_run) in &runs {
        let pred = Prediction { smooth_n: truth_run.force_n.clone(), oscillation_n: vec![0.0; data.len()] };
        all.extend(units(data, &pred, &d.weights_of(data)));
    }
    let oracle_gap = pooled_gap_sq(&all).sqrt();
    let floor = d.noise_floor_n;
    let ex = |g: f64| (g * g - floor * floor).max(0.0).sqrt();
    let ex_before = ex(d.gap_before_n);
    let oracle_shrink = if ex_before > 0.0 { 1.0 - ex(oracle_gap) / ex_before } else { 0.0 };
    let name = effect.map_or("clean".to_string(), |e| e.name().to_string());
    let correct = match effect {
        None => d.verdict == "none",
        Some(e) if !e.in_library() => d.verdict == "none" || d.verdict == "unexplained",
        Some(e) => d.verdict == e.name(),
    };
    let true_candidate_shrink = d
        .candidates
        .iter()
        .find(|c| Some(c.effect.name()) == effect.map(|e| e.name()))
        .map_or(0.0, |c| c.shrink);
    Ok(CaseResult {
        localised: localised(effect, &d),
        effect: name,
        level,
        seed,
        verdict: d.verdict.clone(),
        correct,
        shrink: d.shrink,
        true_candidate_shrink,
        oracle_shrink,
        gaps: [d.gap_before, d.gap_after, d.noise_floor],
        seconds,
        candidates: d
            .candidates
            .iter()
            .map(|c| (c.effect.name().to_string(), c.shrink, c.t_statistic, c.significant))
            .collect(),
    })
}

/// One row of the bench table.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Effect name or `clean`.
    pub effect: String,
    /// Level (1).
    pub level: f64,
    /// Cases.
    pub cases: usize,
    /// Fraction of correct verdicts (1): top-1 accuracy; for clean 1 − false positives.
    pub accuracy: f64,
    /// Mean held-out shrink of the verdict (1).
    pub mean_shrink: f64,
    /// Mean oracle shrink (1).
    pub mean_oracle_shrink: f64,
    /// Localisation hits / cases.
    pub localised: usize,
    /// Verdicts that claim a library effect where there is none (clean, load_oscillation).
    pub false_verdicts: usize,
    /// Verdicts seen, e.g. `thermal×2, none×1`.
    pub verdicts: String,
}

/// Groups `results` into table rows by effect and level, in order of appearance.
pub fn table(results: &[CaseResult]) -> Vec<Row> {
    let mut keys: Vec<(String, f64)> = Vec::new();
    for r in results {
        if !keys.iter().any(|(e, l)| *e == r.effect && *l == r.level) {
            keys.push((r.effect.clone(), r.level));
        }
    }
    keys.into_iter()
        .map(|(effect, level)| {
            let rs: Vec<&CaseResult> = results.iter().filter(|r| r.effect == effect && r.level == level).collect();
            let n = rs.len().max(1) as f64;
            let mut counts: Vec<(String, usize)> = Vec::new();
            for r in &rs {
                match counts.iter_mut().find(|(v, _)| *v == r.verdict) {
                    Some(c) => c.1 += 1,
                    None => counts.push((r.verdict.clone(), 1)),
                }
            }
            let no_library = effect == "clean" || effect == "load_oscillation";
            Row {
                accuracy: rs.iter().filter(|r| r.correct).count() as f64 / n,
                mean_shrink: rs.iter().map(|r| r.shrink).sum::<f64>() / n,
                mean_oracle_shrink: rs.iter().map(|r| r.oracle_shrink).sum::<f64>() / n,
                localised: rs.iter().filter(|r| r.localised).count(),
                false_verdicts: if no_library { rs.iter().filter(|r| !r.correct).count() } else { 0 },
                verdicts: counts.iter().map(|(v, c)| format!("{v}×{c}")).collect::<Vec<_>>().join(", "),
                cases: rs.len(),
                effect,
                level,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use qualityrail_campaign::rig::ScenarioSpec;

    /// The oracle's force is the data's force less exactly the noise: on `harsh` the
    /// difference has the profile's force-noise RMS and the same time grid.
    #[test]
    fn oracle_is_the_recorded_force_without_noise() {
        let config = RigConfig {
            repeats: 1,
            effects: {
                let mut fx = Effects::default();
                fx.set(Effect::Judder, 1.0);
                fx
            },
            ..Profile::harsh().apply(RigConfig::default())
        };
        let spec = [ScenarioSpec::new(25_500.0, 8.4, 0.0, false)];
        let truth = Params::default_tyre();
        let data = simulate(&truth, &config, &spec).unwrap();
        let oracle = simulate(&truth, &oracle_config(&config), &spec).unwrap();
        let (a, b) = (&data.runs[0], &oracle.runs[0]);
        assert_eq!(a.time_s, b.time_s);
        let d: Vec<f64> = a.force_n.iter().zip(&b.force_n).map(|(x, y)| x - y).collect();
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        let want = (30.0f64.powi(2) + (0.01 * 25_500.0f64).powi(2)).sqrt();
        assert!((rms / want - 1.0).abs() < 0.1, "{rms} vs {want}");
    }
}
