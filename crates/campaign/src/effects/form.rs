//! The functional forms of each truth-side effect ([`Form`]) and their parameters
//! ([`ParamSpec`]): the formulas are in the table of the [`effects`](super) module.

use std::fmt;

use super::RigEffect;

/// One parameter of a form: its name, unit, the range it is drawn from and its nominal
/// value (used until the parameters are drawn, see [`super::Effects::drawn`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// Name in summaries, e.g. `frequency_hz`.
    pub name: &'static str,
    /// Unit, e.g. `Hz`, `1`, `m`, `s/m`.
    pub unit: &'static str,
    /// Lower end of the drawn magnitude (the unit above).
    pub lo: f64,
    /// Upper end of the drawn magnitude (the unit above); `lo == hi` = fixed, not drawn.
    pub hi: f64,
    /// Value before drawing (the unit above), sign included.
    pub nominal: f64,
    /// Whether the sign is drawn too (magnitude uniform in [lo, hi], sign ± with equal
    /// probability).
    pub signed: bool,
    /// Whether it is drawn per run (from the run's seed) rather than per campaign.
    pub per_run: bool,
}

/// A fixed parameter (not drawn).
const fn fixed(name: &'static str, unit: &'static str, value: f64) -> ParamSpec {
    ParamSpec {
        name,
        unit,
        lo: value,
        hi: value,
        nominal: value,
        signed: false,
        per_run: false,
    }
}

/// A parameter drawn per campaign, uniform in [lo, hi].
const fn campaign(
    name: &'static str,
    unit: &'static str,
    lo: f64,
    hi: f64,
    nominal: f64,
) -> ParamSpec {
    ParamSpec {
        name,
        unit,
        lo,
        hi,
        nominal,
        signed: false,
        per_run: false,
    }
}

/// A parameter drawn per campaign, magnitude uniform in [lo, hi] with a random sign.
const fn signed(
    name: &'static str,
    unit: &'static str,
    lo: f64,
    hi: f64,
    nominal: f64,
) -> ParamSpec {
    ParamSpec {
        name,
        unit,
        lo,
        hi,
        nominal,
        signed: true,
        per_run: false,
    }
}

/// A parameter drawn per run, uniform in [lo, hi].
const fn per_run(
    name: &'static str,
    unit: &'static str,
    lo: f64,
    hi: f64,
    nominal: f64,
) -> ParamSpec {
    ParamSpec {
        name,
        unit,
        lo,
        hi,
        nominal,
        signed: false,
        per_run: true,
    }
}

/// Largest number of parameters of one form.
pub const MAX_PARAMS: usize = 5;

/// One functional form of one effect (see the table of the [`effects`](super) module for
/// each formula). The first form of each effect is today's rig (the default).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Form {
    /// `rolling_resistance@constant` (default): c·Fz.
    RollingConstant,
    /// `rolling_resistance@speed_linear`: (c0 + c1·|V|)·Fz.
    RollingSpeedLinear,
    /// `rolling_resistance@load_power` (held out): c·Fz·(Fz / 25 kN)^(−e).
    RollingLoadPower,
    /// `relaxation_lag@force_lag` (default): first-order lag of the force.
    LagForce,
    /// `relaxation_lag@slip_lag`: the curve sees a first-order lagged slip.
    LagSlip,
    /// `relaxation_lag@load_length` (held out): force lag, length ∝ load.
    LagLoadLength,
    /// `judder@narrow_18hz` (default): 18 Hz, 1 Hz wide.
    JudderNarrow,
    /// `judder@random_frequency`: frequency and bandwidth drawn per run.
    JudderRandomFrequency,
    /// `judder@late_onset`: onset slip past the peak drawn per run.
    JudderLateOnset,
    /// `judder@gaussian`: narrow-band Gaussian noise (a random envelope), on both rails.
    JudderGaussian,
    /// `judder@speed_tuned` (held out): frequency rising with speed.
    JudderSpeedTuned,
    /// `thermal@exp_glazing` (default): × exp(−E / 2 MJ).
    ThermalExp,
    /// `thermal@saturating`: × (1 + k·E/(E + E0)), k of either sign.
    ThermalSaturating,
    /// `thermal@distance_drift` (held out): linear in the sliding distance, either sign.
    ThermalDistance,
    /// `sliding_velocity@hyperbolic_wet` (default): v/(v + 1 m/s), wet only.
    SlidingHyperbolic,
    /// `sliding_velocity@exponential`: 1 − exp(−v/v0), wet and partly dry.
    SlidingExponential,
    /// `sliding_velocity@linear_saturating` (held out): min(v/v1, 1), wet and partly dry.
    SlidingLinearSaturating,
    /// `asymmetry@all` (default): x1, y1 and y2 of the driving curve.
    AsymmetryAll,
    /// `asymmetry@x1_only`: the driving peak slip only.
    AsymmetryX1,
    /// `asymmetry@y1_only`: the driving peak friction only.
    AsymmetryY1,
    /// `asymmetry@y2_only` (held out): the driving locked friction only.
    AsymmetryY2,
    /// `load_oscillation@bounce_2_5hz` (default): one tone at 2.5 Hz.
    LoadBounce,
    /// `load_oscillation@single`: one tone, frequency and amplitude drawn.
    LoadSingle,
    /// `load_oscillation@two_tone` (held out): two tones, random relative phase per run.
    LoadTwoTone,
    /// `channel_delay@constant` (default): one delay for the campaign.
    DelayConstant,
    /// `channel_delay@per_run` (held out): a delay drawn per run.
    DelayPerRun,
}

impl Form {
    /// Every form, grouped by effect in the order of [`RigEffect::ALL`], the default first.
    pub const ALL: [Form; 26] = [
        Form::RollingConstant,
        Form::RollingSpeedLinear,
        Form::RollingLoadPower,
        Form::LagForce,
        Form::LagSlip,
        Form::LagLoadLength,
        Form::JudderNarrow,
        Form::JudderRandomFrequency,
        Form::JudderLateOnset,
        Form::JudderGaussian,
        Form::JudderSpeedTuned,
        Form::ThermalExp,
        Form::ThermalSaturating,
        Form::ThermalDistance,
        Form::SlidingHyperbolic,
        Form::SlidingExponential,
        Form::SlidingLinearSaturating,
        Form::AsymmetryAll,
        Form::AsymmetryX1,
        Form::AsymmetryY1,
        Form::AsymmetryY2,
        Form::LoadBounce,
        Form::LoadSingle,
        Form::LoadTwoTone,
        Form::DelayConstant,
        Form::DelayPerRun,
    ];

    /// The effect this form belongs to.
    pub fn effect(self) -> RigEffect {
        use Form::*;
        match self {
            RollingConstant | RollingSpeedLinear | RollingLoadPower => RigEffect::RollingResistance,
            LagForce | LagSlip | LagLoadLength => RigEffect::RelaxationLag,
            JudderNarrow | JudderRandomFrequency | JudderLateOnset | JudderGaussian | JudderSpeedTuned => {
                RigEffect::Judder
            }
            ThermalExp | ThermalSaturating | ThermalDistance => RigEffect::Thermal,
            SlidingHyperbolic | SlidingExponential | SlidingLinearSaturating => {
                RigEffect::SlidingVelocity
            }
            AsymmetryAll | AsymmetryX1 | AsymmetryY1 | AsymmetryY2 => RigEffect::Asymmetry,
            LoadBounce | LoadSingle | LoadTwoTone => RigEffect::LoadOscillation,
            DelayConstant | DelayPerRun => RigEffect::ChannelDelay,
        }
    }

    /// The forms of `effect`, the default (today's rig) first.
    pub fn all_for(effect: impl Into<RigEffect>) -> Vec<Form> {
        let effect = effect.into();
        Form::ALL
            .into_iter()
            .filter(|f| f.effect() == effect)
            .collect()
    }

    /// The default form of `effect`: today's rig.
    pub fn default_for(effect: impl Into<RigEffect>) -> Form {
        Form::all_for(effect)[0]
    }

    /// The held-out form of `effect` (one per effect): never to be used for tuning a
    /// diagnosis, so a bench can report it separately.
    pub fn held_out(effect: impl Into<RigEffect>) -> Form {
        match effect.into() {
            RigEffect::RollingResistance => Form::RollingLoadPower,
            RigEffect::RelaxationLag => Form::LagLoadLength,
            RigEffect::Judder => Form::JudderSpeedTuned,
            RigEffect::Thermal => Form::ThermalDistance,
            RigEffect::SlidingVelocity => Form::SlidingLinearSaturating,
            RigEffect::Asymmetry => Form::AsymmetryY2,
            RigEffect::LoadOscillation => Form::LoadTwoTone,
            RigEffect::ChannelDelay => Form::DelayPerRun,
        }
    }

    /// Whether this is its effect's held-out form.
    pub fn is_held_out(self) -> bool {
        Form::held_out(self.effect()) == self
    }

    /// Whether this is its effect's default form (today's rig).
    pub fn is_default(self) -> bool {
        Form::default_for(self.effect()) == self
    }

    /// The forms of `effect` that may be used for tuning (all but the held-out one).
    pub fn tuning_for(effect: impl Into<RigEffect>) -> Vec<Form> {
        Form::all_for(effect)
            .into_iter()
            .filter(|f| !f.is_held_out())
            .collect()
    }

    /// The name on the command line (after `@`), unique within the effect.
    pub fn name(self) -> &'static str {
        use Form::*;
        match self {
            RollingConstant => "constant",
            RollingSpeedLinear => "speed_linear",
            RollingLoadPower => "load_power",
            LagForce => "force_lag",
            LagSlip => "slip_lag",
            LagLoadLength => "load_length",
            JudderNarrow => "narrow_18hz",
            JudderRandomFrequency => "random_frequency",
            JudderLateOnset => "late_onset",
            JudderGaussian => "gaussian",
            JudderSpeedTuned => "speed_tuned",
            ThermalExp => "exp_glazing",
            ThermalSaturating => "saturating",
            ThermalDistance => "distance_drift",
            SlidingHyperbolic => "hyperbolic_wet",
            SlidingExponential => "exponential",
            SlidingLinearSaturating => "linear_saturating",
            AsymmetryAll => "all",
            AsymmetryX1 => "x1_only",
            AsymmetryY1 => "y1_only",
            AsymmetryY2 => "y2_only",
            LoadBounce => "bounce_2_5hz",
            LoadSingle => "single",
            LoadTwoTone => "two_tone",
            DelayConstant => "constant",
            DelayPerRun => "per_run",
        }
    }

    /// The form of `effect` called `name` (as [`Form::name`]).
    pub fn from_name(effect: impl Into<RigEffect>, name: &str) -> Option<Form> {
        Form::all_for(effect)
            .into_iter()
            .find(|f| f.name() == name.trim())
    }

    /// The comma-separated names of the forms of `effect`, for messages; the held-out one
    /// is marked `(held out)`.
    pub fn valid_names(effect: impl Into<RigEffect>) -> String {
        Form::all_for(effect)
            .into_iter()
            .map(|f| {
                if f.is_held_out() {
                    format!("{} (held out)", f.name())
                } else {
                    f.name().to_string()
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The parameters of the form, in the order the physics reads them (indices into
    /// the parameter array of [`super::Effects::parameters`]).
    pub fn params(self) -> &'static [ParamSpec] {
        use Form::*;
        match self {
            RollingConstant => const { &[fixed("c", "1", 0.008)] },
            RollingSpeedLinear => {
                const {
                    &[
                        campaign("c0", "1", 0.004, 0.008, 0.006),
                        campaign("c1", "s/m", 0.0005, 0.0015, 0.001),
                    ]
                }
            }
            RollingLoadPower => {
                const {
                    &[
                        campaign("c", "1", 0.006, 0.010, 0.008),
                        campaign("e", "1", 0.05, 0.2, 0.1),
                    ]
                }
            }
            LagForce => const { &[fixed("sigma", "m", 0.15)] },
            LagSlip => const { &[campaign("sigma", "m", 0.08, 0.25, 0.15)] },
            LagLoadLength => const { &[campaign("sigma0", "m", 0.08, 0.25, 0.15)] },
            JudderNarrow => {
                const {
                    &[
                        fixed("amplitude", "1", 0.04),
                        fixed("frequency", "Hz", 18.0),
                        fixed("bandwidth", "Hz", 1.0),
                    ]
                }
            }
            JudderRandomFrequency => {
                const {
                    &[
                        campaign("amplitude", "1", 0.03, 0.05, 0.04),
                        per_run("frequency", "Hz", 8.0, 25.0, 18.0),
                        per_run("bandwidth", "Hz", 1.0, 3.0, 2.0),
                    ]
                }
            }
            JudderLateOnset => {
                const {
                    &[
                        campaign("amplitude", "1", 0.03, 0.05, 0.04),
                        fixed("frequency", "Hz", 18.0),
                        fixed("bandwidth", "Hz", 1.0),
                        per_run("onset_offset", "1", 0.0, 0.3, 0.15),
                    ]
                }
            }
            JudderGaussian => {
                const {
                    &[
                        campaign("amplitude", "1", 0.02, 0.04, 0.03),
                        per_run("frequency", "Hz", 10.0, 18.0, 14.0),
                        campaign("bandwidth", "Hz", 1.5, 3.0, 2.0),
                        campaign("wet_share", "1", 0.5, 1.0, 0.8),
                    ]
                }
            }
            JudderSpeedTuned => {
                const {
                    &[
                        campaign("amplitude", "1", 0.03, 0.05, 0.04),
                        campaign("f0", "Hz", 8.0, 14.0, 11.0),
                        fixed("bandwidth", "Hz", 1.0),
                    ]
                }
            }
            ThermalExp => const { &[fixed("energy", "J", 2e6), fixed("cooling", "s", 30.0)] },
            ThermalSaturating => {
                const {
                    &[
                        signed("k", "1", 0.05, 0.25, -0.15),
                        campaign("energy0", "J", 1e5, 5e5, 3e5),
                        fixed("cooling", "s", 30.0),
                    ]
                }
            }
            ThermalDistance => const { &[signed("rate", "1/m", 0.002, 0.006, -0.004)] },
            SlidingHyperbolic => {
                const {
                    &[
                        fixed("drop", "1", 0.2),
                        fixed("v0", "m/s", 1.0),
                        fixed("dry_share", "1", 0.0),
                    ]
                }
            }
            SlidingExponential => {
                const {
                    &[
                        campaign("drop", "1", 0.1, 0.3, 0.2),
                        campaign("v0", "m/s", 0.5, 2.0, 1.0),
                        campaign("dry_share", "1", 0.0, 1.0, 0.5),
                    ]
                }
            }
            SlidingLinearSaturating => {
                const {
                    &[
                        campaign("drop", "1", 0.1, 0.3, 0.2),
                        campaign("v1", "m/s", 1.0, 4.0, 2.0),
                        campaign("dry_share", "1", 0.0, 1.0, 0.5),
                    ]
                }
            }
            AsymmetryAll => {
                const {
                    &[
                        fixed("x1", "1", 0.2),
                        fixed("y1", "1", 0.1),
                        fixed("y2", "1", 0.1),
                    ]
                }
            }
            AsymmetryX1 => const { &[campaign("x1", "1", 0.1, 0.3, 0.2)] },
            AsymmetryY1 => const { &[campaign("y1", "1", 0.05, 0.15, 0.1)] },
            AsymmetryY2 => const { &[campaign("y2", "1", 0.05, 0.15, 0.1)] },
            LoadBounce => const { &[fixed("amplitude", "1", 0.1), fixed("frequency", "Hz", 2.5)] },
            LoadSingle => {
                const {
                    &[
                        campaign("amplitude", "1", 0.05, 0.15, 0.1),
                        campaign("frequency", "Hz", 1.0, 6.0, 3.5),
                    ]
                }
            }
            LoadTwoTone => {
                const {
                    &[
                        campaign("amplitude1", "1", 0.03, 0.08, 0.05),
                        campaign("frequency1", "Hz", 1.0, 3.0, 2.0),
                        campaign("amplitude2", "1", 0.03, 0.08, 0.05),
                        campaign("frequency2", "Hz", 3.0, 6.0, 4.5),
                        per_run("phase2", "rad", 0.0, 2.0 * std::f64::consts::PI, 0.0),
                    ]
                }
            }
            DelayConstant => const { &[campaign("delay", "s", 0.002, 0.015, 0.008)] },
            DelayPerRun => const { &[per_run("delay", "s", 0.002, 0.015, 0.008)] },
        }
    }

    /// The nominal parameter values (unused slots 0).
    pub fn nominal_params(self) -> [f64; MAX_PARAMS] {
        let mut out = [0.0; MAX_PARAMS];
        for (o, p) in out.iter_mut().zip(self.params()) {
            *o = p.nominal;
        }
        out
    }
}

impl fmt::Display for Form {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}@{}", self.effect().name(), self.name())
    }
}
