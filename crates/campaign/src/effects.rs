//! Truth-side effects the virtual rig can add on top of the QUALITYRAIL truth model, each
//! at a chosen LEVEL: 0 = off, 1 = nominal (the magnitude stated below), 0.3 = weak;
//! every magnitude scales linearly with LEVEL. The words `off` (0), `weak` (0.3),
//! `nominal` (1) and `strong` (2) may be used for LEVEL.
//!
//! Each effect has several functional forms ([`Form`]); the first, the default, is the
//! rig's formulation before effect families existed (this table) and reproduces its
//! campaigns bit for bit.
//!
//! | name                | physical formulation of the default form (LEVEL = L)                     |
//! |---------------------|--------------------------------------------------------------------------|
//! | `rolling_resistance`| a drag −L·c_rr·Fz·sign(V) on the wheel carrier, c_rr = 0.008: the load cell sees it at every slip, also at zero slip; the wheel's spin balance is unchanged |
//! | `relaxation_lag`    | the curve force lags the slip: dF/dt = (F_ss − F)·|V|/σ, σ = L·0.15 m (time constant σ/|V|; a tread-less bandage is stiffer than a treaded tyre) |
//! | `judder`            | dry rail only: a narrow-band force oscillation L·0.04·Fz·(1 − w)·g·sin φ past the peak towards lock, g = 0 at |s| ≤ x1 rising smoothly to 1 at |s| = x1 + 0.1; φ has centre frequency 18 Hz and 1 Hz bandwidth (phase random walk) |
//! | `thermal`           | friction scaled by exp(−L·E/2 MJ), E the sliding work: dE/dt = |F|·|s|·|V| − E/30 s, so it accumulates within a braking and, partly cooled, from one braking to the next (reset per run) |
//! | `sliding_velocity`  | wet rail: past the peak, friction scaled by 1 − L·w·0.2·(g(|s|·|V|) − g(x1·|V|)), g(v) = v/(v + 1 m/s): it falls with the sliding speed |s|·|V| |
//! | `asymmetry`         | the driving curve (s > 0) differs from the braking one: x1 × (1 + 0.2·L), y1 and y2 × (1 − 0.1·L); braking unchanged |
//! | `load_oscillation`  | not in the diagnosis library: the vertical load oscillates unmeasured, Fz·(1 + L·0.1·sin(2π·2.5 Hz·t + φ₀)), while the `load_N` column keeps the nominal load |
//! | `channel_delay`     | not an [`Effect`] (a [`RigEffect`] only; in the diagnosis library as a recording property): the recorded force channel lags the slip by a constant d = L·d₁, d₁ drawn in 2–15 ms: the force column at t shows the force of t − d (interpolated in the rig's fine internal signal) |
//!
//! Fz vertical load (N), V speed (m/s), s slip (1), w wetness (1), x1 the truth's peak
//! slip at the current conditions (1).
//!
//! ## Forms
//!
//! Written `NAME=LEVEL@FORM` on the command line ([`Effects::parse`]); (d) = default,
//! (h) = held out ([`Form::held_out`]: one per effect, never to be used for tuning a
//! diagnosis). Parameters are drawn uniformly in the range given, per campaign from the
//! campaign seed and the effect ([`Effects::drawn`]), or per run from the run's seed and
//! the effect where marked "per run" ([`Effects::for_run`]); the default forms draw
//! nothing. Before drawing, every parameter has the nominal value in brackets. LEVEL
//! scales each magnitude (not frequencies, speeds or energies). A parameter "±" has a
//! drawn sign.
//!
//! | effect@form | formula | parameters: range \[nominal\] |
//! |---|---|---|
//! | `rolling_resistance@constant` (d) | drag −L·c·Fz·sign V | c = 0.008 |
//! | `rolling_resistance@speed_linear` | −L·(c0 + c1·|V|)·Fz·sign V | c0 0.004–0.008 \[0.006\], c1 0.0005–0.0015 s/m \[0.001\] |
//! | `rolling_resistance@load_power` (h) | −L·c·Fz·(Fz/25 kN)^(−e)·sign V | c 0.006–0.010 \[0.008\], e 0.05–0.2 \[0.1\] |
//! | `relaxation_lag@force_lag` (d) | dF/dt = (F_ss(s) − F)·|V|/(L·σ) | σ = 0.15 m |
//! | `relaxation_lag@slip_lag` | F = F_ss(s′), ds′/dt = (s − s′)·|V|/(L·σ) | σ 0.08–0.25 m \[0.15\] |
//! | `relaxation_lag@load_length` (h) | force lag with length L·σ0·Fz/25 kN (Fz the run's nominal load) | σ0 0.08–0.25 m \[0.15\] |
//! | `judder@narrow_18hz` (d) | L·A·Fz·(1 − w)·g(|s| − x1)·sin φ, φ at f with bandwidth b | A = 0.04, f = 18 Hz, b = 1 Hz, onset width 0.1 |
//! | `judder@random_frequency` | as the default | A 0.03–0.05 \[0.04\]; per run f 8–25 Hz \[18\], b 1–3 Hz \[2\] |
//! | `judder@late_onset` | g(|s| − x1 − δ): onset anywhere past the peak | A 0.03–0.05 \[0.04\], f = 18 Hz, b = 1 Hz; per run δ 0–0.3 \[0.15\] |
//! | `judder@gaussian` | L·A·Fz·(1 − w + q·w)·g(|s| − x1)·√2·Re z: z a complex AR(1) resonator driven by white noise (unit variance, centre f, −3 dB width b), so the envelope wanders (Rayleigh), on both rails | A (standard deviation) 0.02–0.04 \[0.03\], b 1.5–3 Hz \[2\], wet share q 0.5–1 \[0.8\]; per run f 10–18 Hz \[14\] |
//! | `judder@speed_tuned` (h) | f = f0·(1 + |V|/5 m/s) | A 0.03–0.05 \[0.04\], f0 8–14 Hz \[11\], b = 1 Hz |
//! | `thermal@exp_glazing` (d) | × exp(−L·E/E1), dE/dt = |F·s·V| − E/τ | E1 = 2 MJ, τ = 30 s |
//! | `thermal@saturating` | × max(0.1, 1 + L·k·E/(E + E0)), E as the default: glazing (k < 0) or cleaning (k > 0) | k ± 0.05–0.25 \[−0.15\], E0 0.1–0.5 MJ \[0.3 MJ\], τ = 30 s |
//! | `thermal@distance_drift` (h) | × clamp(1 + L·r·D, 0.5, 1.5), D = ∫|s·V| dt the run's sliding distance (m), no cooling | r ± 0.002–0.006 /m \[−0.004\] |
//! | `sliding_velocity@hyperbolic_wet` (d) | 1 − L·(w + (1 − w)·q)·D·(g(|s|V) − g(x1 V)), g = v/(v + v0) | D = 0.2, v0 = 1 m/s, q = 0 (wet only) |
//! | `sliding_velocity@exponential` | as the default with g = 1 − exp(−v/v0); dry rail gets the share q | D 0.1–0.3 \[0.2\], v0 0.5–2 m/s \[1\], q 0–1 \[0.5\] |
//! | `sliding_velocity@linear_saturating` (h) | as the default with g = min(v/v1, 1) | D 0.1–0.3 \[0.2\], v1 1–4 m/s \[2\], q 0–1 \[0.5\] |
//! | `asymmetry@all` (d) | driving: x1 × (1 + L·a), y1, y2 × (1 − L·b) | a = 0.2, b = 0.1 |
//! | `asymmetry@x1_only` | driving: x1 × (1 + L·a) | a 0.1–0.3 \[0.2\] |
//! | `asymmetry@y1_only` | driving: y1 × (1 − L·b) | b 0.05–0.15 \[0.1\] |
//! | `asymmetry@y2_only` (h) | driving: y2 × (1 − L·b) | b 0.05–0.15 \[0.1\] |
//! | `load_oscillation@bounce_2_5hz` (d) | Fz·(1 + L·a·sin(2πft + φ₀)) | a = 0.1, f = 2.5 Hz |
//! | `load_oscillation@single` | as the default | a 0.05–0.15 \[0.1\], f 1–6 Hz \[3.5\] |
//! | `load_oscillation@two_tone` (h) | Fz·(1 + L·(a1·sin(2πf1t + φ₀) + a2·sin(2πf2t + φ₀ + φ₂))) | a1, a2 0.03–0.08 \[0.05\], f1 1–3 Hz \[2\], f2 3–6 Hz \[4.5\]; per run φ₂ 0–2π \[0\] |
//! | `channel_delay@constant` (d) | force column at t = force of t − L·d | d 2–15 ms \[8\] |
//! | `channel_delay@per_run` (h) | as the default, d per run | per run d 2–15 ms \[8\] |
//!
//! φ₀ is the run's load phase (drawn as in the default form); the per-run draws come from
//! a stream of their own, so they change nothing else.

use qualityrail_model::DefiningPoints;
use std::f64::consts::PI;
use std::fmt;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod form;
pub use form::{Form, ParamSpec, MAX_PARAMS};

/// Rolling-resistance coefficient at LEVEL 1 (1): drag = c_rr × vertical load.
pub const ROLLING_RESISTANCE_COEFFICIENT: f64 = 0.008;
/// Relaxation length at LEVEL 1 (m).
pub const RELAXATION_LENGTH_M: f64 = 0.15;
/// Judder amplitude at LEVEL 1 (1), as a fraction of the vertical load.
pub const JUDDER_AMPLITUDE: f64 = 0.04;
/// Judder centre frequency (Hz): the rig's torsional mode excited by stick-slip.
pub const JUDDER_FREQUENCY_HZ: f64 = 18.0;
/// Judder bandwidth (Hz): the phase performs a random walk of this (Lorentzian) width.
pub const JUDDER_BANDWIDTH_HZ: f64 = 1.0;
/// Slip past the peak over which judder grows from nothing to full amplitude (1).
pub const JUDDER_ONSET_SLIP: f64 = 0.1;

/// The judder forms' onset weight (1) at slip `slip` (1) for an onset starting at |s| =
/// `start` (1): smoothstep from 0 there to 1 at `start` + [`JUDDER_ONSET_SLIP`].
fn judder_onset(slip: f64, start: f64) -> f64 {
    let u = ((slip.abs() - start) / JUDDER_ONSET_SLIP).clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}
/// Sliding work that lowers friction by the factor 1/e at LEVEL 1 (J).
pub const THERMAL_ENERGY_J: f64 = 2e6;
/// Cooling time constant of the accumulated sliding work (s).
pub const THERMAL_COOLING_S: f64 = 30.0;
/// Largest relative friction drop with sliding speed at LEVEL 1 on a wet rail (1).
pub const SLIDING_VELOCITY_DROP: f64 = 0.2;
/// Sliding speed at which half the drop is reached (m/s).
pub const SLIDING_VELOCITY_SCALE_MPS: f64 = 1.0;
/// Relative change of the driving peak and locked friction at LEVEL 1 (1).
pub const ASYMMETRY_FRICTION: f64 = 0.1;
/// Relative change of the driving peak slip at LEVEL 1 (1).
pub const ASYMMETRY_SLIP: f64 = 0.2;
/// Relative amplitude of the vertical-load oscillation at LEVEL 1 (1).
pub const LOAD_OSCILLATION_AMPLITUDE: f64 = 0.1;
/// Frequency of the vertical-load oscillation (Hz): the towed rig's bounce mode.
pub const LOAD_OSCILLATION_FREQUENCY_HZ: f64 = 2.5;

/// One truth-side effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Effect {
    /// Drag opposing travel at every slip, proportional to load.
    RollingResistance,
    /// Force lagging slip with time constant relaxation length / speed.
    RelaxationLag,
    /// Narrow-band force oscillation past the peak towards lock, dry rail.
    Judder,
    /// Friction drifting with accumulated sliding work.
    Thermal,
    /// Sliding-region friction depending on sliding speed, wet rail.
    SlidingVelocity,
    /// Driving and braking curves differ.
    Asymmetry,
    /// Unmeasured vertical-load oscillation (not in the diagnosis library).
    LoadOscillation,
}

impl Effect {
    /// Every effect, in the order of the table in the module documentation.
    pub const ALL: [Effect; 7] = [
        Effect::RollingResistance,
        Effect::RelaxationLag,
        Effect::Judder,
        Effect::Thermal,
        Effect::SlidingVelocity,
        Effect::Asymmetry,
        Effect::LoadOscillation,
    ];

    /// The name used on the command line, e.g. `rolling_resistance`.
    pub fn name(self) -> &'static str {
        match self {
            Effect::RollingResistance => "rolling_resistance",
            Effect::RelaxationLag => "relaxation_lag",
            Effect::Judder => "judder",
            Effect::Thermal => "thermal",
            Effect::SlidingVelocity => "sliding_velocity",
            Effect::Asymmetry => "asymmetry",
            Effect::LoadOscillation => "load_oscillation",
        }
    }

    /// The effect called `name` (exactly as [`Effect::name`]).
    pub fn from_name(name: &str) -> Option<Effect> {
        Effect::ALL.into_iter().find(|e| e.name() == name)
    }

    /// Whether the effect is one of the diagnosis library's (all but `load_oscillation`).
    pub fn in_library(self) -> bool {
        self != Effect::LoadOscillation
    }

    /// What LEVEL 1 means, in one line.
    pub fn meaning(self) -> &'static str {
        match self {
            Effect::RollingResistance => "drag 0.008 × load at every slip (also at zero slip)",
            Effect::RelaxationLag => {
                "force lags slip, relaxation length 0.15 m (time constant 0.15 m / speed)"
            }
            Effect::Judder => {
                "dry: ±4 % of load oscillation at 18 Hz (1 Hz wide) past the peak towards lock"
            }
            Effect::Thermal => "friction × exp(−sliding work / 2 MJ), the work cooling with 30 s",
            Effect::SlidingVelocity => {
                "wet: friction past the peak falls by up to 20 % with sliding speed |s|·V"
            }
            Effect::Asymmetry => "driving curve: peak slip +20 %, peak and locked friction −10 %",
            Effect::LoadOscillation => "vertical load ±10 % at 2.5 Hz, not in the load_N column",
        }
    }

    /// The comma-separated list of valid names, for messages.
    pub fn valid_names() -> String {
        Effect::ALL.map(Effect::name).join(", ")
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Every truth-side effect of the rig: the seven of [`Effect`] (the diagnosis bench's)
/// plus `channel_delay`, a delay of the recorded force channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RigEffect {
    /// [`Effect::RollingResistance`].
    RollingResistance,
    /// [`Effect::RelaxationLag`].
    RelaxationLag,
    /// [`Effect::Judder`].
    Judder,
    /// [`Effect::Thermal`].
    Thermal,
    /// [`Effect::SlidingVelocity`].
    SlidingVelocity,
    /// [`Effect::Asymmetry`].
    Asymmetry,
    /// [`Effect::LoadOscillation`].
    LoadOscillation,
    /// The recorded force lags the slip by a constant delay.
    ChannelDelay,
}

impl From<Effect> for RigEffect {
    fn from(e: Effect) -> RigEffect {
        match e {
            Effect::RollingResistance => RigEffect::RollingResistance,
            Effect::RelaxationLag => RigEffect::RelaxationLag,
            Effect::Judder => RigEffect::Judder,
            Effect::Thermal => RigEffect::Thermal,
            Effect::SlidingVelocity => RigEffect::SlidingVelocity,
            Effect::Asymmetry => RigEffect::Asymmetry,
            Effect::LoadOscillation => RigEffect::LoadOscillation,
        }
    }
}

impl RigEffect {
    /// Every effect: [`Effect::ALL`] then `channel_delay`.
    pub const ALL: [RigEffect; 8] = [
        RigEffect::RollingResistance,
        RigEffect::RelaxationLag,
        RigEffect::Judder,
        RigEffect::Thermal,
        RigEffect::SlidingVelocity,
        RigEffect::Asymmetry,
        RigEffect::LoadOscillation,
        RigEffect::ChannelDelay,
    ];

    /// The [`Effect`] it is, `None` for `channel_delay`.
    pub fn effect(self) -> Option<Effect> {
        Effect::ALL
            .into_iter()
            .find(|&e| RigEffect::from(e) == self)
    }

    /// The name used on the command line, e.g. `channel_delay`.
    pub fn name(self) -> &'static str {
        match self.effect() {
            Some(e) => e.name(),
            None => "channel_delay",
        }
    }

    /// The effect called `name` (exactly as [`RigEffect::name`]).
    pub fn from_name(name: &str) -> Option<RigEffect> {
        RigEffect::ALL.into_iter().find(|e| e.name() == name)
    }

    /// Whether the effect is one of the diagnosis library's (all but `load_oscillation`;
    /// `channel_delay` has a candidate of its own; the diagnosis crate's tests check this
    /// against its library).
    pub fn in_library(self) -> bool {
        self == RigEffect::ChannelDelay || self.effect().is_some_and(Effect::in_library)
    }

    /// What LEVEL 1 of the default form means, in one line.
    pub fn meaning(self) -> &'static str {
        match self.effect() {
            Some(e) => e.meaning(),
            None => "the force column shows the force 2–15 ms earlier (drawn per campaign)",
        }
    }

    /// The comma-separated list of valid names, for messages.
    pub fn valid_names() -> String {
        RigEffect::ALL.map(RigEffect::name).join(", ")
    }
}

impl fmt::Display for RigEffect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which forms [`Effects::random_forms`] draws from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormPool {
    /// The forms that may be used for tuning (all but the held-out one).
    Tuning,
    /// Every form, the held-out one included.
    Any,
}

/// The level (1; 0 = off) and the functional form of every [`RigEffect`], with the
/// form's parameters (units as in [`Form::params`]). The default is a clean rig (all
/// off, default forms).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effects {
    levels: [f64; 8],
    forms: [Form; 8],
    params: [[f64; MAX_PARAMS]; 8],
    /// Bit i set: parameter i of the effect was set by [`Effects::set_parameter`] and is
    /// not drawn.
    pinned: [u8; 8],
}

impl Default for Effects {
    fn default() -> Self {
        let forms = RigEffect::ALL.map(Form::default_for);
        Effects {
            levels: [0.0; 8],
            forms,
            params: forms.map(Form::nominal_params),
            pinned: [0; 8],
        }
    }
}

/// Position of `effect` in [`RigEffect::ALL`].
fn slot(effect: impl Into<RigEffect>) -> usize {
    let effect = effect.into();
    RigEffect::ALL
        .iter()
        .position(|&e| e == effect)
        .expect("every effect is in ALL")
}

/// Salt of the per-campaign parameter draws of a form.
const CAMPAIGN_SALT: &str = "effect-form";
/// Salt of the per-run parameter draws of a form.
const RUN_SALT: &str = "effect-form-run";
/// Salt of the random choice of a form.
const CHOICE_SALT: &str = "effect-form-choice";

/// The RNG of `effect` under `salt` and `seed`.
fn stream(seed: u64, salt: &str, effect: RigEffect) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(crate::rig::run_seed(
        seed,
        &format!("{salt}/{}", effect.name()),
    ))
}

/// Draws a parameter value from its spec.
fn draw(spec: &ParamSpec, rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = rng.random();
    let magnitude = spec.lo + (spec.hi - spec.lo) * u;
    if spec.signed && rng.random::<f64>() < 0.5 {
        -magnitude
    } else {
        magnitude
    }
}

/// Parses a LEVEL: a finite number ≥ 0 or one of `off`, `weak`, `nominal`, `strong`.
pub fn parse_level(text: &str) -> Result<f64, String> {
    let level = match text.trim() {
        "off" => 0.0,
        "weak" => 0.3,
        "nominal" => 1.0,
        "strong" => 2.0,
        t => t.parse::<f64>().map_err(|_| {
            format!("level {t:?} is not a number (or off, weak = 0.3, nominal = 1, strong = 2)")
        })?,
    };
    if !(level.is_finite() && level >= 0.0) {
        return Err(format!(
            "level {level} must be a finite number >= 0 (0 = off, 1 = nominal)"
        ));
    }
    Ok(level)
}

/// Reference load of the load-dependent forms (N).
pub const REFERENCE_LOAD_N: f64 = 25_000.0;
/// Speed scale of `judder@speed_tuned` (m/s): f = f0·(1 + |V| / this).
pub const JUDDER_SPEED_SCALE_MPS: f64 = 5.0;

impl Effects {
    /// The level of `effect` (1).
    pub fn level(&self, effect: impl Into<RigEffect>) -> f64 {
        self.levels[slot(effect)]
    }

    /// Sets the level of `effect` (1, ≥ 0).
    pub fn set(&mut self, effect: impl Into<RigEffect>, level: f64) {
        self.levels[slot(effect)] = level;
    }

    /// The form of `effect`.
    pub fn form(&self, effect: impl Into<RigEffect>) -> Form {
        self.forms[slot(effect)]
    }

    /// Sets the form of `effect` (its parameters to the nominal values); an error if
    /// `form` is not one of `effect`'s.
    pub fn set_form(&mut self, effect: impl Into<RigEffect>, form: Form) -> Result<(), String> {
        let effect = effect.into();
        if form.effect() != effect {
            return Err(format!(
                "form '{}' is not one of {effect}'s (valid: {})",
                form,
                Form::valid_names(effect)
            ));
        }
        self.forms[slot(effect)] = form;
        self.params[slot(effect)] = form.nominal_params();
        self.pinned[slot(effect)] = 0;
        Ok(())
    }

    /// Sets parameter `name` of `effect`'s current form to `value` (unit as in
    /// [`Form::params`], sign included) and pins it: [`Effects::drawn`] and
    /// [`Effects::for_run`] keep it. Errors name the effect and list its form's parameters;
    /// the value must be finite (it is not range-checked).
    pub fn set_parameter(
        &mut self,
        effect: impl Into<RigEffect>,
        name: &str,
        value: f64,
    ) -> Result<(), String> {
        let effect = effect.into();
        let form = self.form(effect);
        let specs = form.params();
        let i = specs.iter().position(|p| p.name == name).ok_or_else(|| {
            format!(
                "{form} has no parameter '{name}' (valid: {})",
                specs.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
            )
        })?;
        if !value.is_finite() {
            return Err(format!("{form}: parameter {name} = {value} is not finite"));
        }
        self.params[slot(effect)][i] = value;
        self.pinned[slot(effect)] |= 1 << i;
        Ok(())
    }

    /// The current parameter values of `effect`'s form (units as in [`Form::params`];
    /// unused slots 0).
    pub fn parameters(&self, effect: impl Into<RigEffect>) -> [f64; MAX_PARAMS] {
        self.params[slot(effect)]
    }

    /// Draws a form for every effect uniformly from `pool`, from `seed` and the effect
    /// (the parameters nominal until [`Effects::drawn`]); the levels are kept.
    pub fn random_forms(&mut self, seed: u64, pool: FormPool) {
        for effect in RigEffect::ALL {
            let forms = match pool {
                FormPool::Tuning => Form::tuning_for(effect),
                FormPool::Any => Form::all_for(effect),
            };
            let mut rng = stream(seed, CHOICE_SALT, effect);
            let form = forms[rng.random_range(0..forms.len())];
            self.set_form(effect, form).expect("a form of the effect");
        }
    }

    /// Sets every effect to its held-out form ([`Form::held_out`]).
    pub fn held_out_forms(&mut self) {
        for effect in RigEffect::ALL {
            self.set_form(effect, Form::held_out(effect))
                .expect("a form of the effect");
        }
    }

    /// A copy with every per-campaign parameter of every effect that is on drawn from
    /// the campaign `seed` and the effect (uniform in the ranges of [`Form::params`]);
    /// per-run parameters stay nominal, fixed ones (all of the default forms' but
    /// `channel_delay@constant`'s delay) and pinned ones unchanged. The rig's
    /// [`simulate`](crate::rig::simulate) calls this with the campaign seed.
    pub fn drawn(&self, seed: u64) -> Effects {
        self.draw_where(seed, CAMPAIGN_SALT, false)
    }

    /// A copy with the per-run parameters drawn from the run's seed `run_seed` (see
    /// [`crate::rig::run_seed`]) and the effect; the rig calls this for each run.
    pub fn for_run(&self, run_seed: u64) -> Effects {
        self.draw_where(run_seed, RUN_SALT, true)
    }

    fn draw_where(&self, seed: u64, salt: &str, per_run: bool) -> Effects {
        let mut out = *self;
        for effect in RigEffect::ALL {
            let k = slot(effect);
            let form = self.forms[k];
            if self.levels[k] == 0.0 {
                continue;
            }
            let specs = form.params();
            if !specs.iter().any(|p| p.per_run == per_run && p.lo != p.hi) {
                continue;
            }
            let mut rng = stream(seed, salt, effect);
            for (i, spec) in specs.iter().enumerate() {
                let pinned = self.pinned[k] & (1 << i) != 0;
                if spec.per_run == per_run && spec.lo != spec.hi && !pinned {
                    out.params[k][i] = draw(spec, &mut rng);
                }
            }
        }
        out
    }

    /// One line of `effect`'s form and current parameters, e.g.
    /// `judder@random_frequency: amplitude = 0.041, frequency = per run 8–25 Hz, …`.
    pub fn describe(&self, effect: impl Into<RigEffect>) -> String {
        let effect = effect.into();
        let form = self.form(effect);
        let values = self.parameters(effect);
        let parts: Vec<String> = form
            .params()
            .iter()
            .zip(values)
            .enumerate()
            .map(|(i, (p, v))| {
                let pinned = self.pinned[slot(effect)] & (1 << i) != 0;
                let unit = if p.unit == "1" {
                    String::new()
                } else {
                    format!(" {}", p.unit)
                };
                if p.per_run && p.lo != p.hi && !pinned {
                    format!(
                        "{} per run in [{}, {}]{unit}",
                        p.name,
                        round_sig(p.lo),
                        round_sig(p.hi)
                    )
                } else {
                    format!("{} = {}{unit}", p.name, round_sig(v))
                }
            })
            .collect();
        let mark = if form.is_held_out() {
            " (held out)"
        } else if form.is_default() {
            " (default)"
        } else {
            ""
        };
        format!("{form}{mark}: {}", parts.join(", "))
    }

    /// The effects of [`Effect`] that are on, with their levels (`channel_delay` is
    /// in [`Effects::active_all`]).
    pub fn active(&self) -> Vec<(Effect, f64)> {
        Effect::ALL
            .into_iter()
            .map(|e| (e, self.level(e)))
            .filter(|(_, l)| *l > 0.0)
            .collect()
    }

    /// Every effect that is on (`channel_delay` included), with its level.
    pub fn active_all(&self) -> Vec<(RigEffect, f64)> {
        RigEffect::ALL
            .into_iter()
            .map(|e| (e, self.level(e)))
            .filter(|(_, l)| *l > 0.0)
            .collect()
    }

    /// Whether every effect (`channel_delay` included) is off.
    pub fn is_clean(&self) -> bool {
        self.active_all().is_empty()
    }

    /// Parses command-line specifications `NAME[=LEVEL][@FORM]` (LEVEL 1 when left
    /// out, the default form when `@FORM` is left out), e.g. `judder=0.3`,
    /// `judder@random_frequency`, `thermal=2@saturating`. Unknown names or forms, bad
    /// levels and an effect given twice are errors; an unknown name's or form's message
    /// names the effect and lists the valid names.
    pub fn parse(specs: &[String]) -> Result<Effects, String> {
        let mut out = Effects::default();
        let mut seen = Vec::new();
        for spec in specs {
            let (head, form) = match spec.split_once('@') {
                Some((h, f)) => (h, Some(f.trim())),
                None => (spec.as_str(), None),
            };
            let (name, level) = match head.split_once('=') {
                Some((n, l)) => (
                    n.trim(),
                    parse_level(l).map_err(|e| format!("effect '{spec}': {e}"))?,
                ),
                None => (head.trim(), 1.0),
            };
            let effect = RigEffect::from_name(name).ok_or_else(|| {
                format!(
                    "unknown effect '{name}' (valid: {}); give NAME=LEVEL, e.g. judder=0.3",
                    RigEffect::valid_names()
                )
            })?;
            if seen.contains(&effect) {
                return Err(format!("effect '{name}' is given more than once"));
            }
            seen.push(effect);
            out.set(effect, level);
            if let Some(f) = form {
                let form = Form::from_name(effect, f).ok_or_else(|| {
                    format!(
                        "effect '{spec}': unknown form '{f}' of {effect} (valid: {})",
                        Form::valid_names(effect)
                    )
                })?;
                out.set_form(effect, form)?;
            }
        }
        Ok(out)
    }

    /// Parameter `i` of `effect`'s form.
    fn p(&self, effect: RigEffect, i: usize) -> f64 {
        self.params[slot(effect)][i]
    }

    /// The rolling-resistance drag (N) at vertical load `load_n` (N) and speed (m/s):
    /// negative for forward travel.
    pub fn rolling_resistance_n(&self, load_n: f64, speed_mps: f64) -> f64 {
        let e = RigEffect::RollingResistance;
        let level = self.level(e);
        match self.form(e) {
            Form::RollingSpeedLinear => {
                -level
                    * (self.p(e, 0) + self.p(e, 1) * speed_mps.abs())
                    * load_n
                    * speed_mps.signum()
            }
            Form::RollingLoadPower => {
                if level == 0.0 || load_n <= 0.0 {
                    return 0.0;
                }
                -level
                    * self.p(e, 0)
                    * load_n
                    * (load_n / REFERENCE_LOAD_N).powf(-self.p(e, 1))
                    * speed_mps.signum()
            }
            _ => -level * ROLLING_RESISTANCE_COEFFICIENT * load_n * speed_mps.signum(),
        }
    }

    /// The relaxation length of the force lag (m) at the reference load 25 kN; 0 = no
    /// force lag (also with the `slip_lag` form, see [`Effects::slip_lag_length_m`]).
    pub fn relaxation_length_m(&self) -> f64 {
        self.force_lag_length_m(REFERENCE_LOAD_N)
    }

    /// The relaxation length of the force lag (m) at the run's nominal vertical load
    /// `load_n` (N); 0 = no force lag.
    pub fn force_lag_length_m(&self, load_n: f64) -> f64 {
        let e = RigEffect::RelaxationLag;
        match self.form(e) {
            Form::LagSlip => 0.0,
            Form::LagLoadLength => self.level(e) * self.p(e, 0) * (load_n / REFERENCE_LOAD_N),
            _ => self.level(e) * RELAXATION_LENGTH_M,
        }
    }

    /// The relaxation length of the slip lag (m) of the `slip_lag` form; 0 otherwise.
    pub fn slip_lag_length_m(&self) -> f64 {
        let e = RigEffect::RelaxationLag;
        match self.form(e) {
            Form::LagSlip => self.level(e) * self.p(e, 0),
            _ => 0.0,
        }
    }

    /// The judder force (N) at slip `slip` (1), the truth's peak slip `x1` (1), vertical
    /// load (N), wetness (1) and oscillator phase (rad); 0 for `judder@gaussian`, whose
    /// force is [`Effects::judder_gaussian_n`].
    pub fn judder_n(&self, slip: f64, x1: f64, load_n: f64, wetness: f64, phase_rad: f64) -> f64 {
        let level = self.level(Effect::Judder);
        if level == 0.0 {
            return 0.0;
        }
        let e = RigEffect::Judder;
        let form = self.form(e);
        if form == Form::JudderGaussian {
            return 0.0;
        }
        if form == Form::JudderNarrow {
            return level * JUDDER_AMPLITUDE * load_n * (1.0 - wetness) * judder_onset(slip, x1) * phase_rad.sin();
        }
        let start = if form == Form::JudderLateOnset {
            x1 + self.p(e, 3)
        } else {
            x1
        };
        level * self.p(e, 0) * load_n * (1.0 - wetness) * judder_onset(slip, start) * phase_rad.sin()
    }

    /// The `judder@gaussian` force (N) at slip `slip` (1), the truth's peak slip `x1` (1),
    /// vertical load (N) and wetness (1) for the resonator's state `z` ([`Effects::judder_gaussian_step`]);
    /// 0 for the other forms.
    pub fn judder_gaussian_n(&self, slip: f64, x1: f64, load_n: f64, wetness: f64, z: [f64; 2]) -> f64 {
        let e = RigEffect::Judder;
        let level = self.level(e);
        if level == 0.0 || self.form(e) != Form::JudderGaussian {
            return 0.0;
        }
        let w = wetness.clamp(0.0, 1.0);
        let rail = 1.0 - w + self.p(e, 3) * w;
        level * self.p(e, 0) * load_n * rail * judder_onset(slip, x1) * std::f64::consts::SQRT_2 * z[0]
    }

    /// Advances the `judder@gaussian` resonator z (complex, unit variance: E|z|² = 1) over
    /// `h_s` (s): z ← z·e^((−π·b + 2πi·f)·h) + √(1 − e^(−2π·b·h))·(n₁ + i·n₂)/√2, with the
    /// form's frequency f and width b and standard-normal draws `n1`, `n2`.
    pub fn judder_gaussian_step(&self, z: [f64; 2], h_s: f64, n1: f64, n2: f64) -> [f64; 2] {
        let decay = (-PI * self.judder_bandwidth_hz() * h_s).exp();
        let turn = 2.0 * PI * self.judder_frequency_hz(0.0) * h_s;
        let (c, s) = (decay * turn.cos(), decay * turn.sin());
        let q = (1.0 - decay * decay).sqrt() / std::f64::consts::SQRT_2;
        [z[0] * c - z[1] * s + q * n1, z[0] * s + z[1] * c + q * n2]
    }

    /// The judder's centre frequency (Hz) at speed `speed_mps` (m/s).
    pub fn judder_frequency_hz(&self, speed_mps: f64) -> f64 {
        let e = RigEffect::Judder;
        match self.form(e) {
            Form::JudderNarrow => JUDDER_FREQUENCY_HZ,
            Form::JudderSpeedTuned => {
                self.p(e, 1) * (1.0 + speed_mps.abs() / JUDDER_SPEED_SCALE_MPS)
            }
            _ => self.p(e, 1),
        }
    }

    /// The judder's bandwidth (Hz).
    pub fn judder_bandwidth_hz(&self) -> f64 {
        let e = RigEffect::Judder;
        match self.form(e) {
            Form::JudderNarrow => JUDDER_BANDWIDTH_HZ,
            _ => self.p(e, 2),
        }
    }

    /// Advances the judder phase (rad) over `h_s` (s) with the default form's centre
    /// frequency and bandwidth (18 Hz, 1 Hz Lorentzian width); `normal` is a
    /// standard-normal draw. [`Effects::judder_step`] follows the form.
    pub fn judder_phase_step(&self, phase_rad: f64, h_s: f64, normal: f64) -> f64 {
        let diffusion = (2.0 * PI * JUDDER_BANDWIDTH_HZ * h_s).sqrt();
        (phase_rad + 2.0 * PI * JUDDER_FREQUENCY_HZ * h_s + diffusion * normal) % (2.0 * PI)
    }

    /// Advances the judder phase (rad) over `h_s` (s) at speed `speed_mps` (m/s) with the
    /// form's centre frequency and bandwidth; `normal` is a standard-normal draw.
    pub fn judder_step(&self, phase_rad: f64, h_s: f64, speed_mps: f64, normal: f64) -> f64 {
        if self.form(Effect::Judder) == Form::JudderNarrow {
            return self.judder_phase_step(phase_rad, h_s, normal);
        }
        let diffusion = (2.0 * PI * self.judder_bandwidth_hz() * h_s).sqrt();
        let f = self.judder_frequency_hz(speed_mps);
        (phase_rad + 2.0 * PI * f * h_s + diffusion * normal) % (2.0 * PI)
    }

    /// Friction factor (1) of the thermal state `energy_j`: the accumulated sliding work
    /// (J), or with `thermal@distance_drift` the sliding distance (m).
    pub fn thermal_factor(&self, energy_j: f64) -> f64 {
        let e = RigEffect::Thermal;
        let level = self.level(e);
        match self.form(e) {
            Form::ThermalSaturating => {
                if level == 0.0 {
                    return 1.0;
                }
                let x = energy_j.max(0.0);
                (1.0 + level * self.p(e, 0) * x / (x + self.p(e, 1))).max(0.1)
            }
            Form::ThermalDistance => (1.0 + level * self.p(e, 0) * energy_j).clamp(0.5, 1.5),
            _ => (-level * energy_j / THERMAL_ENERGY_J).exp(),
        }
    }

    /// The largest thermal friction factor the form can reach (1, ≥ 1): the rig's torque
    /// programme allows for it so the wheel still locks.
    pub fn max_thermal_factor(&self) -> f64 {
        let e = RigEffect::Thermal;
        let level = self.level(e);
        match self.form(e) {
            Form::ThermalSaturating => (1.0 + level * self.p(e, 0)).max(1.0),
            Form::ThermalDistance if self.p(e, 0) > 0.0 && level > 0.0 => 1.5,
            _ => 1.0,
        }
    }

    /// Advances the accumulated sliding work (J) over `h_s` (s) with sliding power
    /// `power_w` = |F|·|s|·|V| (W), cooling with [`THERMAL_COOLING_S`] (exact for constant power).
    pub fn thermal_step(&self, energy_j: f64, power_w: f64, h_s: f64) -> f64 {
        if self.level(Effect::Thermal) == 0.0 {
            return 0.0;
        }
        let decay = (-h_s / THERMAL_COOLING_S).exp();
        let steady = power_w * THERMAL_COOLING_S;
        steady + (energy_j - steady) * decay
    }

    /// Advances the thermal state over `h_s` (s) at force `force_n` (N), slip (1) and
    /// speed (m/s): the sliding work (J, [`Effects::thermal_step`]) or, with
    /// `thermal@distance_drift`, the sliding distance ∫|s·V| dt (m).
    pub fn thermal_advance(
        &self,
        state: f64,
        force_n: f64,
        slip: f64,
        speed_mps: f64,
        h_s: f64,
    ) -> f64 {
        if self.form(Effect::Thermal) == Form::ThermalDistance {
            if self.level(Effect::Thermal) == 0.0 {
                return 0.0;
            }
            return state + (slip * speed_mps).abs() * h_s;
        }
        self.thermal_step(state, (force_n * slip * speed_mps).abs(), h_s)
    }

    /// Friction factor (1) of the sliding-speed dependence at slip (1), peak slip `x1` (1),
    /// speed (m/s) and wetness (1); 1 up to the peak.
    pub fn sliding_factor(&self, slip: f64, x1: f64, speed_mps: f64, wetness: f64) -> f64 {
        let level = self.level(Effect::SlidingVelocity);
        let t = slip.abs().min(1.0);
        if level == 0.0 || t <= x1 {
            return 1.0;
        }
        let e = RigEffect::SlidingVelocity;
        let v = speed_mps.abs();
        match self.form(e) {
            Form::SlidingHyperbolic => {
                let g = |v: f64| v / (v + SLIDING_VELOCITY_SCALE_MPS);
                1.0 - level * wetness * SLIDING_VELOCITY_DROP * (g(t * v) - g(x1 * v))
            }
            form => {
                let (drop, scale, dry) = (self.p(e, 0), self.p(e, 1), self.p(e, 2));
                let g = |v: f64| match form {
                    Form::SlidingExponential => -(-v / scale).exp_m1(),
                    _ => (v / scale).min(1.0),
                };
                let share = wetness + (1.0 - wetness) * dry;
                1.0 - level * share * drop * (g(t * v) - g(x1 * v))
            }
        }
    }

    /// The defining points of the curve at slip `slip` (1): the driving curve (s > 0)
    /// changed by the asymmetry, the braking curve as given.
    pub fn points_at(&self, points: DefiningPoints, slip: f64) -> DefiningPoints {
        let level = self.level(Effect::Asymmetry);
        if level == 0.0 || slip <= 0.0 {
            return points;
        }
        let e = RigEffect::Asymmetry;
        match self.form(e) {
            Form::AsymmetryX1 => DefiningPoints {
                x1: points.x1 * (1.0 + level * self.p(e, 0)),
                ..points
            },
            Form::AsymmetryY1 => DefiningPoints {
                y1: points.y1 * (1.0 - level * self.p(e, 0)),
                ..points
            },
            Form::AsymmetryY2 => DefiningPoints {
                y2: points.y2 * (1.0 - level * self.p(e, 0)),
                ..points
            },
            _ => DefiningPoints {
                x1: points.x1 * (1.0 + level * ASYMMETRY_SLIP),
                y1: points.y1 * (1.0 - level * ASYMMETRY_FRICTION),
                y2: points.y2 * (1.0 - level * ASYMMETRY_FRICTION),
            },
        }
    }

    /// The actual vertical load (N) for the nominal `load_n` (N) at time `t_s` (s) with
    /// the run's oscillation phase `phase_rad` (rad).
    pub fn actual_load_n(&self, load_n: f64, t_s: f64, phase_rad: f64) -> f64 {
        let level = self.level(Effect::LoadOscillation);
        if level == 0.0 {
            return load_n;
        }
        let e = RigEffect::LoadOscillation;
        match self.form(e) {
            Form::LoadSingle => {
                let omega = 2.0 * PI * self.p(e, 1);
                load_n * (1.0 + level * self.p(e, 0) * (omega * t_s + phase_rad).sin())
            }
            Form::LoadTwoTone => {
                let (a1, f1, a2, f2, p2) = (
                    self.p(e, 0),
                    self.p(e, 1),
                    self.p(e, 2),
                    self.p(e, 3),
                    self.p(e, 4),
                );
                let wave = a1 * (2.0 * PI * f1 * t_s + phase_rad).sin()
                    + a2 * (2.0 * PI * f2 * t_s + phase_rad + p2).sin();
                load_n * (1.0 + level * wave)
            }
            _ => {
                let omega = 2.0 * PI * LOAD_OSCILLATION_FREQUENCY_HZ;
                load_n
                    * (1.0 + level * LOAD_OSCILLATION_AMPLITUDE * (omega * t_s + phase_rad).sin())
            }
        }
    }

    /// The delay of the recorded force channel behind the slip (s), L·d; 0 = none.
    pub fn channel_delay_s(&self) -> f64 {
        let e = RigEffect::ChannelDelay;
        self.level(e) * self.p(e, 0)
    }
}

/// `v` rounded to 4 significant digits, for summaries.
fn round_sig(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let digits = 3 - v.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    (v * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsing() {
        let e = Effects::parse(&[
            "judder=0.3".into(),
            "thermal".into(),
            "asymmetry=strong".into(),
        ])
        .unwrap();
        assert_eq!(e.level(Effect::Judder), 0.3);
        assert_eq!(e.level(Effect::Thermal), 1.0);
        assert_eq!(e.level(Effect::Asymmetry), 2.0);
        assert_eq!(e.active().len(), 3);
        let err = Effects::parse(&["squeal=1".into()]).unwrap_err();
        assert_eq!(
            err,
            "unknown effect 'squeal' (valid: rolling_resistance, relaxation_lag, judder, thermal, \
             sliding_velocity, asymmetry, load_oscillation, channel_delay); give NAME=LEVEL, e.g. judder=0.3"
        );
        assert!(Effects::parse(&["judder=-1".into()])
            .unwrap_err()
            .contains("must be a finite number >= 0"));
        assert!(Effects::parse(&["judder=x".into()])
            .unwrap_err()
            .contains("is not a number"));
        assert!(Effects::parse(&["judder".into(), "judder=2".into()])
            .unwrap_err()
            .contains("more than once"));
        assert!(Effects::default().is_clean());
    }

    #[test]
    fn formulations() {
        let mut e = Effects::default();
        assert_eq!(e.rolling_resistance_n(25_000.0, 2.0), 0.0);
        e.set(Effect::RollingResistance, 1.0);
        assert!((e.rolling_resistance_n(25_000.0, 2.0) + 200.0).abs() < 1e-9);
        e.set(Effect::SlidingVelocity, 1.0);
        assert_eq!(e.sliding_factor(-0.1, 0.12, 4.0, 1.0), 1.0);
        assert!(e.sliding_factor(-1.0, 0.12, 4.0, 1.0) < e.sliding_factor(-1.0, 0.12, 1.0, 1.0));
        assert_eq!(e.sliding_factor(-1.0, 0.12, 4.0, 0.0), 1.0);
        e.set(Effect::Judder, 1.0);
        assert_eq!(e.judder_n(-0.1, 0.15, 25_000.0, 0.0, 1.0), 0.0);
        assert!((e.judder_n(-1.0, 0.15, 25_000.0, 0.0, PI / 2.0) - 1000.0).abs() < 1e-9);
        assert_eq!(e.judder_n(-1.0, 0.15, 25_000.0, 1.0, PI / 2.0), 0.0);
        e.set(Effect::Thermal, 1.0);
        assert!((e.thermal_factor(THERMAL_ENERGY_J) - (-1.0f64).exp()).abs() < 1e-12);
    }
}
