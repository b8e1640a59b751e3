//! Optional model-side effects: parametric extensions of the QUALITYRAIL model, each off
//! by default (every parameter 0), so a parameter file without an `[effects]` table gives
//! exactly the base model.
//!
//! | table                          | formulation (Fz load N, V speed m/s, s slip, w wetness)                          |
//! |--------------------------------|-----------------------------------------------------------------------------------|
//! | `[effects.rolling_resistance]` | extra force `−Fz·(c0 + c1·|V|)·tanh(V / 0.05 m/s)` at every slip, also at s = 0    |
//! | `[effects.relaxation_lag]`     | the curve sees a lagged slip: `ds'/dt = (s − s')·|V|/L` (contact-patch slip lag), plus the tread damping `c·(2y1/x1)·Fz·(s − s')` |
//! | `[effects.judder]`             | `a·Fz·(1 − w + k·w)·clamp((|s| − x1)/Δs, 0, 1)·sin φ`, `dφ/dt = 2π·f` (past the peak) |
//! | `[effects.thermal]`            | friction × `1 ∓ S·x/(S + x)`, x = |k|·W (− for k ≥ 0; S = 1: `1/(1 + k·W)` or `2 − 1/(1 + |k|·W)`), `dW/dt = |F|·|s|·|V| − W/τ` (sliding work W, reset per run) |
//! | `[effects.sliding_velocity]`   | past the peak friction × `1 − d(w)·(1 − exp(−(|s| − x1)·|V|/v0))`, `d = (1−w)·d_dry + w·d_wet` |
//! | `[effects.asymmetry]`          | driving curve (s > 0): x1 × (1 + a_x), y1 × (1 + a_y1), y2 × (1 + a_y2)           |
//!
//! These are the model's own formulations of the physics; the diagnosis fits them to data.
//! The states (lagged slip, sliding work, judder phase) live in [`crate::TyreState`].

use serde::{Deserialize, Serialize};

use crate::curve::{Curve, DefiningPoints};
use crate::error::ParamError;
use crate::model::{Model, Operating, Outputs};
use crate::params::Params;
use crate::state::TyreState;

/// Speed (m/s) below which the rolling resistance fades out smoothly (tanh regularisation).
pub const ROLLING_RESISTANCE_REGULARISATION_MPS: f64 = 0.05;

/// All optional effects (the `[effects]` table); the default is every effect off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct EffectParams {
    /// Rolling resistance (off when both coefficients are 0).
    #[serde(default, skip_serializing_if = "RollingResistance::is_off")]
    pub rolling_resistance: RollingResistance,
    /// Relaxation (slip) lag (off when the length is 0).
    #[serde(default, skip_serializing_if = "RelaxationLag::is_off")]
    pub relaxation_lag: RelaxationLag,
    /// Judder oscillation past the peak (off when the amplitude is 0).
    #[serde(default, skip_serializing_if = "Judder::is_off")]
    pub judder: Judder,
    /// Thermal friction drift with the sliding work (off when the sensitivity is 0).
    #[serde(default, skip_serializing_if = "Thermal::is_off")]
    pub thermal: Thermal,
    /// Sliding-velocity dependence past the peak (off when both drops are 0).
    #[serde(default, skip_serializing_if = "SlidingVelocity::is_off")]
    pub sliding_velocity: SlidingVelocity,
    /// Driving/braking asymmetry (off when all three changes are 0).
    #[serde(default, skip_serializing_if = "Asymmetry::is_off")]
    pub asymmetry: Asymmetry,
}

/// Rolling resistance: `F_rr = −Fz·(c0 + c1·|V|)·tanh(V/0.05 m/s)` (N).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RollingResistance {
    /// Rolling-resistance coefficient c0 (1): drag per unit vertical load.
    #[serde(default)]
    pub coefficient: f64,
    /// Speed coefficient c1 (s/m): extra drag per unit load and per m/s.
    #[serde(default)]
    pub speed_coefficient_spm: f64,
}

/// Relaxation lag of the slip seen by the curve, relaxation length L (m), with an optional
/// tread damping: a force c·(2·y1/x1)·Fz·(s − s′) beside the curve's at the lagged slip s′
/// (c a fraction of the initial slip stiffness), which leads the lag while the slip moves
/// (spikes at lock-up) and vanishes when it holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct RelaxationLag {
    /// Relaxation length L (m); time constant L/|V|.
    #[serde(default)]
    pub length_m: f64,
    /// Tread damping c (1), a fraction of the initial slip stiffness 2·y1/x1·Fz; 0 = none.
    #[serde(default)]
    pub damping: f64,
}

/// Judder: a force oscillation past the peak towards lock, on a dry rail and, by the
/// wet factor, on a wet one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Judder {
    /// Amplitude a (1), as a fraction of the vertical load, at full onset on a dry rail.
    #[serde(default)]
    pub amplitude: f64,
    /// Frequency f (Hz).
    #[serde(default = "judder_frequency")]
    pub frequency_hz: f64,
    /// Slip Δs past the peak over which the amplitude grows linearly to full (1).
    #[serde(default = "judder_onset")]
    pub onset_slip: f64,
    /// Wet factor k (1), in [0, 4]: the amplitude on a wet rail as a multiple of the dry
    /// one (0, the default: judder on a dry rail only).
    #[serde(default)]
    pub wet_factor: f64,
}

fn judder_frequency() -> f64 {
    20.0
}
fn judder_onset() -> f64 {
    0.1
}

impl Default for Judder {
    fn default() -> Self {
        Judder {
            amplitude: 0.0,
            frequency_hz: judder_frequency(),
            onset_slip: judder_onset(),
            wet_factor: 0.0,
        }
    }
}

/// Thermal drift: friction × (1 − S·x/(S + x)), x = k·W, with the stored sliding work W
/// (MJ) for k ≥ 0, its mirror × (1 + S·x/(S + x)), x = |k|·W, for k < 0 (friction rising
/// with sliding). The initial slope is −k per MJ; the change saturates at S, the
/// saturation (1): with S = 1 (the default) 1/(1 + k·W) and 2 − 1/(1 + |k|·W); a small S
/// with a large |k| settles within one braking (a rail cleaned or glazed by the first
/// slide).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thermal {
    /// Sensitivity k (1/MJ): relative friction loss per MJ of stored sliding work
    /// (negative: gain).
    #[serde(default)]
    pub sensitivity_per_mj: f64,
    /// Cooling time constant τ (s) of the stored sliding work.
    #[serde(default = "cooling_time")]
    pub cooling_time_s: f64,
    /// Saturation S (1), in (0, 1]: the largest relative change of the friction.
    #[serde(default = "thermal_saturation")]
    pub saturation: f64,
}

fn cooling_time() -> f64 {
    60.0
}
fn thermal_saturation() -> f64 {
    1.0
}

impl Default for Thermal {
    fn default() -> Self {
        Thermal {
            sensitivity_per_mj: 0.0,
            cooling_time_s: cooling_time(),
            saturation: thermal_saturation(),
        }
    }
}

/// Sliding-velocity dependence of the friction past the peak.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlidingVelocity {
    /// Largest relative friction drop on a dry rail, d_dry (1).
    #[serde(default)]
    pub drop_dry: f64,
    /// Largest relative friction drop on a wet rail, d_wet (1).
    #[serde(default)]
    pub drop_wet: f64,
    /// Sliding speed scale v0 (m/s) of the exponential approach to the full drop.
    #[serde(default = "sliding_scale")]
    pub velocity_mps: f64,
}

fn sliding_scale() -> f64 {
    1.0
}

impl Default for SlidingVelocity {
    fn default() -> Self {
        SlidingVelocity {
            drop_dry: 0.0,
            drop_wet: 0.0,
            velocity_mps: sliding_scale(),
        }
    }
}

/// Driving curve (s > 0) relative to the braking curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Asymmetry {
    /// Relative change a_x of the driving peak slip x1 (1).
    #[serde(default)]
    pub peak_slip: f64,
    /// Relative change a_y1 of the driving peak friction y1 (1).
    #[serde(default)]
    pub peak_friction: f64,
    /// Relative change a_y2 of the driving locked-wheel friction y2 (1).
    #[serde(default)]
    pub locked_friction: f64,
}

impl RollingResistance {
    /// Whether the effect is off (both coefficients 0).
    pub fn is_off(&self) -> bool {
        self.coefficient == 0.0 && self.speed_coefficient_spm == 0.0
    }
    /// The rolling-resistance force (N) at load (N) and speed (m/s).
    #[inline]
    pub fn force_n(&self, load_n: f64, speed_mps: f64) -> f64 {
        self.force_n_given(load_n, speed_mps, None)
    }

    /// The speed's regularised sign tanh(V/V₀) (1) that the force at `speed_mps` (m/s)
    /// uses ([`ROLLING_RESISTANCE_REGULARISATION_MPS`]).
    #[inline(always)]
    pub(crate) fn speed_sign(speed_mps: f64) -> f64 {
        (speed_mps / ROLLING_RESISTANCE_REGULARISATION_MPS).tanh()
    }

    /// [`RollingResistance::force_n`] with, if given, the speed's regularised sign
    /// ([`RollingResistance::speed_sign`] of the same speed) computed beforehand: equal
    /// bit for bit.
    #[inline(always)]
    fn force_n_given(&self, load_n: f64, speed_mps: f64, speed_sign: Option<f64>) -> f64 {
        if load_n <= 0.0 {
            return 0.0;
        }
        let drag = -load_n * (self.coefficient + self.speed_coefficient_spm * speed_mps.abs());
        if drag == 0.0 && load_n.is_finite() && speed_mps.is_finite() {
            // Off: a zero times tanh(V/V₀), whose sign is V's, without the tanh.
            return if speed_mps.is_sign_negative() { -drag } else { drag };
        }
        drag * speed_sign.unwrap_or_else(|| Self::speed_sign(speed_mps))
    }
}

impl RelaxationLag {
    /// Whether the effect is off (length 0).
    pub fn is_off(&self) -> bool {
        self.length_m == 0.0
    }
}

impl Judder {
    /// Whether the effect is off (amplitude 0).
    pub fn is_off(&self) -> bool {
        self.amplitude == 0.0
    }
    /// The weight (1) at slip `slip` (1) with peak slip `x1` (1) and wetness w (1): the
    /// onset ramp × ((1 − w) + k·w), k the wet factor.
    #[inline]
    pub fn weight(&self, slip: f64, x1: f64, wetness: f64) -> f64 {
        let past = slip.abs().min(1.0) - x1;
        let ramp = if self.onset_slip > 0.0 {
            (past / self.onset_slip).clamp(0.0, 1.0)
        } else if past > 0.0 {
            1.0
        } else {
            0.0
        };
        let w = wetness.clamp(0.0, 1.0);
        if self.wet_factor == 0.0 {
            ramp * (1.0 - w)
        } else {
            ramp * ((1.0 - w) + self.wet_factor * w)
        }
    }
}

impl Thermal {
    /// Whether the effect is off (sensitivity 0).
    pub fn is_off(&self) -> bool {
        self.sensitivity_per_mj == 0.0
    }
    /// The friction factor (1) for the stored sliding work `work_j` (J), x = |k|·W (W in
    /// MJ): 1 − S·x/(S + x) for k ≥ 0 (sliding glazes the rail or heats the tread:
    /// friction falls), its mirror 1 + S·x/(S + x) for k < 0 (sliding cleans the rail:
    /// friction rises); both 1 − k·W to first order, the change at most S. With S = 1,
    /// 1/(1 + k·W) and 2 − 1/(1 + |k|·W), computed as those.
    #[inline]
    pub fn factor(&self, work_j: f64) -> f64 {
        let k = self.sensitivity_per_mj;
        if k == 0.0 && work_j != f64::INFINITY {
            // Off: 1/(1 + 0·W) is exactly 1 (for W = +∞ it is NaN), without the division.
            return 1.0;
        }
        let x = k.abs() * work_j.max(0.0) * 1e-6;
        let sat = self.saturation;
        if sat == 1.0 {
            let drop = 1.0 / (1.0 + x);
            return if k >= 0.0 { drop } else { 2.0 - drop };
        }
        // x = +∞ (no cooling and endless sliding): the limit S, not ∞/∞.
        let change = if x == f64::INFINITY { sat } else { sat * x / (sat + x) };
        if k >= 0.0 {
            1.0 - change
        } else {
            1.0 + change
        }
    }
}

impl SlidingVelocity {
    /// Whether the effect is off (both drops 0).
    pub fn is_off(&self) -> bool {
        self.drop_dry == 0.0 && self.drop_wet == 0.0
    }
    /// The friction factor (1) at slip (1), peak slip `x1` (1), speed (m/s), wetness (1).
    #[inline]
    pub fn factor(&self, slip: f64, x1: f64, speed_mps: f64, wetness: f64) -> f64 {
        let past = slip.abs().min(1.0) - x1;
        if past <= 0.0 {
            return 1.0;
        }
        let w = wetness.clamp(0.0, 1.0);
        let drop = (1.0 - w) * self.drop_dry + w * self.drop_wet;
        let v = past * speed_mps.abs() / self.velocity_mps;
        if drop == 0.0 && v >= 0.0 {
            // Off: 1 + 0·(e^−v − 1) with e^−v − 1 in [−1, 0] is exactly 1, without the
            // exponential.
            return 1.0;
        }
        1.0 + drop * (-v).exp_m1()
    }
}

impl Asymmetry {
    /// Whether the effect is off (all changes 0).
    pub fn is_off(&self) -> bool {
        self.peak_slip == 0.0 && self.peak_friction == 0.0 && self.locked_friction == 0.0
    }
    /// The points of the curve used at slip `slip` (1): changed for driving (s > 0).
    #[inline]
    pub fn points(&self, p: DefiningPoints, slip: f64) -> DefiningPoints {
        if slip <= 0.0 {
            return p;
        }
        DefiningPoints {
            x1: p.x1 * (1.0 + self.peak_slip),
            y1: p.y1 * (1.0 + self.peak_friction),
            y2: p.y2 * (1.0 + self.locked_friction),
        }
    }
}

impl EffectParams {
    /// Whether every effect is off (the base model).
    pub fn is_off(&self) -> bool {
        self.rolling_resistance.is_off()
            && self.relaxation_lag.is_off()
            && self.judder.is_off()
            && self.thermal.is_off()
            && self.sliding_velocity.is_off()
            && self.asymmetry.is_off()
    }

    /// Whether an effect that carries a state of [`crate::TyreState`] is on (the relaxation
    /// lag's lagged slip, the thermal effect's stored work, the judder's phase): without one
    /// (and without a relaxation length) every output is the steady one.
    pub fn has_state(&self) -> bool {
        !(self.relaxation_lag.is_off() && self.judder.is_off() && self.thermal.is_off())
    }

    /// The names of the effects that are on, e.g. `["rolling_resistance"]`.
    pub fn active(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        for (on, name) in [
            (!self.rolling_resistance.is_off(), "rolling_resistance"),
            (!self.relaxation_lag.is_off(), "relaxation_lag"),
            (!self.judder.is_off(), "judder"),
            (!self.thermal.is_off(), "thermal"),
            (!self.sliding_velocity.is_off(), "sliding_velocity"),
            (!self.asymmetry.is_off(), "asymmetry"),
        ] {
            if on {
                out.push(name);
            }
        }
        out
    }
}

fn check(ok: bool, field: &str, value: f64, message: &str) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(field, Some(value), message.to_string()))
    }
}

/// The rules of the `[effects]` table (finiteness is checked with every coefficient).
pub fn validate(p: &Params) -> Result<(), ParamError> {
    let e = &p.effects;
    let rr = &e.rolling_resistance;
    check((0.0..=0.2).contains(&rr.coefficient), "effects.rolling_resistance.coefficient", rr.coefficient, "must be in [0, 0.2]")?;
    check((0.0..=0.1).contains(&rr.speed_coefficient_spm), "effects.rolling_resistance.speed_coefficient_spm", rr.speed_coefficient_spm, "must be in [0, 0.1] s/m")?;
    let l = e.relaxation_lag.length_m;
    check((0.0..=10.0).contains(&l), "effects.relaxation_lag.length_m", l, "must be in [0, 10] m")?;
    let c = e.relaxation_lag.damping;
    check((0.0..=1.0).contains(&c), "effects.relaxation_lag.damping", c, "must be in [0, 1]")?;
    let j = &e.judder;
    check((0.0..=1.0).contains(&j.amplitude), "effects.judder.amplitude", j.amplitude, "must be in [0, 1]")?;
    check(j.frequency_hz > 0.0 && j.frequency_hz <= 1000.0, "effects.judder.frequency_hz", j.frequency_hz, "must be in (0, 1000] Hz")?;
    check((0.0..=1.0).contains(&j.onset_slip), "effects.judder.onset_slip", j.onset_slip, "must be in [0, 1]")?;
    check((0.0..=4.0).contains(&j.wet_factor), "effects.judder.wet_factor", j.wet_factor, "must be in [0, 4]")?;
    let t = &e.thermal;
    check((-100.0..=100.0).contains(&t.sensitivity_per_mj), "effects.thermal.sensitivity_per_mj", t.sensitivity_per_mj, "must be in [-100, 100] per MJ")?;
    check(t.cooling_time_s > 0.0 && t.cooling_time_s <= 1e5, "effects.thermal.cooling_time_s", t.cooling_time_s, "must be in (0, 1e5] s")?;
    check(t.saturation > 0.0 && t.saturation <= 1.0, "effects.thermal.saturation", t.saturation, "must be in (0, 1]")?;
    let s = &e.sliding_velocity;
    check((0.0..0.9).contains(&s.drop_dry), "effects.sliding_velocity.drop_dry", s.drop_dry, "must be in [0, 0.9)")?;
    check((0.0..0.9).contains(&s.drop_wet), "effects.sliding_velocity.drop_wet", s.drop_wet, "must be in [0, 0.9)")?;
    check(s.velocity_mps > 0.0 && s.velocity_mps <= 100.0, "effects.sliding_velocity.velocity_mps", s.velocity_mps, "must be in (0, 100] m/s")?;
    let a = &e.asymmetry;
    for (name, v) in [
        ("effects.asymmetry.peak_slip", a.peak_slip),
        ("effects.asymmetry.peak_friction", a.peak_friction),
        ("effects.asymmetry.locked_friction", a.locked_friction),
    ] {
        check(v > -0.9 && v < 2.0, name, v, "must be in (-0.9, 2)")?;
    }
    if !a.is_off() {
        let surfaces = crate::surfaces::Surfaces::new(p);
        let v = &p.validity;
        for load in [v.load_min_n, p.reference.load_n, v.load_max_n] {
            for speed in [v.speed_min_mps, p.reference.speed_mps, v.speed_max_mps] {
                for w in [0.0, 0.5, 1.0] {
                    let d = a.points(surfaces.points(load, speed, w), 1.0);
                    if !(d.x1 > 0.0 && d.x1 < 1.0 && d.tangent_slip().is_some()) {
                        return Err(ParamError::new(
                            "effects.asymmetry.peak_slip",
                            Some(a.peak_slip),
                            format!(
                                "the driving curve has no valid shape at load {load} N, speed {speed} m/s, \
                                 wetness {w} (x1 = {:.4}, y1 = {:.4}, y2 = {:.4})",
                                d.x1, d.y1, d.y2
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The curve force with the effects at `state` and `op`: (force N, slip stiffness N, the
/// points as the effects make them (thermal's scaled y1 and y2 included, which the outputs
/// report), the slip the curve sees 1). `base` are the model's defining points at `op`'s
/// load, speed and wetness (`model.points(op.load_n, op.speed_mps, op.wetness)`): they
/// depend on nothing else (no state), so a caller evaluating several slips or states there
/// computes them once.
#[inline]
fn curve(model: &Model, state: &TyreState, op: &Operating, base: DefiningPoints) -> (f64, f64, DefiningPoints, f64) {
    curve_reusing(model, state, op, base, None)
}

/// [`curve`] with `base_curve`, if given, the curve through `base` sanitized
/// (`Curve::new(base.sanitized())`): used instead of a fresh one where the asymmetry
/// leaves the points as they are (bit for bit), as on a braking; the thermal factor
/// scales the curve's force and slope, not the points it is evaluated from.
#[inline(always)]
fn curve_reusing(
    model: &Model,
    state: &TyreState,
    op: &Operating,
    base: DefiningPoints,
    base_curve: Option<&Curve>,
) -> (f64, f64, DefiningPoints, f64) {
    let e = &model.params().effects;
    let slip = if e.relaxation_lag.is_off() { op.slip } else { state.slip_lag };
    let mut p = e.asymmetry.points(base, slip);
    // The thermal factor k scales y1 and y2, so it scales the whole curve: x0 depends on
    // y2/y1 only, and μ and its slope are linear in (y1, y2) at a fixed x0. So the curve
    // of the unscaled points is evaluated (the held one where the asymmetry leaves the
    // points as they are) and its force times k; along a run, only k and that product
    // wait for the stored work, not the curve's divisions and square root.
    let (mu, slope) = match base_curve {
        Some(c) if same_bits(&p, &base) => c.mu_and_slope(slip),
        _ => p.mu_and_slope(slip),
    };
    let g = e.sliding_velocity.factor(slip, p.x1, op.speed_mps, op.wetness);
    let load = op.load_n.max(0.0);
    // Off, the factor is 1 whatever the stored work (`factor` gives NaN for +∞ work).
    let k = if e.thermal.is_off() { 1.0 } else { e.thermal.factor(state.sliding_work_j) };
    p.y1 *= k;
    p.y2 *= k;
    ((mu * g * load) * k, (slope * g * load) * k, p, slip)
}

/// Whether two point sets are equal bit for bit.
#[inline(always)]
fn same_bits(a: &DefiningPoints, b: &DefiningPoints) -> bool {
    (a.x1.to_bits() == b.x1.to_bits()) & (a.y1.to_bits() == b.y1.to_bits()) & (a.y2.to_bits() == b.y2.to_bits())
}

/// The decay factors of one step of the effect states, which depend on the step and the
/// speed only (and the model): computed once for each step and speed by a caller that
/// meets them again ([`crate::stepper::Stepper`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Decays {
    /// Approach 1 − exp(−h·|V|/σ) of the base force lag (1); 0 without one.
    pub force: f64,
    /// Cooling exp(−h/τ) of the thermal effect's stored work (1); 0 with thermal off.
    pub work: f64,
    /// Approach 1 − exp(−h·|V|/L) of the lagged slip (1); 0 with the slip lag off.
    pub slip: f64,
    /// The rolling resistance's regularised sign of the speed
    /// ([`RollingResistance::speed_sign`], 1); 0 with the rolling resistance off.
    pub speed_sign: f64,
}

impl Decays {
    /// The factors of `model` for a step of `h_s` (s) at bounded `op`'s speed.
    #[inline]
    pub(crate) fn of(model: &Model, op: &Operating, h_s: f64) -> Decays {
        let e = &model.params().effects;
        let h = h_s.max(0.0);
        let sigma = model.relaxation_length_m();
        Decays {
            force: if sigma > 0.0 { crate::state::approach(op.speed_mps, sigma, h) } else { 0.0 },
            work: if e.thermal.is_off() { 0.0 } else { (-h / e.thermal.cooling_time_s).exp() },
            slip: if e.relaxation_lag.is_off() {
                0.0
            } else {
                let x = h * op.speed_mps.abs() / e.relaxation_lag.length_m;
                -(-x).exp_m1()
            },
            speed_sign: if e.rolling_resistance.is_off() { 0.0 } else { RollingResistance::speed_sign(op.speed_mps) },
        }
    }
}

/// The force (N) with the effects that do not lag (rolling resistance, judder) added to
/// the curve force `curve_n` (N).
#[inline]
fn extras(model: &Model, state: &TyreState, op: &Operating, slip: f64, p: &DefiningPoints, speed_sign: Option<f64>) -> f64 {
    let e = &model.params().effects;
    let x1 = p.x1;
    let mut f = e.rolling_resistance.force_n_given(op.load_n, op.speed_mps, speed_sign);
    let lag = &e.relaxation_lag;
    if lag.damping != 0.0 && !lag.is_off() {
        // The initial slip stiffness of the points the curve used, times the lag of the
        // slips within ±1, the range the curve sees (min/max: a NaN slip gives the limit).
        #[allow(clippy::manual_clamp)]
        let within = |s: f64| s.min(1.0).max(-1.0);
        f += lag.damping * 2.0 * p.y1 / x1 * op.load_n * (within(op.slip) - within(slip));
    }
    if !e.judder.is_off() && op.load_n > 0.0 {
        f += e.judder.amplitude
            * op.load_n
            * e.judder.weight(slip, x1, op.wetness)
            * state.judder_phase_rad.sin();
    }
    f
}

/// The model's defining points at `op`'s load, speed and wetness (1).
#[inline]
fn base_points(model: &Model, op: &Operating) -> DefiningPoints {
    model.points(op.load_n, op.speed_mps, op.wetness)
}

/// Outputs with the effects on (called by [`Model::output`] when any effect is on).
pub fn output(model: &Model, state: &TyreState, op: &Operating) -> Outputs {
    output_with(model, state, op, base_points(model, op))
}

/// [`output`] with the defining points `base` at `op`'s load, speed and wetness given
/// (as `model.points(op.load_n, op.speed_mps, op.wetness)` returns them).
pub fn output_with(model: &Model, state: &TyreState, op: &Operating, base: DefiningPoints) -> Outputs {
    outputs_of(model, state, op, curve(model, state, op, base), None)
}

/// The outputs at `state` and `op` from the [`curve`] there (`curved`, as `curve`
/// returns it: force N, slip stiffness N, points, slip seen 1).
#[inline(always)]
fn outputs_of(model: &Model, state: &TyreState, op: &Operating, curved: (f64, f64, DefiningPoints, f64), speed_sign: Option<f64>) -> Outputs {
    let (_, stiffness_n, p, _) = curved;
    let lifted = op.load_n <= 0.0;
    let force_n = force_of(model, state, op, curved, speed_sign);
    Outputs {
        force_n,
        mu: if lifted { 0.0 } else { force_n / op.load_n },
        slip_stiffness_n: if lifted { 0.0 } else { stiffness_n },
        x1: p.x1,
        y1: p.y1,
        y2: p.y2,
        x0: p.tangent_slip().unwrap_or(1.0),
    }
}

/// The force output (N) at `state` and `op` from the [`curve`] there (`curved`, as in
/// [`outputs_of`]): the lagged force where the model has a force lag, else the curve
/// force, with the [`extras`]; 0 with the wheel lifted.
#[inline(always)]
fn force_of(model: &Model, state: &TyreState, op: &Operating, curved: (f64, f64, DefiningPoints, f64), speed_sign: Option<f64>) -> f64 {
    let (curve_n, _, p, slip) = curved;
    let lifted = op.load_n <= 0.0;
    let curve_n = if model.relaxation_length_m() > 0.0 {
        if lifted {
            0.0
        } else {
            state.force_n
        }
    } else {
        curve_n
    };
    if lifted {
        0.0
    } else {
        curve_n + extras(model, state, op, slip, &p, speed_sign)
    }
}

/// [`output_with`] at `state`, then [`advance_with`] of `state` over `h_s` (s) with `op`
/// held: equal to the two calls bit for bit, with the curve at `state` and `op`, which
/// both need, computed once (the step of a simulation along sampled inputs: the output
/// at a sample, then the state carried to the next one).
#[inline]
pub fn output_and_advance_with(model: &Model, state: &mut TyreState, op: &Operating, h_s: f64, base: DefiningPoints) -> Outputs {
    step::<AllOutputs>(model, state, op, h_s, base, None, &Decays::of(model, op, h_s))
}

/// What a step ([`step`]) returns of the curve at the state before it: every output, or
/// the force alone. A trait rather than a closure, so that its `#[inline(always)]` holds
/// wherever the step is inlined (a closure called from two loops was left out of line:
/// one call per sample).
pub(crate) trait StepOutput {
    /// The result: [`Outputs`], or (force N, x1 1).
    type Out;
    /// The result at `state` and `op` from the curve there (`curved`, as [`curve`]
    /// returns it) with the step's `decays`.
    fn of(model: &Model, state: &TyreState, op: &Operating, curved: (f64, f64, DefiningPoints, f64), decays: &Decays) -> Self::Out;
}

/// Every output ([`output_with`]'s).
pub(crate) struct AllOutputs;

impl StepOutput for AllOutputs {
    type Out = Outputs;
    #[inline(always)]
    fn of(model: &Model, state: &TyreState, op: &Operating, curved: (f64, f64, DefiningPoints, f64), decays: &Decays) -> Outputs {
        outputs_of(model, state, op, curved, Some(decays.speed_sign))
    }
}

/// The force output (N) and the peak slip x1 (1), bit for bit [`AllOutputs`]' `force_n` and
/// `x1`, without the other outputs (μ's division and x0's square root are not computed).
pub(crate) struct ForceOnly;

impl StepOutput for ForceOnly {
    type Out = (f64, f64);
    #[inline(always)]
    fn of(model: &Model, state: &TyreState, op: &Operating, curved: (f64, f64, DefiningPoints, f64), decays: &Decays) -> (f64, f64) {
        (force_of(model, state, op, curved, Some(decays.speed_sign)), curved.2.x1)
    }
}

/// [`output_and_advance_with`] with, if given, the sanitized curve through `base` (see
/// [`curve_reusing`]) and the step's `decays` ([`Decays::of`] for `op` and `h_s`) known,
/// returning `O`'s part of the outputs: the curve at `state` and `op`, what `O` makes of
/// it (at the state before the step), then the state carried over `h_s` (s).
#[inline(always)]
pub(crate) fn step<O: StepOutput>(
    model: &Model,
    state: &mut TyreState,
    op: &Operating,
    h_s: f64,
    base: DefiningPoints,
    base_curve: Option<&Curve>,
    decays: &Decays,
) -> O::Out {
    let curved = curve_reusing(model, state, op, base, base_curve);
    let out = O::of(model, state, op, curved, decays);
    let curve_n = if state.slip_lag.is_finite() {
        curved.0
    } else {
        // `advance_with` resets the lagged slip first, so its curve differs from the output's.
        state.slip_lag = op.slip;
        curve_reusing(model, state, op, base, base_curve).0
    };
    advance_from(model, state, op, h_s, curve_n, decays);
    out
}

/// The equilibrium state at `op` with the effects (lagged slip = slip, no stored work,
/// judder phase 0, lagged force = the steady curve force).
pub fn initial_state(model: &Model, op: &Operating) -> TyreState {
    initial_state_with(model, op, base_points(model, op))
}

/// [`initial_state`] with the defining points `base` at `op` given (see [`output_with`]).
pub fn initial_state_with(model: &Model, op: &Operating, base: DefiningPoints) -> TyreState {
    equilibrium(model, op, base).0
}

/// Steady outputs with the effects (equilibrium state at `op`).
pub fn steady(model: &Model, op: &Operating) -> Outputs {
    steady_with(model, op, base_points(model, op))
}

/// [`steady`] with the defining points `base` at `op` given (see [`output_with`]).
pub fn steady_with(model: &Model, op: &Operating, base: DefiningPoints) -> Outputs {
    let (state, curved) = equilibrium(model, op, base);
    outputs_of(model, &state, op, curved, None)
}

/// The steady force (N) with the effects at `op`: [`steady`]'s `force_n` bit for bit,
/// without the outputs besides.
pub fn steady_force(model: &Model, op: &Operating) -> f64 {
    steady_force_with(model, op, base_points(model, op), None)
}

/// [`steady_force`] with the defining points `base` at `op` given and, if given, the
/// sanitized curve through them (see [`curve_reusing`]).
#[inline(always)]
pub(crate) fn steady_force_with(model: &Model, op: &Operating, base: DefiningPoints, base_curve: Option<&Curve>) -> f64 {
    let (state, curved) = equilibrium_reusing(model, op, base, base_curve);
    let (curve_n, _, p, slip) = curved;
    // As `outputs_of` with the state's force the curve's (lagged or not).
    if op.load_n <= 0.0 {
        0.0
    } else {
        curve_n + extras(model, &state, op, slip, &p, None)
    }
}

/// The equilibrium state at `op` ([`initial_state_with`]) with the [`curve`] there,
/// computed once: the curve does not read the state's force, the only part of the
/// state the curve's force sets.
#[inline(always)]
fn equilibrium(model: &Model, op: &Operating, base: DefiningPoints) -> (TyreState, (f64, f64, DefiningPoints, f64)) {
    equilibrium_reusing(model, op, base, None)
}

/// [`equilibrium`] with, if given, the sanitized curve through `base` (see [`curve_reusing`]).
#[inline(always)]
fn equilibrium_reusing(model: &Model, op: &Operating, base: DefiningPoints, base_curve: Option<&Curve>) -> (TyreState, (f64, f64, DefiningPoints, f64)) {
    let mut state = TyreState {
        force_n: 0.0,
        slip_lag: op.slip,
        sliding_work_j: 0.0,
        judder_phase_rad: 0.0,
    };
    let curved = curve_reusing(model, &state, op, base, base_curve);
    state.force_n = curved.0;
    (state, curved)
}

/// Advances the effect states and the lagged force over `h_s` (s) with `op` held: exact
/// for the slip lag, the base force lag and the cooling with constant sliding power.
pub fn advance(model: &Model, state: &mut TyreState, op: &Operating, h_s: f64) {
    advance_with(model, state, op, h_s, base_points(model, op))
}

/// [`advance`] with the defining points `base` at `op` given (see [`output_with`]).
pub fn advance_with(model: &Model, state: &mut TyreState, op: &Operating, h_s: f64, base: DefiningPoints) {
    if !state.slip_lag.is_finite() {
        state.slip_lag = op.slip;
    }
    let (curve_n, _, _, _) = curve(model, state, op, base);
    advance_from(model, state, op, h_s, curve_n, &Decays::of(model, op, h_s));
}

/// Advances `state` over `h_s` (s) with `op` held, from the curve force `curve_n` (N) at
/// `state` (finite lagged slip) and `op` ([`curve`]), with the step's `decays`
/// ([`Decays::of`]).
#[inline(always)]
fn advance_from(model: &Model, state: &mut TyreState, op: &Operating, h_s: f64, curve_n: f64, decays: &Decays) {
    let e = &model.params().effects;
    let h = h_s.max(0.0);
    // Base force lag (the model's own relaxation length) on the curve force.
    let sigma = model.relaxation_length_m();
    state.force_n = if sigma <= 0.0 || op.load_n <= 0.0 || !state.force_n.is_finite() {
        curve_n
    } else {
        crate::state::relax_by(state.force_n, curve_n, decays.force)
    };
    if !e.thermal.is_off() {
        // min/max rather than clamp: a NaN slip gives the limit, not NaN.
        #[allow(clippy::manual_clamp)]
        let power_w = (curve_n * op.slip.min(1.0).max(-1.0) * op.speed_mps).abs();
        let tau = e.thermal.cooling_time_s;
        let target = power_w * tau;
        let w = if state.sliding_work_j.is_finite() { state.sliding_work_j } else { 0.0 };
        state.sliding_work_j = target + (w - target) * decays.work;
    }
    if !e.relaxation_lag.is_off() {
        state.slip_lag += (op.slip - state.slip_lag) * decays.slip;
    }
    if !e.judder.is_off() {
        let phase = state.judder_phase_rad + 2.0 * std::f64::consts::PI * e.judder.frequency_hz * h;
        state.judder_phase_rad = if phase.is_finite() { phase % (2.0 * std::f64::consts::PI) } else { 0.0 };
    }
}

/// ∂outputs/∂(slip, load, speed, wetness) with the effects on, by central differences of
/// [`output`] at the state held (units: output unit per input unit).
pub fn output_partials(model: &Model, state: &TyreState, op: &Operating) -> [Outputs; 4] {
    let steps = [1e-6, 1e-3 * op.load_n.abs().max(1.0), 1e-6 * op.speed_mps.abs().max(1.0), 1e-6];
    let mut out = [Outputs::default(); 4];
    for (k, h) in steps.into_iter().enumerate() {
        let mut a = *op;
        let mut b = *op;
        match k {
            0 => {
                a.slip -= h;
                b.slip += h;
            }
            1 => {
                a.load_n -= h;
                b.load_n += h;
            }
            2 => {
                a.speed_mps -= h;
                b.speed_mps += h;
            }
            _ => {
                a.wetness -= h;
                b.wetness += h;
            }
        }
        let (fa, fb) = (output(model, state, &a), output(model, state, &b));
        let d = |x: f64, y: f64| (y - x) / (2.0 * h);
        out[k] = Outputs {
            force_n: d(fa.force_n, fb.force_n),
            mu: d(fa.mu, fb.mu),
            slip_stiffness_n: d(fa.slip_stiffness_n, fb.slip_stiffness_n),
            x1: d(fa.x1, fb.x1),
            y1: d(fa.y1, fb.y1),
            y2: d(fa.y2, fb.y2),
            x0: d(fa.x0, fb.x0),
        };
    }
    out
}
