//! The flat list of every scalar parameter, for tools (FMU parameters, CLI).

use crate::params::Params;

/// One scalar of [`Params`] with its dotted TOML name, unit and accessors.
#[derive(Clone, Copy, Debug)]
pub struct Coefficient {
    /// Dotted TOML path, e.g. `dry.x1.at_reference`; factor coefficients are named
    /// `<surface>.<point>.load_c1`, `..._c2`, `speed_c1`, `speed_c2` (the TOML key is the
    /// array `load = [c1, c2]`).
    pub name: &'static str,
    /// Unit: `"1"`, `"N"`, `"m/s"`, `"m"`, or for effect parameters `"s"`, `"Hz"`,
    /// `"s/m"`, `"1/MJ"`.
    pub unit: &'static str,
    /// Short description.
    pub description: &'static str,
    /// Whether it may be changed during a simulation (only the scaling factors).
    pub tunable: bool,
    /// Smallest physically meaningful value (coefficient's unit), where one exists: a
    /// load, speed, length or time ≥ 0, a friction coefficient or factor ≥ 0, a slip or
    /// fraction ≥ 0. `None` where either sign is meaningful (factor coefficients). The
    /// FMU declares it as the variable's `min`; [`Params::validate`] checks the set as a
    /// whole, with stricter and joint conditions.
    pub min: Option<f64>,
    /// Largest physically meaningful value (coefficient's unit), where one exists: 1 for
    /// a peak slip at reference and for fractions of a whole. The FMU's `max`.
    pub max: Option<f64>,
    /// Reads the value.
    pub get: fn(&Params) -> f64,
    /// Writes the value (no validation; call [`Params::validate`] afterwards).
    pub set: fn(&mut Params, f64),
}

macro_rules! coef {
    ($name:expr, $unit:literal, $tunable:literal, [$min:expr, $max:expr], $desc:expr, $($field:tt)+) => {
        Coefficient {
            name: $name,
            unit: $unit,
            description: $desc,
            tunable: $tunable,
            min: $min,
            max: $max,
            get: |p: &Params| p.$($field)+,
            set: |p: &mut Params, v: f64| p.$($field)+ = v,
        }
    };
    ($name:expr, $unit:literal, $tunable:literal, $desc:expr, $($field:tt)+) => {
        coef!($name, $unit, $tunable, [None, None], $desc, $($field)+)
    };
}

macro_rules! point_coefs {
    ($s:ident, $p:ident, $what:literal, $max:expr) => {
        [
            coef!(
                concat!(stringify!($s), ".", stringify!($p), ".at_reference"),
                "1", false, [Some(0.0), $max],
                concat!(stringify!($s), " ", $what, " at the reference load and speed"),
                $s.$p.at_reference
            ),
            coef!(
                concat!(stringify!($s), ".", stringify!($p), ".load_c1"),
                "1", false,
                concat!(stringify!($s), " ", $what, ": load factor, linear coefficient c1"),
                $s.$p.load.c1
            ),
            coef!(
                concat!(stringify!($s), ".", stringify!($p), ".load_c2"),
                "1", false,
                concat!(stringify!($s), " ", $what,
                    ": load factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)"),
                $s.$p.load.c2
            ),
            coef!(
                concat!(stringify!($s), ".", stringify!($p), ".speed_c1"),
                "1", false,
                concat!(stringify!($s), " ", $what, ": speed factor, linear coefficient c1"),
                $s.$p.speed.c1
            ),
            coef!(
                concat!(stringify!($s), ".", stringify!($p), ".speed_c2"),
                "1", false,
                concat!(stringify!($s), " ", $what,
                    ": speed factor, quadratic coefficient c2 (0 for the linear form; non-zero makes it quadratic)"),
                $s.$p.speed.c2
            ),
        ]
    };
}

const GENERAL: [Coefficient; 10] = [
    coef!("reference.load_N", "N", false, [Some(0.0), None], "reference vertical load of the factors", reference.load_n),
    coef!("reference.speed_mps", "m/s", false, [Some(0.0), None], "reference speed of the factors", reference.speed_mps),
    coef!("validity.load_min_N", "N", false, [Some(0.0), None], "lowest load of the surfaces (clamped below)", validity.load_min_n),
    coef!("validity.load_max_N", "N", false, [Some(0.0), None], "highest load of the surfaces (clamped above)", validity.load_max_n),
    coef!("validity.speed_min_mps", "m/s", false, [Some(0.0), None], "lowest speed |V| of the surfaces (clamped below)", validity.speed_min_mps),
    coef!("validity.speed_max_mps", "m/s", false, [Some(0.0), None], "highest speed |V| of the surfaces (clamped above)", validity.speed_max_mps),
    coef!("dynamics.relaxation_length_m", "m", false, [Some(0.0), None], "longitudinal relaxation length (0 = steady state)", dynamics.relaxation_length_m),
    coef!("scaling.peak_friction", "1", true, [Some(0.0), None], "scaling factor of the peak friction coefficient y1", scaling.peak_friction),
    coef!("scaling.locked_friction", "1", true, [Some(0.0), None], "scaling factor of the locked-wheel friction coefficient y2", scaling.locked_friction),
    coef!("scaling.peak_slip", "1", true, [Some(0.0), None], "scaling factor of the peak slip x1", scaling.peak_slip),
];

const DRY_X1: [Coefficient; 5] = point_coefs!(dry, x1, "peak slip x1", Some(1.0));
const DRY_Y1: [Coefficient; 5] = point_coefs!(dry, y1, "peak friction coefficient y1", None);
const DRY_Y2: [Coefficient; 5] = point_coefs!(dry, y2, "locked-wheel friction coefficient y2", None);
const WET_X1: [Coefficient; 5] = point_coefs!(wet, x1, "peak slip x1", Some(1.0));
const WET_Y1: [Coefficient; 5] = point_coefs!(wet, y1, "peak friction coefficient y1", None);
const WET_Y2: [Coefficient; 5] = point_coefs!(wet, y2, "locked-wheel friction coefficient y2", None);

const EFFECTS: [Coefficient; 17] = [
    coef!("effects.rolling_resistance.coefficient", "1", false, [Some(0.0), None], "rolling resistance: drag per unit load c0 (0 = off)", effects.rolling_resistance.coefficient),
    coef!("effects.rolling_resistance.speed_coefficient_spm", "s/m", false, [Some(0.0), None], "rolling resistance: extra drag per unit load and m/s c1 (s/m)", effects.rolling_resistance.speed_coefficient_spm),
    coef!("effects.relaxation_lag.length_m", "m", false, [Some(0.0), None], "relaxation lag of the slip seen by the curve: relaxation length (0 = off)", effects.relaxation_lag.length_m),
    coef!("effects.judder.amplitude", "1", false, [Some(0.0), None], "judder: force oscillation amplitude per unit load past the peak on a dry rail (0 = off)", effects.judder.amplitude),
    coef!("effects.judder.frequency_hz", "Hz", false, [Some(0.0), None], "judder: oscillation frequency (Hz)", effects.judder.frequency_hz),
    coef!("effects.judder.onset_slip", "1", false, [Some(0.0), Some(1.0)], "judder: slip past the peak over which the amplitude grows to full", effects.judder.onset_slip),
    coef!("effects.thermal.sensitivity_per_mj", "1/MJ", false, "thermal: friction x (1 - S x/(S + x)) with x = k W for k >= 0, x (1 + S x/(S + x)) with x = |k| W for k < 0 (friction rising); k per MJ of stored sliding work W (0 = off), S the saturation (1: 1/(1 + k W))", effects.thermal.sensitivity_per_mj),
    coef!("effects.thermal.cooling_time_s", "s", false, [Some(0.0), None], "thermal: cooling time constant of the stored sliding work (s)", effects.thermal.cooling_time_s),
    coef!("effects.sliding_velocity.drop_dry", "1", false, [Some(0.0), Some(1.0)], "sliding velocity: largest relative friction drop past the peak, dry rail (0 = off)", effects.sliding_velocity.drop_dry),
    coef!("effects.sliding_velocity.drop_wet", "1", false, [Some(0.0), Some(1.0)], "sliding velocity: largest relative friction drop past the peak, wet rail (0 = off)", effects.sliding_velocity.drop_wet),
    coef!("effects.sliding_velocity.velocity_mps", "m/s", false, [Some(0.0), None], "sliding velocity: sliding-speed scale of the drop", effects.sliding_velocity.velocity_mps),
    coef!("effects.asymmetry.peak_slip", "1", false, [Some(-1.0), None], "asymmetry: relative change of the driving peak slip x1 (0 = symmetric)", effects.asymmetry.peak_slip),
    coef!("effects.asymmetry.peak_friction", "1", false, [Some(-1.0), None], "asymmetry: relative change of the driving peak friction y1 (0 = symmetric)", effects.asymmetry.peak_friction),
    coef!("effects.asymmetry.locked_friction", "1", false, [Some(-1.0), None], "asymmetry: relative change of the driving locked friction y2 (0 = symmetric)", effects.asymmetry.locked_friction),
    // Appended after the others, so that the value references before them stay as they were.
    coef!("effects.thermal.saturation", "1", false, [Some(0.0), Some(1.0)], "thermal: saturation S, the largest relative change of the friction, in (0, 1] (1 = friction x 1/(1 + k W))", effects.thermal.saturation),
    coef!("effects.relaxation_lag.damping", "1", false, [Some(0.0), Some(1.0)], "relaxation lag: tread damping c, force c (2 y1/x1) Fz (s - s_lagged) beside the curve at the lagged slip, c a fraction of the initial slip stiffness (0 = none)", effects.relaxation_lag.damping),
    coef!("effects.judder.wet_factor", "1", false, [Some(0.0), Some(4.0)], "judder: amplitude on a wet rail as a multiple of the dry one, in [0, 4] (0 = dry rail only)", effects.judder.wet_factor),
];

/// Every scalar of [`Params`] once, in a fixed order: reference, validity, dynamics,
/// scaling, then for dry and wet, for x1, y1, y2: `at_reference`, `load_c1`,
/// `load_c2`, `speed_c1`, `speed_c2`; then the effect parameters
/// (`effects.*`). Only the scaling factors are tunable.
pub static COEFFICIENTS: &[Coefficient] = &[
    GENERAL[0], GENERAL[1], GENERAL[2], GENERAL[3], GENERAL[4],
    GENERAL[5], GENERAL[6], GENERAL[7], GENERAL[8], GENERAL[9],
    DRY_X1[0], DRY_X1[1], DRY_X1[2], DRY_X1[3], DRY_X1[4],
    DRY_Y1[0], DRY_Y1[1], DRY_Y1[2], DRY_Y1[3], DRY_Y1[4],
    DRY_Y2[0], DRY_Y2[1], DRY_Y2[2], DRY_Y2[3], DRY_Y2[4],
    WET_X1[0], WET_X1[1], WET_X1[2], WET_X1[3], WET_X1[4],
    WET_Y1[0], WET_Y1[1], WET_Y1[2], WET_Y1[3], WET_Y1[4],
    WET_Y2[0], WET_Y2[1], WET_Y2[2], WET_Y2[3], WET_Y2[4],
    EFFECTS[0], EFFECTS[1], EFFECTS[2], EFFECTS[3], EFFECTS[4], EFFECTS[5], EFFECTS[6],
    EFFECTS[7], EFFECTS[8], EFFECTS[9], EFFECTS[10], EFFECTS[11], EFFECTS[12], EFFECTS[13], EFFECTS[14], EFFECTS[15], EFFECTS[16],
];

/// The coefficient with dotted name `name`, if any.
pub fn coefficient(name: &str) -> Option<&'static Coefficient> {
    COEFFICIENTS.iter().find(|c| c.name == name)
}
