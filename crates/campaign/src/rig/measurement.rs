//! How the virtual rig's recorder measures: channel noise, time skew, rolling-radius
//! error, decimation with an anti-alias filter, a small model-form deviation of the
//! truth curve, the rig type (torque-ramped or slip-prescribed) and the ramp shapes.
//!
//! A [`Profile`] is the whole recorder: the recorded sample rate and the constant force
//! noise (kept in [`RigConfig`](super::RigConfig) as `sample_rate_hz` and `force_noise_n`,
//! where the rest of the workspace reads them) plus a [`Measurement`]. Three profiles are
//! built in ([`Profile::named`]): `exact` (today's rig, bit for bit), `realistic` and
//! `harsh`; a TOML file may give every field ([`Profile::parse`], [`Profile::load`]). All
//! profiles are synthetic assumptions, not measured properties of a real rig.
//!
//! The recorded channels (see [`super::simulate_run`]), from the rig's fine internal
//! signal (integrated at an integer multiple k of the recorded rate, ≥ 2 kHz):
//! - force: the truth's force (with the form deviation), filtered and decimated, plus
//!   Gaussian noise of RMS √(force_noise_n² + (force_noise_rel·Fz)²), Fz the run's load;
//! - slip: the wheel's slip shifted by `skew_s` (interpolated in the fine signal),
//!   filtered and decimated, then `(1 + ε)(1 + s) − 1` with the scenario's radius error ε,
//!   plus noise of RMS `slip_noise` (white, or first-order low-passed);
//! - load and speed: the nominal values × (1 + relative white noise).
//!
//! Noise RMS values are those of the recorded samples (after the filter). The noise is
//! drawn from a stream of its own, so switching noise off changes nothing else.

use std::fmt;
use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{mix, run_seed};

/// Salt of the programme stream (rig type per run, ramp shape per braking).
pub(super) const PROGRAMME_SALT: u64 = 0x5052_4f47_5241_4d4d;
/// Salt of the measurement-noise stream.
pub(super) const NOISE_SALT: u64 = 0x4e4f_4953_4500_0001;
/// Salt of the per-scenario slip offset.
const OFFSET_SALT: u64 = 0x4f46_4653_4554_0002;
/// Salt of the per-campaign form deviation.
const FORM_SALT: u64 = 0x464f_524d_0000_0003;
/// Salt of the load channel's slow drift (its own stream, so the other draws are today's).
pub(super) const LOAD_DRIFT_SALT: u64 = 0x4c44_5249_4654_0004;

/// Correlation time of the load channel's slow drift (s): a first-order (Ornstein–
/// Uhlenbeck) wander, about 0.05 Hz, slower than a braking and faster than a run.
pub const LOAD_DRIFT_TAU_S: f64 = 3.0;

/// Smallest internal (integration) rate of the rig (Hz).
pub const MIN_INTERNAL_RATE_HZ: f64 = 2000.0;

/// Shape of a torque (or slip) ramp from 0 to its maximum: the fraction f(u) of the
/// maximum at the ramp's time fraction u ∈ [0, 1], f(0) = 0, f(1) = 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RampShape {
    /// f = u (today's rig).
    Linear,
    /// f = u² (slow start, fast end).
    Convex,
    /// f = √u (fast start, slow end).
    Concave,
    /// f = 3u² − 2u³ (smoothstep: slow at both ends).
    SCurve,
}

impl RampShape {
    /// Every shape.
    pub const ALL: [RampShape; 4] = [
        RampShape::Linear,
        RampShape::Convex,
        RampShape::Concave,
        RampShape::SCurve,
    ];

    /// The name in profile files and on the command line: `linear`, `convex`, `concave`,
    /// `s_curve`.
    pub fn name(self) -> &'static str {
        match self {
            RampShape::Linear => "linear",
            RampShape::Convex => "convex",
            RampShape::Concave => "concave",
            RampShape::SCurve => "s_curve",
        }
    }

    /// The shape called `name` (as [`RampShape::name`]).
    pub fn from_name(name: &str) -> Option<RampShape> {
        RampShape::ALL.into_iter().find(|s| s.name() == name.trim())
    }

    /// The fraction of the maximum (1) at the ramp's time fraction `u` (1, clamped to
    /// [0, 1]).
    pub fn fraction(self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self {
            RampShape::Linear => u,
            RampShape::Convex => u * u,
            RampShape::Concave => u.sqrt(),
            RampShape::SCurve => u * u * (3.0 - 2.0 * u),
        }
    }
}

/// How the recorder turns the rig's fine internal signal into recorded samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decimation {
    /// Point samples of the internal state at the recorded instants, no filter (today's
    /// rig).
    Point,
    /// Anti-alias filter, then every k-th sample: a boxcar (moving average) exactly one
    /// recorded period wide, centred on the sample instant (zero phase; the half-period
    /// delay of a real averaging ADC is common to all channels and changes no slip–force
    /// relation). Its first zero is at the recorded rate; at 0.4 × the rate it passes
    /// 76 % of the amplitude.
    MovingAverage,
    /// A causal anti-alias filter, then point samples: a second-order Butterworth low-pass
    /// at a quarter of the recorded rate ([`Decimation::butterworth_cutoff_hz`]) on every
    /// channel, as the analogue filter before a sampling ADC. It delays every channel alike
    /// (by √2/(2π·fc) at low frequencies: 4.5 ms at 200 Hz), so the slip–force relation
    /// keeps no skew from it; what it changes is the fast transients (lock-up, release),
    /// where the curve of the filtered slip is not the filtered force.
    Butterworth,
}

impl Decimation {
    /// The name in profile files and on the command line: `point`, `moving_average`.
    pub fn name(self) -> &'static str {
        match self {
            Decimation::Point => "point",
            Decimation::MovingAverage => "moving_average",
            Decimation::Butterworth => "butterworth",
        }
    }

    /// The cut-off (Hz) of [`Decimation::Butterworth`] at the recorded rate `rate_hz`
    /// (Hz): a quarter of it, half the Nyquist frequency.
    pub fn butterworth_cutoff_hz(rate_hz: f64) -> f64 {
        0.25 * rate_hz
    }

    /// The decimation called `name` (as [`Decimation::name`]).
    pub fn from_name(name: &str) -> Option<Decimation> {
        [
            Decimation::Point,
            Decimation::MovingAverage,
            Decimation::Butterworth,
        ]
        .into_iter()
        .find(|d| d.name() == name.trim())
    }
}

/// How the recorder measures, apart from the recorded sample rate and the constant force
/// noise (those are [`RigConfig::sample_rate_hz`](super::RigConfig::sample_rate_hz) and
/// [`RigConfig::force_noise_n`](super::RigConfig::force_noise_n)).
/// [`Measurement::default`] is today's rig (the `exact` profile): nothing but those two.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// RMS of the slip channel's additive noise (1, absolute), 0–0.005.
    pub slip_noise: f64,
    /// Cut-off of the slip noise (Hz): `None` = white; `Some(fc)` = first-order low-passed
    /// (AR(1) at the recorded rate), scaled to the same RMS; 0 < fc ≤ half the recorded rate.
    pub slip_noise_cutoff_hz: Option<f64>,
    /// RMS of the speed channel's white noise, relative to the speed (1), 0–0.005.
    pub speed_noise: f64,
    /// RMS of the load channel's white noise, relative to the load (1), 0–0.005.
    pub load_noise: f64,
    /// RMS of the load channel's slow drift, relative to the load (1), 0–0.01: a
    /// first-order wander of correlation time [`LOAD_DRIFT_TAU_S`] per run, drawn from its
    /// stationary distribution at the start (an amplifier's zero or gain creeping). The
    /// true load does not move with it, so the model force computed from the recorded
    /// load is off by μ·Fz times the drift while the wheel carries force.
    pub load_drift: f64,
    /// RMS of the load-proportional force noise as a fraction of the run's vertical load
    /// (1), 0–0.01; adds in variance to the constant `force_noise_n`.
    pub force_noise_rel: f64,
    /// Anti-alias filter and decimation of the recorder.
    pub decimation: Decimation,
    /// Cut-off (Hz) of a first-order causal low-pass on the force channel alone (the load
    /// cell's amplifier), before the anti-alias filter: `None` = none; 10–500 Hz. It lags
    /// the force behind the slip by 1/(2π·fc) at low frequencies (3.2 ms at 50 Hz): a
    /// recording lag that no tyre effect causes.
    pub force_filter_hz: Option<f64>,
    /// Time skew of the slip, load and speed channels against the force channel (s),
    /// |skew| ≤ 0.010: positive = those channels are recorded late (the slip recorded at
    /// t is the wheel's slip at t − skew).
    pub skew_s: f64,
    /// Half-width of the rolling-radius error ε (1), ≤ 0.002: each scenario draws ε
    /// uniformly in ±`slip_offset` from the seed; recorded slip = (1 + ε)(1 + s) − 1.
    pub slip_offset: f64,
    /// Largest model-form deviation of the truth curve as a fraction of the peak force
    /// y1·Fz (1), ≤ 0.005; its shape is drawn per campaign seed ([`FormDeviation`]).
    pub form_deviation: f64,
    /// Fraction of the runs made on a slip-prescribed rig (1), 0–1, drawn per run: 0 =
    /// every run torque-ramped (today), 1 = every run slip-prescribed.
    pub slip_prescribed_share: f64,
    /// Ramp shapes; each braking draws one uniformly (no draw when there is one).
    pub ramp_shapes: Vec<RampShape>,
}

impl Default for Measurement {
    /// Today's rig: no slip, speed or load noise, no relative force noise, point samples,
    /// no skew, no slip offset, no form deviation, torque-ramped, linear ramps.
    fn default() -> Self {
        Measurement {
            slip_noise: 0.0,
            slip_noise_cutoff_hz: None,
            speed_noise: 0.0,
            load_noise: 0.0,
            load_drift: 0.0,
            force_noise_rel: 0.0,
            decimation: Decimation::Point,
            force_filter_hz: None,
            skew_s: 0.0,
            slip_offset: 0.0,
            form_deviation: 0.0,
            slip_prescribed_share: 0.0,
            ramp_shapes: vec![RampShape::Linear],
        }
    }
}

impl Measurement {
    /// The same recorder without noise (slip, speed, load and relative force noise and the
    /// load drift 0):
    /// skew, filter, decimation, slip offset, form deviation, rig type and ramp shapes
    /// kept. With the constant force noise also set to 0 this is the bench's oracle.
    pub fn without_noise(&self) -> Measurement {
        Measurement {
            slip_noise: 0.0,
            speed_noise: 0.0,
            load_noise: 0.0,
            load_drift: 0.0,
            force_noise_rel: 0.0,
            ..self.clone()
        }
    }

    /// The rolling-radius error ε (1) of scenario `scenario` with campaign seed `seed`:
    /// uniform in ±`slip_offset`, 0 when `slip_offset` is 0.
    pub fn slip_offset_for(&self, seed: u64, scenario: &str) -> f64 {
        if self.slip_offset == 0.0 {
            return 0.0;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(mix(run_seed(seed, scenario) ^ OFFSET_SALT));
        self.slip_offset * (2.0 * rng.random::<f64>() - 1.0)
    }

    /// The form deviation of campaign seed `seed`.
    pub fn form(&self, seed: u64) -> FormDeviation {
        FormDeviation::new(self.form_deviation, seed)
    }

    /// Integration sub-steps per recorded sample at `sample_rate_hz` (Hz) with the rig's
    /// `substeps` (1): max(substeps, ⌈2 kHz / rate⌉), so the internal rate is an integer
    /// multiple of the recorded rate and ≥ 2 kHz (500 Hz × 8 = 4 kHz as today).
    pub fn fine_substeps(sample_rate_hz: f64, substeps: usize) -> usize {
        let needed = (MIN_INTERNAL_RATE_HZ / sample_rate_hz).ceil();
        let needed = if needed.is_finite() && needed >= 1.0 {
            needed as usize
        } else {
            1
        };
        substeps.max(needed).max(1)
    }
}

/// A smooth model-form deviation of the truth curve, added to the truth's force:
/// δ(s) = dev·y1·Fz·c·Σₖ aₖ·sin(kπ·min(|s|, 1))·sign(s), k = 1, 2, 3, with the aₖ drawn
/// uniformly in [−1, 1] per campaign seed and c normalising max |Σ| to 1, so
/// max |δ| = dev·y1·Fz; δ = 0 at s = 0 and at lock (|s| = 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FormDeviation {
    /// dev: largest deviation as a fraction of the peak force y1·Fz (1).
    pub amplitude: f64,
    /// c·aₖ, normalised (1).
    pub coefficients: [f64; 3],
}

impl FormDeviation {
    /// The deviation of relative size `amplitude` (1) whose shape is drawn from `seed`.
    pub fn new(amplitude: f64, seed: u64) -> FormDeviation {
        let mut rng = ChaCha8Rng::seed_from_u64(mix(seed ^ FORM_SALT));
        let mut a = [0.0; 3];
        for v in &mut a {
            *v = 2.0 * rng.random::<f64>() - 1.0;
        }
        let shape = |u: f64, a: &[f64; 3]| {
            a.iter()
                .enumerate()
                .map(|(k, ak)| ak * ((k + 1) as f64 * std::f64::consts::PI * u).sin())
                .sum::<f64>()
        };
        let peak = (0..=4000)
            .map(|i| shape(i as f64 / 4000.0, &a).abs())
            .fold(0.0, f64::max);
        if peak > 1e-9 {
            for v in &mut a {
                *v /= peak;
            }
        } else {
            a = [1.0, 0.0, 0.0];
        }
        FormDeviation {
            amplitude,
            coefficients: a,
        }
    }

    /// Whether the deviation is zero everywhere.
    pub fn is_zero(&self) -> bool {
        self.amplitude == 0.0
    }

    /// δ (N) at slip `slip` (1), peak friction `y1` (1) and vertical load `load_n` (N).
    pub fn delta_n(&self, slip: f64, y1: f64, load_n: f64) -> f64 {
        if self.amplitude == 0.0 || slip == 0.0 {
            return 0.0;
        }
        let u = slip.abs().min(1.0);
        let sum: f64 = self
            .coefficients
            .iter()
            .enumerate()
            .map(|(k, ak)| ak * ((k + 1) as f64 * std::f64::consts::PI * u).sin())
            .sum();
        self.amplitude * y1 * load_n * sum * slip.signum()
    }
}

/// The whole recorder: what a profile name or file gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// The profile's name (`exact`, `realistic`, `harsh`, or the file's `name` / path).
    pub name: String,
    /// Recorded sample rate (Hz), 100–1000.
    pub sample_rate_hz: f64,
    /// Constant RMS of the force noise (N), 0–1000.
    pub force_noise_n: f64,
    /// Everything else.
    pub measurement: Measurement,
}

/// A rejected profile. Displays as `source:line: field: message` (parts left out where
/// unknown), e.g. `p.toml:4: slip_noise: 0.02 is not in [0, 0.005]`.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileError {
    /// The file (path as given), or `profile` in memory.
    pub source: String,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// The field, where there is one.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ProfileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": {}", self.field)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ProfileError {}

/// A profile file: every field optional (default: the `base` profile's, or `exact`'s).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProfileFile {
    name: Option<String>,
    base: Option<String>,
    sample_rate_hz: Option<f64>,
    force_noise_n: Option<f64>,
    force_noise_rel: Option<f64>,
    slip_noise: Option<f64>,
    slip_noise_cutoff_hz: Option<f64>,
    speed_noise: Option<f64>,
    load_noise: Option<f64>,
    load_drift: Option<f64>,
    skew_s: Option<f64>,
    slip_offset: Option<f64>,
    form_deviation: Option<f64>,
    decimation: Option<String>,
    force_filter_hz: Option<f64>,
    slip_prescribed_share: Option<f64>,
    ramp_shapes: Option<Vec<String>>,
}

/// The inclusive range of each numeric field (for messages and checks).
pub const RANGES: [(&str, f64, f64); 13] = [
    ("sample_rate_hz", 100.0, 1000.0),
    ("force_noise_n", 0.0, 1000.0),
    ("force_noise_rel", 0.0, 0.01),
    ("slip_noise", 0.0, 0.005),
    ("speed_noise", 0.0, 0.005),
    ("load_noise", 0.0, 0.005),
    ("load_drift", 0.0, 0.01),
    ("skew_s", -0.010, 0.010),
    ("slip_offset", 0.0, 0.002),
    ("form_deviation", 0.0, 0.005),
    ("slip_prescribed_share", 0.0, 1.0),
    ("slip_noise_cutoff_hz", 0.0, 500.0),
    ("force_filter_hz", 0.0, 500.0),
];

/// The lowest cut-off (Hz) of the force channel's filter: below it the filter would be
/// a lag of over 16 ms, not a recorder.
pub const FORCE_FILTER_MIN_HZ: f64 = 10.0;

/// The inclusive range (lo, hi) of the numeric field `field`.
pub fn range_of(field: &str) -> Option<(f64, f64)> {
    RANGES
        .iter()
        .find(|(f, _, _)| *f == field)
        .map(|&(_, lo, hi)| (lo, hi))
}

/// Checks `value` of field `field` against [`RANGES`]: `Err(message)` if outside or not
/// finite.
pub fn check_value(field: &str, value: f64) -> Result<(), String> {
    let (lo, hi) = range_of(field).unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(format!("{value} is not in [{lo}, {hi}]"))
    }
}

/// The 1-based line of the first `key = …` of a flat TOML text.
fn line_of_key(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

impl Profile {
    /// The built-in profile names.
    pub const NAMES: [&'static str; 3] = ["exact", "realistic", "harsh"];

    /// `exact`: today's rig — 500 Hz point samples, 50 N white force noise, nothing else.
    pub fn exact() -> Profile {
        Profile {
            name: "exact".to_string(),
            sample_rate_hz: 500.0,
            force_noise_n: 50.0,
            measurement: Measurement::default(),
        }
    }

    /// `realistic`: slip noise 0.003 white, load 0.3 %, speed 0.2 %, force 0.6 % of Fz,
    /// 200 Hz with a moving-average anti-alias filter, slip skew 2 ms, ε in ±0.001 per
    /// scenario, form deviation 0.3 % of the peak, torque ramps linear/convex/concave.
    pub fn realistic() -> Profile {
        Profile {
            name: "realistic".to_string(),
            sample_rate_hz: 200.0,
            force_noise_n: 0.0,
            measurement: Measurement {
                slip_noise: 0.003,
                slip_noise_cutoff_hz: None,
                speed_noise: 0.002,
                load_noise: 0.003,
                load_drift: 0.0,
                force_noise_rel: 0.006,
                decimation: Decimation::MovingAverage,
                force_filter_hz: None,
                skew_s: 0.002,
                slip_offset: 0.001,
                form_deviation: 0.003,
                slip_prescribed_share: 0.0,
                ramp_shapes: vec![RampShape::Linear, RampShape::Convex, RampShape::Concave],
            },
        }
    }

    /// `harsh`: slip noise 0.005 low-passed at 30 Hz, load and speed 0.5 %, force 1 % of
    /// Fz + 30 N, 100 Hz with a moving-average filter, skew 8 ms, ε in ±0.002, form
    /// deviation 0.5 %, half the runs slip-prescribed, all ramp shapes.
    pub fn harsh() -> Profile {
        Profile {
            name: "harsh".to_string(),
            sample_rate_hz: 100.0,
            force_noise_n: 30.0,
            measurement: Measurement {
                slip_noise: 0.005,
                slip_noise_cutoff_hz: Some(30.0),
                speed_noise: 0.005,
                load_noise: 0.005,
                load_drift: 0.0,
                force_noise_rel: 0.01,
                decimation: Decimation::MovingAverage,
                force_filter_hz: None,
                skew_s: 0.008,
                slip_offset: 0.002,
                form_deviation: 0.005,
                slip_prescribed_share: 0.5,
                ramp_shapes: RampShape::ALL.to_vec(),
            },
        }
    }

    /// The built-in profile `name` (`exact`, `realistic`, `harsh`).
    pub fn named(name: &str) -> Option<Profile> {
        match name.trim() {
            "exact" => Some(Profile::exact()),
            "realistic" => Some(Profile::realistic()),
            "harsh" => Some(Profile::harsh()),
            _ => None,
        }
    }

    /// A built-in name, or else the path of a profile file.
    pub fn resolve(name_or_path: &str) -> Result<Profile, ProfileError> {
        match Profile::named(name_or_path) {
            Some(p) => Ok(p),
            None if name_or_path.ends_with(".toml") || Path::new(name_or_path).exists() => {
                Profile::load(Path::new(name_or_path))
            }
            None => Err(ProfileError {
                source: name_or_path.to_string(),
                line: None,
                field: String::new(),
                message: format!(
                    "not a profile name ({}) nor a profile file (FILE.toml)",
                    Profile::NAMES.join(", ")
                ),
            }),
        }
    }

    /// Reads the profile file at `path`.
    pub fn load(path: &Path) -> Result<Profile, ProfileError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ProfileError {
            source: source.clone(),
            line: None,
            field: String::new(),
            message: format!("cannot read: {e}"),
        })?;
        Profile::parse(&text, &source)
    }

    /// Parses a profile file's `text` (TOML; `source` names it in errors). Every field is
    /// optional and defaults to the `base` profile's (`exact` without `base`).
    pub fn parse(text: &str, source: &str) -> Result<Profile, ProfileError> {
        let err = |field: &str, message: String| ProfileError {
            source: source.to_string(),
            line: if field.is_empty() {
                None
            } else {
                line_of_key(text, field)
            },
            field: field.to_string(),
            message,
        };
        let file: ProfileFile = toml::from_str(text).map_err(|e| {
            let msg = e.message().trim().replace('\n', "; ");
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            let quoted: Vec<&str> = msg.split('`').skip(1).step_by(2).collect();
            let field = match (msg.starts_with("unknown field"), quoted.first(), line) {
                (true, Some(q), _) => q.to_string(),
                (_, _, Some(l)) => text
                    .lines()
                    .nth(l - 1)
                    .and_then(|t| t.split_once('='))
                    .map(|(k, _)| k.trim().to_string())
                    .unwrap_or_default(),
                _ => String::new(),
            };
            ProfileError {
                source: source.to_string(),
                line,
                field,
                message: msg,
            }
        })?;
        let mut p = match &file.base {
            None => Profile::exact(),
            Some(b) => Profile::named(b).ok_or_else(|| {
                err(
                    "base",
                    format!(
                        "unknown profile {b:?} (valid: {})",
                        Profile::NAMES.join(", ")
                    ),
                )
            })?,
        };
        p.name = file.name.clone().unwrap_or_else(|| source.to_string());
        let m = &mut p.measurement;
        let set = |field: &str, v: Option<f64>, slot: &mut f64| -> Result<(), ProfileError> {
            if let Some(v) = v {
                check_value(field, v).map_err(|e| err(field, e))?;
                *slot = v;
            }
            Ok(())
        };
        set("sample_rate_hz", file.sample_rate_hz, &mut p.sample_rate_hz)?;
        set("force_noise_n", file.force_noise_n, &mut p.force_noise_n)?;
        set(
            "force_noise_rel",
            file.force_noise_rel,
            &mut m.force_noise_rel,
        )?;
        set("slip_noise", file.slip_noise, &mut m.slip_noise)?;
        set("speed_noise", file.speed_noise, &mut m.speed_noise)?;
        set("load_noise", file.load_noise, &mut m.load_noise)?;
        set("load_drift", file.load_drift, &mut m.load_drift)?;
        set("skew_s", file.skew_s, &mut m.skew_s)?;
        set("slip_offset", file.slip_offset, &mut m.slip_offset)?;
        set("form_deviation", file.form_deviation, &mut m.form_deviation)?;
        set(
            "slip_prescribed_share",
            file.slip_prescribed_share,
            &mut m.slip_prescribed_share,
        )?;
        if let Some(fc) = file.slip_noise_cutoff_hz {
            check_value("slip_noise_cutoff_hz", fc).map_err(|e| err("slip_noise_cutoff_hz", e))?;
            m.slip_noise_cutoff_hz = (fc > 0.0).then_some(fc);
        }
        if let Some(d) = &file.decimation {
            m.decimation = Decimation::from_name(d).ok_or_else(|| {
                err(
                    "decimation",
                    format!("unknown decimation {d:?} (valid: point, moving_average, butterworth)"),
                )
            })?;
        }
        if let Some(fc) = file.force_filter_hz {
            check_value("force_filter_hz", fc).map_err(|e| err("force_filter_hz", e))?;
            m.force_filter_hz = (fc > 0.0).then_some(fc);
        }
        if let Some(shapes) = &file.ramp_shapes {
            m.ramp_shapes = parse_shapes(shapes).map_err(|e| err("ramp_shapes", e))?;
        }
        p.check().map_err(|(field, e)| err(field, e))?;
        Ok(p)
    }

    /// Checks every field: `Err((field, message))` for the first one out of range.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let m = &self.measurement;
        for (field, v) in [
            ("sample_rate_hz", self.sample_rate_hz),
            ("force_noise_n", self.force_noise_n),
            ("force_noise_rel", m.force_noise_rel),
            ("slip_noise", m.slip_noise),
            ("speed_noise", m.speed_noise),
            ("load_noise", m.load_noise),
            ("load_drift", m.load_drift),
            ("skew_s", m.skew_s),
            ("slip_offset", m.slip_offset),
            ("form_deviation", m.form_deviation),
            ("slip_prescribed_share", m.slip_prescribed_share),
        ] {
            check_value(field, v).map_err(|e| (field, e))?;
        }
        if let Some(fc) = m.slip_noise_cutoff_hz {
            if !(fc.is_finite() && fc > 0.0 && fc <= 0.5 * self.sample_rate_hz) {
                return Err((
                    "slip_noise_cutoff_hz",
                    format!(
                        "{fc} Hz is not in (0, {}] Hz (half the sample rate; 0 or none = white)",
                        0.5 * self.sample_rate_hz
                    ),
                ));
            }
        }
        if let Some(fc) = m.force_filter_hz {
            if !(fc.is_finite() && (FORCE_FILTER_MIN_HZ..=500.0).contains(&fc)) {
                return Err((
                    "force_filter_hz",
                    format!(
                        "{fc} Hz is not in [{FORCE_FILTER_MIN_HZ}, 500] Hz (0 or none = no filter)"
                    ),
                ));
            }
        }
        if m.ramp_shapes.is_empty() {
            return Err(("ramp_shapes", "needs at least one shape".to_string()));
        }
        Ok(())
    }

    /// The profile of `config` (its rate, constant force noise and measurement), named
    /// after the built-in profile it equals, else `custom`.
    pub fn of(config: &super::RigConfig) -> Profile {
        let mut p = Profile {
            name: "custom".to_string(),
            sample_rate_hz: config.sample_rate_hz,
            force_noise_n: config.force_noise_n,
            measurement: config.measurement.clone(),
        };
        if let Some(b) = Profile::NAMES
            .iter()
            .filter_map(|n| Profile::named(n))
            .find(|b| {
                Profile {
                    name: b.name.clone(),
                    ..p.clone()
                } == *b
            })
        {
            p.name = b.name;
        }
        p
    }

    /// `config` with this profile's rate, constant force noise and measurement.
    pub fn apply(&self, config: super::RigConfig) -> super::RigConfig {
        super::RigConfig {
            sample_rate_hz: self.sample_rate_hz,
            force_noise_n: self.force_noise_n,
            measurement: self.measurement.clone(),
            ..config
        }
    }

    /// One-line-per-channel description (for the rig's summary), each line ending in `\n`.
    pub fn describe(&self) -> String {
        let m = &self.measurement;
        let pct = |v: f64| format!("{} %", (v * 100.0 * 1e6).round() / 1e6);
        let slip_noise = match m.slip_noise_cutoff_hz {
            _ if m.slip_noise == 0.0 => "none".to_string(),
            None => format!("{} RMS white", m.slip_noise),
            Some(fc) => format!("{} RMS low-passed at {fc} Hz", m.slip_noise),
        };
        let force = match (self.force_noise_n, m.force_noise_rel) {
            (n, 0.0) => format!("{n} N RMS"),
            (0.0, r) => format!("{} of load RMS", pct(r)),
            (n, r) => format!("{n} N + {} of load RMS (in variance)", pct(r)),
        };
        let shapes: Vec<&str> = m.ramp_shapes.iter().map(|s| s.name()).collect();
        let rig = match m.slip_prescribed_share {
            0.0 => "torque-ramped".to_string(),
            1.0 => "slip-prescribed".to_string(),
            s => format!(
                "{} % of the runs slip-prescribed, the rest torque-ramped",
                s * 100.0
            ),
        };
        let load_drift = if m.load_drift > 0.0 {
            format!(
                " + slow drift {} RMS ({LOAD_DRIFT_TAU_S} s)",
                pct(m.load_drift)
            )
        } else {
            String::new()
        };
        let force_filter = match m.force_filter_hz {
            None => String::new(),
            Some(fc) => format!("; force channel low-passed (first order) at {fc} Hz"),
        };
        format!(
            "measurement profile: {} (synthetic assumptions)\n\
             \x20 recorded {} Hz, {}{force_filter}; force noise {force}\n\
             \x20 slip noise {slip_noise}, speed noise {}, load noise {}{load_drift}, slip/load/speed skew {} ms\n\
             \x20 slip offset ε within ±{} per scenario, form deviation {} of the peak force\n\
             \x20 rig {rig}, ramp shapes {}\n",
            self.name,
            self.sample_rate_hz,
            match m.decimation {
                Decimation::Point => "point samples".to_string(),
                Decimation::MovingAverage => "moving-average anti-alias filter".to_string(),
                Decimation::Butterworth => format!(
                    "causal Butterworth anti-alias filter at {} Hz",
                    Decimation::butterworth_cutoff_hz(self.sample_rate_hz)
                ),
            },
            pct(m.speed_noise),
            pct(m.load_noise),
            m.skew_s * 1e3,
            m.slip_offset,
            pct(m.form_deviation),
            shapes.join("/"),
        )
    }

    /// The profile as a TOML file that [`Profile::parse`] reads back to the same profile.
    pub fn to_toml(&self) -> String {
        let m = &self.measurement;
        let shapes: Vec<String> = m
            .ramp_shapes
            .iter()
            .map(|s| format!("\"{}\"", s.name()))
            .collect();
        format!(
            "name = \"{}\"\n\
             sample_rate_hz = {:?}\n\
             force_noise_n = {:?}\n\
             force_noise_rel = {:?}\n\
             slip_noise = {:?}\n\
             slip_noise_cutoff_hz = {:?}\n\
             speed_noise = {:?}\n\
             load_noise = {:?}\n\
             load_drift = {:?}\n\
             skew_s = {:?}\n\
             slip_offset = {:?}\n\
             form_deviation = {:?}\n\
             decimation = \"{}\"\n\
             force_filter_hz = {:?}\n\
             slip_prescribed_share = {:?}\n\
             ramp_shapes = [{}]\n",
            self.name,
            self.sample_rate_hz,
            self.force_noise_n,
            m.force_noise_rel,
            m.slip_noise,
            m.slip_noise_cutoff_hz.unwrap_or(0.0),
            m.speed_noise,
            m.load_noise,
            m.load_drift,
            m.skew_s,
            m.slip_offset,
            m.form_deviation,
            m.decimation.name(),
            m.force_filter_hz.unwrap_or(0.0),
            m.slip_prescribed_share,
            shapes.join(", "),
        )
    }
}

/// Parses ramp-shape names; an unknown name's message lists the valid ones.
pub fn parse_shapes<S: AsRef<str>>(names: &[S]) -> Result<Vec<RampShape>, String> {
    let shapes = names
        .iter()
        .map(|n| {
            RampShape::from_name(n.as_ref()).ok_or_else(|| {
                format!(
                    "unknown ramp shape {:?} (valid: {})",
                    n.as_ref(),
                    RampShape::ALL.map(RampShape::name).join(", ")
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if shapes.is_empty() {
        return Err("needs at least one shape".to_string());
    }
    Ok(shapes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_profiles_check_and_round_trip() {
        for name in Profile::NAMES {
            let p = Profile::named(name).unwrap();
            p.check().unwrap();
            let back = Profile::parse(&p.to_toml(), "mem.toml").unwrap();
            assert_eq!(back, p, "{name}");
        }
        assert_eq!(Profile::exact().measurement, Measurement::default());
        // The causal filters round-trip too.
        let p = Profile::parse(
            "base = \"realistic\"\ndecimation = \"butterworth\"\nforce_filter_hz = 60\n",
            "p.toml",
        )
        .unwrap();
        assert_eq!(
            (p.measurement.decimation, p.measurement.force_filter_hz),
            (Decimation::Butterworth, Some(60.0))
        );
        assert_eq!(Profile::parse(&p.to_toml(), "mem.toml").unwrap(), p);
        let off = Profile::parse("force_filter_hz = 0\n", "p.toml").unwrap();
        assert_eq!(off.measurement.force_filter_hz, None);
    }

    #[test]
    fn profile_errors_name_file_line_and_field() {
        let e = Profile::parse("slip_noise = 0.001\nslip_nose = 0.002\n", "p.toml").unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(2), "slip_nose"), "{e}");
        assert!(
            e.to_string()
                .starts_with("p.toml:2: slip_nose: unknown field"),
            "{e}"
        );
        let e =
            Profile::parse("base = \"realistic\"\n\nslip_noise = 0.02\n", "p.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.toml:3: slip_noise: 0.02 is not in [0, 0.005]"
        );
        let e = Profile::parse("skew_s = \"2ms\"\n", "p.toml").unwrap_err();
        assert_eq!((e.line, e.field.as_str()), (Some(1), "skew_s"), "{e}");
        let e = Profile::parse("ramp_shapes = [\"linear\", \"zigzag\"]\n", "p.toml").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("p.toml:1: ramp_shapes: unknown ramp shape \"zigzag\""),
            "{e}"
        );
        let e = Profile::parse("base = \"soft\"\n", "p.toml").unwrap_err();
        assert!(
            e.to_string().starts_with("p.toml:1: base: unknown profile"),
            "{e}"
        );
        let e = Profile::parse(
            "sample_rate_hz = 100\nslip_noise_cutoff_hz = 80\n",
            "p.toml",
        )
        .unwrap_err();
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(2), "slip_noise_cutoff_hz"),
            "{e}"
        );
        let e = Profile::parse("decimation = \"median\"\n", "p.toml").unwrap_err();
        assert_eq!(e.field, "decimation");
        let e = Profile::parse("slip_noise = 0.001\nforce_filter_hz = 5\n", "p.toml").unwrap_err();
        assert_eq!(
            (e.line, e.field.as_str()),
            (Some(2), "force_filter_hz"),
            "{e}"
        );
        assert!(e.message.contains("[10, 500]"), "{e}");
        // A base with overrides.
        let p = Profile::parse(
            "base = \"harsh\"\nname = \"mine\"\nskew_s = -0.001\nslip_noise_cutoff_hz = 0\n",
            "p.toml",
        )
        .unwrap();
        assert_eq!(p.name, "mine");
        assert_eq!(p.measurement.skew_s, -0.001);
        assert_eq!(p.measurement.slip_noise_cutoff_hz, None);
        assert_eq!(p.sample_rate_hz, 100.0);
    }

    #[test]
    fn form_deviation_is_normalised_and_vanishes_at_zero_and_lock() {
        for seed in [1, 2, 3, 99] {
            let f = FormDeviation::new(0.005, seed);
            let (y1, fz) = (0.6, 25_000.0);
            let peak = (0..=10_000)
                .map(|i| f.delta_n(-(i as f64) / 10_000.0, y1, fz).abs())
                .fold(0.0, f64::max);
            assert!((peak / (0.005 * y1 * fz) - 1.0).abs() < 1e-4, "{peak}");
            assert_eq!(f.delta_n(0.0, y1, fz), 0.0);
            assert!(f.delta_n(-1.0, y1, fz).abs() < 1e-9);
            assert_eq!(f.delta_n(0.3, y1, fz), -f.delta_n(-0.3, y1, fz));
        }
        assert_ne!(FormDeviation::new(0.005, 1), FormDeviation::new(0.005, 2));
    }

    #[test]
    fn ramp_shapes_differ_and_span_zero_to_one() {
        for s in RampShape::ALL {
            assert_eq!(s.fraction(0.0), 0.0);
            assert_eq!(s.fraction(1.0), 1.0);
        }
        let mid: Vec<f64> = RampShape::ALL.iter().map(|s| s.fraction(0.25)).collect();
        assert_eq!(mid, [0.25, 0.0625, 0.5, 0.15625]);
    }

    #[test]
    fn fine_substeps_rule() {
        assert_eq!(Measurement::fine_substeps(500.0, 8), 8);
        assert_eq!(Measurement::fine_substeps(250.0, 8), 8);
        assert_eq!(Measurement::fine_substeps(200.0, 8), 10);
        assert_eq!(Measurement::fine_substeps(100.0, 8), 20);
        assert_eq!(Measurement::fine_substeps(1000.0, 8), 8);
    }
}
