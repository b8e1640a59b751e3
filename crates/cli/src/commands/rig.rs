//! `qualityrail rig`: simulate a braked-wheel rig campaign and write it in the campaign
//! CSV format.
//!
//! The rig, its choices (wheel, phases), its measurement profiles (`exact`: 500 Hz, 50 N
//! noise; `realistic`, `harsh`, or a TOML file) and the effects are documented in
//! `qualityrail_campaign::rig`, `qualityrail_campaign::rig::measurement` and
//! `qualityrail_campaign::effects`. The
//! output is deterministic for a given seed, truth and options, and is written
//! atomically.

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use qualityrail_campaign::effects::{Effects, FormPool, RigEffect};
use qualityrail_campaign::raw::{write_raw, RawCampaign};
use qualityrail_campaign::rig::measurement::{check_value, parse_shapes, range_of};
use qualityrail_campaign::rig::{
    self, test_matrix, truth::Truth, Profile, RigConfig, ScenarioSpec,
};
use qualityrail_campaign::{write::write_campaign, Campaign};
use qualityrail_model::Params;
use std::path::PathBuf;

use crate::io::{atomic::write_atomically, params::load_params};
use crate::progress;

/// Long help of `qualityrail rig`.
pub const LONG_ABOUT: &str = "\
Simulate the braked-wheel rig campaign and write it as campaign CSV \
(run,scenario,time_s,slip,load_N,speed_mps,wetness,force_N; braking = negative slip and force).

The rig tows a wheel (R = 0.49 m, J = 15 kg m^2) along a rail at constant speed; a brake torque \
ramps until the wheel locks, holds, and is released (phases: free rolling, ramp, hold at lock, \
release, free rolling). Ramp rates vary between repeats (x1.0, x0.6, x1.6) and brakings (+-10 %). \
Up to 4 brakings per run (as many as fit on an 80 m track), 3 repeats per scenario. Scenarios: \
loads 18.5/25.5/30.5 kN x speeds 4/8.4/16.3 km/h x dry/wet, plus the validation tests \
val_dry_28kN_15kmh and val_wet_23kN_5kmh. The truth is the QUALITYRAIL model with --truth \
(default: the built-in data/default.toml).

MEASUREMENT (--profile, default exact; all profiles are synthetic assumptions):
  exact      today's rig: 500 Hz point samples, 50 N RMS white force noise, nothing else
  realistic  slip noise 0.003 white, load 0.3 %, speed 0.2 %, force 0.6 % of load, 200 Hz with a
             moving-average anti-alias filter, slip skew 2 ms, slip offset eps in +-0.001 per
             scenario, form deviation 0.3 % of the peak, torque ramps linear/convex/concave
  harsh      slip noise 0.005 low-passed at 30 Hz, load/speed 0.5 %, force 1 % of load + 30 N,
             100 Hz, skew 8 ms, eps in +-0.002, form 0.5 %, half the runs slip-prescribed,
             all ramp shapes (linear, convex, concave, s_curve)
  FILE.toml  every field of a profile (see data/profiles/); `base = \"realistic\"` starts from one
The options --slip-noise, --slip-noise-cutoff-Hz (0 = white), --force-filter-Hz (0 = none), \
--load-noise, --load-drift, --speed-noise, \
--force-noise-rel, --noise-N, --sample-rate-Hz, --skew-ms, --slip-offset, --form-deviation, \
--rig torque|slip and --ramp-shapes override single fields of the profile. Recorded slip = \
(1 + eps)(1 + s) - 1 with the scenario's rolling-radius error eps; the force noise is \
sqrt(noise-N^2 + (force-noise-rel x load)^2) RMS; the rig integrates at an integer multiple of \
the recorded rate, >= 2 kHz.

RAW CHANNELS (--raw FILE.csv, with or without --out): the same runs with wheel_speed_radps (rad/s) \
in place of the slip, for `qualityrail import`. The scenario's rolling-radius error eps becomes \
the wheel's true radius R/(1 + eps) (printed), the slip noise the encoder's noise on omega \
(slip-noise x V/R rad/s RMS); the other channels are the campaign's.

EFFECTS (--effect NAME[=LEVEL][@FORM], repeatable; LEVEL 0 = off, 1 = nominal (the default), \
0.3 = weak, or the words off/weak/nominal/strong; FORM one of the effect's functional forms, the \
first listed being the default; e.g. --effect judder=0.5@random_frequency). Level 1 of the default \
form:
  rolling_resistance  drag 0.008 x load at every slip (also at zero slip)
  relaxation_lag      force lags slip, relaxation length 0.15 m (time constant 0.15 m / speed)
  judder              dry: +-4 % of load oscillation at 18 Hz (1 Hz wide) past the peak towards lock
  thermal             friction x exp(-sliding work / 2 MJ), the work cooling with 30 s
  sliding_velocity    wet: friction past the peak falls by up to 20 % with sliding speed |s|V
  asymmetry           driving curve: peak slip +20 %, peak and locked friction -10 %
  load_oscillation    vertical load +-10 % at 2.5 Hz, not shown in the load_N column
  channel_delay       the force column shows the force 2-15 ms earlier (drawn from the seed)
Magnitudes scale linearly with LEVEL.

FORMS (formulas and parameter ranges in qualityrail_campaign::effects; parameters are drawn \
from --seed and the effect, some per run; (h) = held out, never to be used for tuning):
  rolling_resistance  constant, speed_linear (c0 + c1 V), load_power (c Fz^0.9-like) (h)
  relaxation_lag      force_lag, slip_lag (the curve sees a lagged slip), load_length (sigma ~ Fz) (h)
  judder              narrow_18hz, random_frequency (8-25 Hz, 1-3 Hz wide, per run),
                      late_onset (x1 + 0-0.3, per run), gaussian (random envelope, both rails),
                      speed_tuned (f0 (1 + V / 5 m/s)) (h)
  thermal             exp_glazing, saturating (1 + k E/(E + E0), k of either sign),
                      distance_drift (linear in the sliding distance, either sign) (h)
  sliding_velocity    hyperbolic_wet, exponential (1 - exp(-v/v0), partly dry too),
                      linear_saturating (min(v/v1, 1), partly dry too) (h)
  asymmetry           all, x1_only, y1_only, y2_only (h)
  load_oscillation    bounce_2_5hz, single (1-6 Hz), two_tone (random relative phase per run) (h)
  channel_delay       constant (per campaign), per_run (h)
--random-forms tuning|any|held_out sets the form of every effect given without @FORM: drawn from \
--seed among the tuning forms (all but the held-out one) or all forms, or the held-out one. The \
summary prints each active effect's form and its drawn parameters.";

/// Arguments of `qualityrail rig`.
#[derive(Args, Debug, Clone)]
pub struct RigArgs {
    /// Output campaign CSV (written atomically); needed unless --raw is given.
    #[arg(long, value_name = "campaign.csv", required_unless_present = "raw")]
    pub out: Option<PathBuf>,
    /// Also (or only) write the same runs' raw channels, the wheel speed instead of the
    /// slip, for `qualityrail import` (written atomically).
    #[arg(long, value_name = "raw.csv")]
    pub raw: Option<PathBuf>,
    /// Seed of the noise and of the ramp variation: the same seed gives the same file.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// Add a truth-side effect, NAME[=LEVEL][@FORM] (repeatable); see the lists below.
    #[arg(long = "effect", value_name = "NAME=LEVEL@FORM")]
    pub effects: Vec<String>,
    /// Form of every effect given without @FORM: tuning (drawn from the seed among all
    /// but the held-out forms), any (drawn among all forms) or held_out.
    #[arg(long = "random-forms", value_name = "tuning|any|held_out")]
    pub random_forms: Option<String>,
    /// Also make driving runs (positive slip, drive torque, wheelspin limited at s = +1).
    #[arg(long)]
    pub drive: bool,
    /// Truth parameter file (default: the built-in data/default.toml).
    #[arg(long, value_name = "P.toml")]
    pub truth: Option<PathBuf>,
    /// Repeats (runs) per scenario.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub repeats: usize,
    /// Measurement profile: exact, realistic, harsh, or a profile file FILE.toml.
    #[arg(long, value_name = "NAME|FILE.toml", default_value = "exact")]
    pub profile: String,
    /// Constant RMS of the load cell's force noise (N) [profile: exact 50].
    #[arg(long = "noise-N", value_name = "N")]
    pub noise_n: Option<f64>,
    /// Recorded sample rate (Hz), 100-1000 [profile: exact 500].
    #[arg(long = "sample-rate-Hz", value_name = "HZ")]
    pub sample_rate_hz: Option<f64>,
    /// Slip noise RMS (1, absolute), 0-0.005.
    #[arg(long = "slip-noise", value_name = "RMS")]
    pub slip_noise: Option<f64>,
    /// Cut-off of the slip noise's first-order low-pass (Hz); 0 = white.
    #[arg(long = "slip-noise-cutoff-Hz", value_name = "HZ")]
    pub slip_noise_cutoff_hz: Option<f64>,
    /// Cut-off of a first-order low-pass on the force channel alone (Hz), 10-500; 0 = none.
    #[arg(long = "force-filter-Hz", value_name = "HZ")]
    pub force_filter_hz: Option<f64>,
    /// Load-channel noise RMS relative to the load (1), 0-0.005.
    #[arg(long = "load-noise", value_name = "RMS")]
    pub load_noise: Option<f64>,
    /// Load-channel slow drift RMS relative to the load (1), 0-0.01 (first order, 3 s).
    #[arg(long = "load-drift", value_name = "RMS")]
    pub load_drift: Option<f64>,
    /// Speed-channel noise RMS relative to the speed (1), 0-0.005.
    #[arg(long = "speed-noise", value_name = "RMS")]
    pub speed_noise: Option<f64>,
    /// Load-proportional force noise RMS as a fraction of the load (1), 0-0.01.
    #[arg(long = "force-noise-rel", value_name = "RMS")]
    pub force_noise_rel: Option<f64>,
    /// Skew of the slip, load and speed channels against the force (ms), -10..10; positive = late.
    #[arg(long = "skew-ms", value_name = "MS", allow_hyphen_values = true)]
    pub skew_ms: Option<f64>,
    /// Half-width of the per-scenario rolling-radius error eps (1), 0-0.002.
    #[arg(long = "slip-offset", value_name = "EPS")]
    pub slip_offset: Option<f64>,
    /// Model-form deviation of the truth curve, fraction of the peak force (1), 0-0.005.
    #[arg(long = "form-deviation", value_name = "DEV")]
    pub form_deviation: Option<f64>,
    /// Rig type: torque (torque-ramped braked wheel) or slip (slip-prescribed).
    #[arg(long, value_name = "torque|slip")]
    pub rig: Option<String>,
    /// Ramp shapes, comma-separated: linear, convex, concave, s_curve (one drawn per braking).
    #[arg(long = "ramp-shapes", value_name = "SHAPES")]
    pub ramp_shapes: Option<String>,
}

/// The measurement profile of the arguments: `--profile` with the per-field options
/// applied, each range-checked with an error naming its option.
pub fn profile(args: &RigArgs) -> Result<Profile> {
    let mut p = Profile::resolve(&args.profile).map_err(|e| anyhow!("--profile: {e}"))?;
    let overridden = [
        &args.noise_n,
        &args.sample_rate_hz,
        &args.slip_noise,
        &args.slip_noise_cutoff_hz,
        &args.force_filter_hz,
        &args.load_noise,
        &args.load_drift,
        &args.speed_noise,
        &args.force_noise_rel,
        &args.skew_ms,
        &args.slip_offset,
        &args.form_deviation,
    ]
    .iter()
    .any(|v| v.is_some())
        || args.rig.is_some()
        || args.ramp_shapes.is_some();
    if let Some(n) = args.noise_n {
        if !(n.is_finite() && n >= 0.0) {
            bail!("--noise-N: {n} is not a noise level >= 0 N");
        }
    }
    let m = &mut p.measurement;
    let fields: [(&str, &str, Option<f64>, f64, &mut f64); 10] = [
        (
            "--noise-N",
            "force_noise_n",
            args.noise_n,
            1.0,
            &mut p.force_noise_n,
        ),
        (
            "--sample-rate-Hz",
            "sample_rate_hz",
            args.sample_rate_hz,
            1.0,
            &mut p.sample_rate_hz,
        ),
        (
            "--slip-noise",
            "slip_noise",
            args.slip_noise,
            1.0,
            &mut m.slip_noise,
        ),
        (
            "--load-noise",
            "load_noise",
            args.load_noise,
            1.0,
            &mut m.load_noise,
        ),
        (
            "--load-drift",
            "load_drift",
            args.load_drift,
            1.0,
            &mut m.load_drift,
        ),
        (
            "--speed-noise",
            "speed_noise",
            args.speed_noise,
            1.0,
            &mut m.speed_noise,
        ),
        (
            "--force-noise-rel",
            "force_noise_rel",
            args.force_noise_rel,
            1.0,
            &mut m.force_noise_rel,
        ),
        ("--skew-ms", "skew_s", args.skew_ms, 1e-3, &mut m.skew_s),
        (
            "--slip-offset",
            "slip_offset",
            args.slip_offset,
            1.0,
            &mut m.slip_offset,
        ),
        (
            "--form-deviation",
            "form_deviation",
            args.form_deviation,
            1.0,
            &mut m.form_deviation,
        ),
    ];
    for (option, field, value, scale, slot) in fields {
        if let Some(v) = value {
            if check_value(field, v * scale).is_err() {
                let (lo, hi) = range_of(field).unwrap_or((0.0, 0.0));
                bail!("{option}: {v} is not in [{}, {}]", lo / scale, hi / scale);
            }
            *slot = v * scale;
        }
    }
    if let Some(fc) = args.slip_noise_cutoff_hz {
        m.slip_noise_cutoff_hz = (fc != 0.0).then_some(fc);
    }
    if let Some(fc) = args.force_filter_hz {
        m.force_filter_hz = (fc != 0.0).then_some(fc);
    }
    if let Some(rig) = &args.rig {
        m.slip_prescribed_share = match rig.trim() {
            "torque" => 0.0,
            "slip" => 1.0,
            other => bail!("--rig: {other:?} is not a rig type (torque, slip)"),
        };
    }
    if let Some(list) = &args.ramp_shapes {
        let names: Vec<&str> = list
            .split(',')
            .map(str::trim)
            .filter(|n| !n.is_empty())
            .collect();
        m.ramp_shapes = parse_shapes(&names).map_err(|e| anyhow!("--ramp-shapes: {e}"))?;
    }
    if let Err((field, e)) = p.check() {
        let option = match field {
            "slip_noise_cutoff_hz" => "--slip-noise-cutoff-Hz",
            "force_filter_hz" => "--force-filter-Hz",
            "sample_rate_hz" => "--sample-rate-Hz",
            _ => "--profile",
        };
        bail!("{option}: {field}: {e}");
    }
    if overridden {
        p.name = format!("{} with overrides", p.name);
    }
    Ok(p)
}

/// The effects of `--effect` and `--random-forms` (forms chosen, parameters not drawn).
pub fn effects(args: &RigArgs) -> Result<Effects> {
    let parsed = Effects::parse(&args.effects).map_err(|e| anyhow!("--effect: {e}"))?;
    let Some(pool) = &args.random_forms else {
        return Ok(parsed);
    };
    let mut out = parsed;
    match pool.trim() {
        "tuning" => out.random_forms(args.seed, FormPool::Tuning),
        "any" => out.random_forms(args.seed, FormPool::Any),
        "held_out" => out.held_out_forms(),
        other => bail!("--random-forms: {other:?} is not a pool (tuning, any, held_out)"),
    }
    // Effects given with an explicit @FORM keep it.
    for spec in args.effects.iter().filter(|s| s.contains('@')) {
        let name = spec.split(['=', '@']).next().unwrap_or("").trim();
        if let Some(effect) = RigEffect::from_name(name) {
            out.set_form(effect, parsed.form(effect))
                .map_err(|e| anyhow!("--effect: {e}"))?;
        }
    }
    Ok(out)
}

/// The rig configuration of the arguments (checked).
pub fn config(args: &RigArgs) -> Result<RigConfig> {
    let effects = effects(args)?;
    if !(1..=100).contains(&args.repeats) {
        bail!("--repeats: {} is not in [1, 100]", args.repeats);
    }
    let profile = profile(args)?;
    Ok(profile.apply(RigConfig {
        seed: args.seed,
        effects,
        drive: args.drive,
        repeats: args.repeats,
        ..RigConfig::default()
    }))
}

/// Runs `qualityrail rig`.
pub fn run(args: &RigArgs) -> Result<()> {
    let config = config(args)?;
    let profile_name = profile(args)?.name;
    let (truth_params, truth_name) = match &args.truth {
        Some(path) => (load_params(path)?, path.display().to_string()),
        None => (
            Params::default_tyre(),
            "data/default.toml (built in)".to_string(),
        ),
    };
    let truth =
        Truth::drawn(truth_params, config.effects, config.seed).context("the truth parameters")?;
    let specs = test_matrix();
    let bar = progress::bar(specs.len(), "simulating scenarios");
    let (mut runs, mut raw_runs) = (Vec::new(), Vec::new());
    for spec in &specs {
        if args.raw.is_some() {
            let (r, w) = rig::simulate_scenario_with_raw(&truth, &config, spec);
            runs.extend(r);
            raw_runs.extend(w);
        } else {
            runs.extend(rig::simulate_scenario(&truth, &config, spec));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let first = args
        .out
        .as_ref()
        .or(args.raw.as_ref())
        .expect("clap requires one");
    let campaign = Campaign {
        source: first.display().to_string(),
        runs,
        scenario_column: true,
        ..Default::default()
    };
    let spinner = progress::spinner("writing campaign");
    if let Some(out) = &args.out {
        write_atomically(out, |w| Ok(write_campaign(w, &campaign)?))?;
    }
    if let Some(path) = &args.raw {
        let raw = RawCampaign {
            source: path.display().to_string(),
            runs: raw_runs,
            scenario_column: true,
        };
        write_atomically(path, |w| Ok(write_raw(w, &raw)?))?;
    }
    spinner.finish_and_clear();
    print!(
        "{}",
        summary(&campaign, &config, &truth_name, specs.len(), &profile_name)
    );
    if let Some(path) = &args.raw {
        print!("{}", raw_summary(path, &config, &specs));
    }
    Ok(())
}

/// The lines printed about the raw channels written to `path`: the wheel speed's noise
/// and the true rolling radius of every scenario whose radius differs from the wheel's.
pub fn raw_summary(path: &std::path::Path, config: &RigConfig, specs: &[ScenarioSpec]) -> String {
    let m = &config.measurement;
    let noise = if m.slip_noise == 0.0 {
        "no encoder noise".to_string()
    } else {
        format!(
            "encoder noise {} x V/R rad/s RMS (slip noise {})",
            m.slip_noise, m.slip_noise
        )
    };
    let mut out = format!(
        "raw channels: {} (wheel_speed_radps in place of slip; {noise})\n",
        path.display()
    );
    let differs: Vec<String> = specs
        .iter()
        .map(|s| (s, rig::raw_radius_m(config, &s.name)))
        .filter(|(_, r)| *r != config.wheel.radius_m)
        .map(|(s, r)| format!("  {:<24} {r:.6} m\n", s.name))
        .collect();
    if differs.is_empty() {
        out.push_str(&format!(
            "  true rolling radius {} m in every scenario\n",
            config.wheel.radius_m
        ));
    } else {
        out.push_str("  true rolling radius R/(1 + eps) per scenario:\n");
        out.extend(differs);
    }
    out
}

/// The text printed after a campaign was written; `profile` names the measurement
/// profile in use (as the user chose it).
pub fn summary(
    campaign: &Campaign,
    config: &RigConfig,
    truth: &str,
    scenarios: usize,
    profile: &str,
) -> String {
    let measurement = Profile {
        name: profile.to_string(),
        ..Profile::of(config)
    };
    let mut out = format!(
        "{}: {scenarios} scenarios, {} runs, {} samples (seed {})\n\
         rig: {} Hz, force noise {} N RMS, wheel R = {} m, J = {} kg·m², {} repeats{}\n\
         {}truth: {truth}\n",
        campaign.source,
        campaign.runs.len(),
        campaign.samples(),
        config.seed,
        config.sample_rate_hz,
        config.force_noise_n,
        config.wheel.radius_m,
        config.wheel.inertia_kg_m2,
        config.repeats,
        if config.drive {
            ", braking and driving runs"
        } else {
            ", braking runs"
        },
        measurement.describe(),
    );
    let active = config.effects.active_all();
    if active.is_empty() {
        out.push_str("effects: none (clean campaign)\n");
    }
    let drawn = config.effects.drawn(config.seed);
    for (effect, level) in active {
        let note = if effect.in_library() {
            ""
        } else {
            " [not in the diagnosis library]"
        };
        let meaning = if drawn.form(effect).is_default() {
            format!(" (level 1: {})", effect.meaning())
        } else {
            String::new()
        };
        out.push_str(&format!(
            "effect: {} = {level}{meaning}{note}\n  form {}\n",
            effect.name(),
            drawn.describe(effect)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use qualityrail_campaign::effects::Form;
    use qualityrail_campaign::rig::{Decimation, RampShape};

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        rig: RigArgs,
    }

    fn args(extra: &[&str]) -> RigArgs {
        let mut all = vec!["qualityrail", "--out", "c.csv"];
        all.extend_from_slice(extra);
        Cli::try_parse_from(all).unwrap().rig
    }

    #[test]
    fn default_is_the_exact_rig() {
        assert_eq!(config(&args(&[])).unwrap(), RigConfig::default());
        assert_eq!(profile(&args(&[])).unwrap().name, "exact");
    }

    #[test]
    fn profile_and_overrides() {
        let c = config(&args(&["--profile", "realistic"])).unwrap();
        assert_eq!(c.sample_rate_hz, 200.0);
        assert_eq!(c.measurement, Profile::realistic().measurement);
        let a = args(&[
            "--profile",
            "harsh",
            "--skew-ms",
            "-3",
            "--rig",
            "torque",
            "--noise-N",
            "10",
            "--slip-noise-cutoff-Hz",
            "0",
            "--ramp-shapes",
            "linear,s_curve",
            "--sample-rate-Hz",
            "1000",
            "--slip-noise",
            "0.001",
            "--load-noise",
            "0",
            "--speed-noise",
            "0.001",
            "--force-noise-rel",
            "0.002",
            "--slip-offset",
            "0",
            "--form-deviation",
            "0.001",
        ]);
        let c = config(&a).unwrap();
        let m = &c.measurement;
        assert_eq!((c.sample_rate_hz, c.force_noise_n), (1000.0, 10.0));
        assert_eq!(m.skew_s, -0.003);
        assert_eq!(m.slip_prescribed_share, 0.0);
        assert_eq!(m.slip_noise_cutoff_hz, None);
        assert_eq!(m.ramp_shapes, [RampShape::Linear, RampShape::SCurve]);
        assert_eq!(m.decimation, Decimation::MovingAverage);
        assert_eq!(
            (m.slip_noise, m.load_noise, m.speed_noise),
            (0.001, 0.0, 0.001)
        );
        assert_eq!(
            (m.force_noise_rel, m.slip_offset, m.form_deviation),
            (0.002, 0.0, 0.001)
        );
        assert_eq!(profile(&a).unwrap().name, "harsh with overrides");
    }

    #[test]
    fn bad_options_name_the_option() {
        for (extra, want) in [
            (
                vec!["--slip-noise", "0.01"],
                "--slip-noise: 0.01 is not in [0, 0.005]",
            ),
            (vec!["--skew-ms", "11"], "--skew-ms: 11 is not in [-10, 10]"),
            (
                vec!["--sample-rate-Hz", "20"],
                "--sample-rate-Hz: 20 is not in [100, 1000]",
            ),
            (
                vec!["--force-noise-rel", "0.2"],
                "--force-noise-rel: 0.2 is not in [0, 0.01]",
            ),
            (
                vec!["--slip-offset=-0.001"],
                "--slip-offset: -0.001 is not in [0, 0.002]",
            ),
            (
                vec!["--form-deviation", "0.05"],
                "--form-deviation: 0.05 is not in [0, 0.005]",
            ),
            (
                vec!["--load-noise", "1"],
                "--load-noise: 1 is not in [0, 0.005]",
            ),
            (
                vec!["--speed-noise", "NaN"],
                "--speed-noise: NaN is not in [0, 0.005]",
            ),
            (
                vec!["--rig", "roller"],
                "--rig: \"roller\" is not a rig type",
            ),
            (
                vec!["--profile", "soft"],
                "--profile: soft: not a profile name",
            ),
            (
                vec!["--slip-noise-cutoff-Hz", "400"],
                "--slip-noise-cutoff-Hz: slip_noise_cutoff_hz: 400 Hz",
            ),
            (
                vec!["--noise-N=-5"],
                "--noise-N: -5 is not a noise level >= 0 N",
            ),
            (
                vec!["--force-filter-Hz", "5"],
                "--force-filter-Hz: force_filter_hz: 5 Hz is not in [10, 500] Hz",
            ),
        ] {
            let e = config(&args(&extra)).unwrap_err().to_string();
            assert!(e.starts_with(want), "{extra:?}: {e}");
        }
    }

    #[test]
    fn effect_forms_on_the_command_line() {
        let c = config(&args(&[
            "--effect",
            "judder=0.5@random_frequency",
            "--effect",
            "channel_delay",
        ]))
        .unwrap();
        assert_eq!(c.effects.level(RigEffect::Judder), 0.5);
        assert_eq!(
            c.effects.form(RigEffect::Judder),
            Form::JudderRandomFrequency
        );
        assert_eq!(c.effects.level(RigEffect::ChannelDelay), 1.0);
        let e = config(&args(&["--effect", "judder@wobbly"]))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "--effect: effect 'judder@wobbly': unknown form 'wobbly' of judder (valid: \
             narrow_18hz, random_frequency, late_onset, gaussian, speed_tuned (held out))"
        );
        // Random forms: explicit forms kept, the rest drawn, never held out.
        for seed in ["1", "2", "3", "4"] {
            let c = config(&args(&[
                "--seed",
                seed,
                "--random-forms",
                "tuning",
                "--effect",
                "thermal@exp_glazing",
            ]))
            .unwrap();
            assert_eq!(c.effects.form(RigEffect::Thermal), Form::ThermalExp);
            assert!(RigEffect::ALL
                .iter()
                .all(|&x| !c.effects.form(x).is_held_out()));
        }
        let c = config(&args(&["--random-forms", "held_out"])).unwrap();
        assert_eq!(c.effects.form(RigEffect::Asymmetry), Form::AsymmetryY2);
        let e = config(&args(&["--random-forms", "some"]))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--random-forms: \"some\" is not a pool"),
            "{e}"
        );
        // The summary prints the form and its drawn parameters.
        let campaign = Campaign {
            source: "c.csv".into(),
            runs: vec![],
            scenario_column: true,
            ..Default::default()
        };
        let c = config(&args(&[
            "--effect",
            "judder@speed_tuned",
            "--effect",
            "thermal",
            "--effect",
            "channel_delay",
        ]))
        .unwrap();
        let text = summary(&campaign, &c, "t", 20, "exact");
        assert!(
            text.contains(
                "effect: judder = 1\n  form judder@speed_tuned (held out): amplitude = 0.0"
            ),
            "{text}"
        );
        assert!(text.contains("f0 = "), "{text}");
        assert!(
            text.contains("effect: thermal = 1 (level 1: friction"),
            "{text}"
        );
        assert!(
            text.contains("form thermal@exp_glazing (default): energy = 2000000 J"),
            "{text}"
        );
        assert!(
            text.contains("effect: channel_delay = 1 (level 1: the force column")
                && text.contains("earlier (drawn per campaign))\n  form channel_delay@constant (default): delay = 0.0"),
            "{text}"
        );
    }

    #[test]
    fn profile_files_in_data_profiles_match_the_built_in_ones() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/profiles");
        for name in Profile::NAMES {
            let path = dir.join(format!("{name}.toml"));
            let p = Profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(p, Profile::named(name).unwrap(), "{}", path.display());
        }
    }

    #[test]
    fn every_profile_file_in_data_profiles_loads_under_its_own_name() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/profiles");
        let mut names = Vec::new();
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let p = Profile::load(&path).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(
                    Some(p.name.as_str()),
                    path.file_stem().and_then(|s| s.to_str()),
                    "{}",
                    path.display()
                );
                names.push(p.name);
            }
        }
        for name in [
            "issue10-like",
            "recorder-fast",
            "recorder-slow",
            "recorder-mid",
            "recorder-daq",
        ] {
            assert!(
                names.iter().any(|n| n == name),
                "{name} missing from {}",
                dir.display()
            );
        }
    }
}
