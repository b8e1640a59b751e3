//! The one table of the FMU's variables: name, value reference, causality,
//! variability, unit, display unit, bounds and description. The layer's checks,
//! the get/set code, `modelDescription.xml` and the documentation all come from it.

use std::sync::OnceLock;

use fmi2_export::{
    Causality, DisplayUnitSpec, Initial, ModelInterface, UnitSpec, Variability, VariableSpec,
};
use qualityrail_model::params::COEFFICIENTS;

use crate::MODEL_IDENTIFIER;

/// What a value reference stands for in the binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Model input (index into `INPUTS`).
    Input(Input),
    /// Model output.
    Output(Output),
    /// Model coefficient, index into `qualityrail_model::params::COEFFICIENTS` (a
    /// `u16`, so that a role is four bytes: every get and set looks one up).
    Coefficient(u16),
    /// A parameter of the binding itself (the kinematic mode), not of the tyre file.
    Parameter(Parameter),
}

/// The binding's own parameters (fixed): the slip source and the wheel kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// Slip source (1): 0 = the `slip` input, 1 = kinematic (from `wheel_speed`, `speed`).
    SlipSource,
    /// Rolling radius R (m) of the kinematic mode.
    RollingRadius,
    /// Relaxation length σ (m) of the kinematic mode's transient slip.
    SlipRelaxationLength,
}

/// The four inputs, in the order of `Model::output_partials`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// Longitudinal slip (1), ISO 8855, negative when braking.
    Slip = 0,
    /// Vertical load (N).
    Load = 1,
    /// Travel speed (m/s).
    Speed = 2,
    /// Rail wetness (1): 0 dry, 1 wet.
    Wetness = 3,
    /// Wheel angular speed ω (rad/s), used in the kinematic mode.
    WheelSpeed = 4,
}

/// The outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Longitudinal force (N).
    Force,
    /// Friction coefficient force/load (1).
    Mu,
    /// Slip stiffness ∂F/∂s (N).
    SlipStiffness,
    /// Current peak slip x1 (1).
    X1,
    /// Current peak friction y1 (1).
    Y1,
    /// Current locked-wheel friction y2 (1).
    Y2,
    /// Current tangent slip x0 (1).
    X0,
    /// The slip the curve used (1): the `slip` input, or the kinematic transient slip.
    SlipUsed,
    /// Torque of the tyre force on the wheel about its axle (N·m), −force·R.
    WheelTorque,
}

/// Value reference of the first coefficient; coefficient i has `COEFFICIENT_VR_BASE + i`.
pub const COEFFICIENT_VR_BASE: u32 = 100;

struct Fixed {
    name: &'static str,
    vr: u32,
    role: Role,
    unit: Option<&'static str>,
    display_unit: Option<&'static str>,
    min: Option<f64>,
    max: Option<f64>,
    description: &'static str,
}

const FIXED: &[Fixed] = &[
    Fixed { name: "slip", vr: 1, role: Role::Input(Input::Slip), unit: None, display_unit: None, min: None, max: None,
        description: "Longitudinal slip s = (omega*R - V)/|V| (1), ISO 8855: negative when braking, -1 = locked wheel; |s| > 100 acts as +-100" },
    Fixed { name: "load", vr: 2, role: Role::Input(Input::Load), unit: Some("N"), display_unit: Some("kN"), min: None, max: None,
        description: "Vertical wheel load (N); below 1 mN (also <= 0) the wheel is lifted off and gives zero force; above 1e6 N it acts as 1e6 N" },
    Fixed { name: "speed", vr: 3, role: Role::Input(Input::Speed), unit: Some("m/s"), display_unit: Some("km/h"), min: None, max: None,
        description: "Travel speed V (m/s); the surfaces use |V|; beyond +-100 m/s it acts as +-100 m/s" },
    Fixed { name: "wetness", vr: 4, role: Role::Input(Input::Wetness), unit: None, display_unit: None, min: Some(0.0), max: Some(1.0),
        description: "Rail wetness (1): 0 dry, 1 wet, linear blend of the dry and wet defining points" },
    Fixed { name: "wheel_speed", vr: 5, role: Role::Input(Input::WheelSpeed), unit: Some("rad/s"), display_unit: None, min: None, max: None,
        description: "Wheel angular speed omega (rad/s), positive rolling forwards; used when slip_source = 1 (kinematic), ignored otherwise" },
    Fixed { name: "force", vr: 10, role: Role::Output(Output::Force), unit: Some("N"), display_unit: Some("kN"), min: None, max: None,
        description: "Longitudinal tyre force (N), positive forward (negative when braking)" },
    Fixed { name: "mu", vr: 11, role: Role::Output(Output::Mu), unit: None, display_unit: None, min: None, max: None,
        description: "Friction coefficient force/load (1); 0 when the wheel is lifted (load below 1 mN)" },
    Fixed { name: "slip_stiffness", vr: 12, role: Role::Output(Output::SlipStiffness), unit: Some("N"), display_unit: Some("kN"), min: None, max: None,
        description: "Steady-state slip stiffness dF/ds at the current slip (N per unit slip)" },
    Fixed { name: "x1", vr: 13, role: Role::Output(Output::X1), unit: None, display_unit: None, min: None, max: None,
        description: "Current peak slip x1 of point B (1)" },
    Fixed { name: "y1", vr: 14, role: Role::Output(Output::Y1), unit: None, display_unit: None, min: None, max: None,
        description: "Current peak friction coefficient y1 of point B (1)" },
    Fixed { name: "y2", vr: 15, role: Role::Output(Output::Y2), unit: None, display_unit: None, min: None, max: None,
        description: "Current locked-wheel friction coefficient y2 of point C (1)" },
    Fixed { name: "x0", vr: 16, role: Role::Output(Output::X0), unit: None, display_unit: None, min: None, max: None,
        description: "Current tangent slip x0 of point D, where the parabola meets the straight line (1)" },
    Fixed { name: "slip_used", vr: 17, role: Role::Output(Output::SlipUsed), unit: None, display_unit: None, min: None, max: None,
        description: "Slip the curve used (1): the slip input (slip_source = 0) or the transient kinematic slip u/sigma + low-speed damping (slip_source = 1)" },
    Fixed { name: "wheel_torque", vr: 18, role: Role::Output(Output::WheelTorque), unit: Some("N.m"), display_unit: None, min: None, max: None,
        description: "Torque of the tyre force on the wheel about its axle (N.m), positive in the sense of positive wheel_speed: -force*rolling_radius (a driving force brakes the wheel)" },
    Fixed { name: "slip_source", vr: 20, role: Role::Parameter(Parameter::SlipSource), unit: None, display_unit: None, min: Some(0.0), max: Some(1.0),
        description: "Slip source (0 or 1): 0 = the slip input (default); 1 = kinematic: the transient slip from wheel_speed, speed and rolling_radius, well defined through standstill" },
    Fixed { name: "rolling_radius", vr: 21, role: Role::Parameter(Parameter::RollingRadius), unit: Some("m"), display_unit: None, min: Some(0.0), max: None,
        description: "Rolling radius R (m, > 0) of the kinematic mode: slip velocity omega*R - V" },
    Fixed { name: "slip_relaxation_length", vr: 22, role: Role::Parameter(Parameter::SlipRelaxationLength), unit: Some("m"), display_unit: None, min: Some(0.0), max: None,
        description: "Relaxation length sigma (m, >= 0) of the kinematic mode's transient slip: sigma ds/dt + |V| s = omega*R - V; 0 = the kinematic slip (omega*R - V)/max(|V|, 0.3 m/s) without a state" },
];

/// The FMU's interface table, built once from the fixed inputs/outputs and the
/// model's coefficient list (immutable after construction).
pub fn interface() -> &'static ModelInterface {
    static INTERFACE: OnceLock<ModelInterface> = OnceLock::new();
    INTERFACE.get_or_init(build_interface)
}

fn build_interface() -> ModelInterface {
    let mut variables: Vec<VariableSpec> = FIXED
        .iter()
        .map(|f| {
            let (causality, variability, initial) = match f.role {
                Role::Input(_) => (Causality::Input, Variability::Continuous, None),
                Role::Parameter(_) => (Causality::Parameter, Variability::Fixed, Some(Initial::Exact)),
                _ => (Causality::Output, Variability::Continuous, Some(Initial::Calculated)),
            };
            VariableSpec {
                name: f.name.to_string(),
                value_reference: f.vr,
                causality,
                variability,
                initial,
                unit: f.unit.map(str::to_string),
                display_unit: f.display_unit.map(str::to_string),
                description: f.description.to_string(),
                min: f.min,
                max: f.max,
            }
        })
        .collect();
    for (i, c) in COEFFICIENTS.iter().enumerate() {
        let (unit, display_unit) = match c.unit {
            "N" => (Some("N"), Some("kN")),
            "m/s" => (Some("m/s"), Some("km/h")),
            "m" => (Some("m"), None),
            _ => (None, None),
        };
        variables.push(VariableSpec {
            name: c.name.to_string(),
            value_reference: COEFFICIENT_VR_BASE + i as u32,
            causality: Causality::Parameter,
            variability: if c.tunable { Variability::Tunable } else { Variability::Fixed },
            initial: Some(Initial::Exact),
            unit: unit.map(str::to_string),
            display_unit: display_unit.map(str::to_string),
            description: c.description.to_string(),
            min: c.min,
            max: c.max,
        });
    }
    ModelInterface {
        model_identifier: MODEL_IDENTIFIER.to_string(),
        description: "QUALITYRAIL (quadratic-to-linear) longitudinal force model of a pneumatic \
                      road tyre on a steel rail, for road-rail vehicles"
            .to_string(),
        variables,
        units: units(),
        default_start_time: 0.0,
        default_stop_time: 10.0,
        default_step_size: 1e-3,
    }
}

fn units() -> Vec<UnitSpec> {
    vec![
        UnitSpec {
            name: "N".into(),
            kg: 1,
            m: 1,
            s: -2,
            display_units: vec![DisplayUnitSpec { name: "kN".into(), factor: 0.001, offset: 0.0 }],
        },
        UnitSpec {
            name: "m/s".into(),
            kg: 0,
            m: 1,
            s: -1,
            display_units: vec![DisplayUnitSpec { name: "km/h".into(), factor: 3.6, offset: 0.0 }],
        },
        UnitSpec { name: "m".into(), kg: 0, m: 1, s: 0, display_units: vec![] },
        UnitSpec { name: "rad/s".into(), kg: 0, m: 0, s: -1, display_units: vec![] },
        UnitSpec { name: "N.m".into(), kg: 1, m: 2, s: -2, display_units: vec![] },
    ]
}

/// The roles of the fixed variables indexed by value reference (every fixed value
/// reference is below [`COEFFICIENT_VR_BASE`]; checked, with their uniqueness, at
/// compile time).
const FIXED_ROLES: [Option<Role>; COEFFICIENT_VR_BASE as usize] = {
    let mut roles = [None; COEFFICIENT_VR_BASE as usize];
    let mut i = 0;
    while i < FIXED.len() {
        let vr = FIXED[i].vr as usize;
        assert!(vr < COEFFICIENT_VR_BASE as usize, "a fixed value reference is not below COEFFICIENT_VR_BASE");
        assert!(roles[vr].is_none(), "a fixed value reference is used twice");
        roles[vr] = Some(FIXED[i].role);
        i += 1;
    }
    roles
};

/// For each fixed value reference, the output it is (`Output as u8`) or `u8::MAX`
/// for none: the get of an output, the usual request, is a byte look-up
/// ([`output_at`]).
const OUTPUT_AT: [u8; COEFFICIENT_VR_BASE as usize] = {
    let mut at = [u8::MAX; COEFFICIENT_VR_BASE as usize];
    let mut vr = 0;
    while vr < at.len() {
        if let Some(Role::Output(o)) = FIXED_ROLES[vr] {
            assert!((o as u8) < u8::MAX, "an output's index is the byte table's `none`");
            at[vr] = o as u8;
        }
        vr += 1;
    }
    at
};

/// The index (`Output as usize`) of the output value reference `vr` stands for, or
/// `None` if it is not an output; the same answer as [`role_of`], by a byte look-up.
#[inline]
pub fn output_at(vr: u32) -> Option<usize> {
    match OUTPUT_AT.get(vr as usize) {
        Some(&o) if o != u8::MAX => Some(usize::from(o)),
        _ => None,
    }
}

/// What value reference `vr` stands for, or `None` if it is not in the table: an
/// index, not a search (every fmi2GetReal/fmi2SetReal value asks).
#[inline]
pub fn role_of(vr: u32) -> Option<Role> {
    match FIXED_ROLES.get(vr as usize) {
        Some(role) => *role,
        None => {
            let i = vr - COEFFICIENT_VR_BASE;
            u16::try_from(i)
                .ok()
                .filter(|&i| usize::from(i) < COEFFICIENTS.len())
                .map(Role::Coefficient)
        }
    }
}

/// Value reference of a fixed input or output.
pub fn vr_of(role: Role) -> u32 {
    match role {
        Role::Coefficient(i) => COEFFICIENT_VR_BASE + i as u32,
        _ => FIXED.iter().find(|f| f.role == role).map(|f| f.vr).expect("role in table"),
    }
}

/// Input value references an output depends on (for ModelStructure).
pub fn output_dependencies(vr: u32) -> Vec<u32> {
    // The union over both slip sources (slip_source is a fixed parameter).
    let all = [Input::Slip, Input::Load, Input::Speed, Input::Wetness, Input::WheelSpeed];
    let deps: &[Input] = match role_of(vr) {
        Some(Role::Output(Output::Force | Output::Mu | Output::SlipStiffness | Output::WheelTorque)) => &all,
        Some(Role::Output(Output::SlipUsed)) => &[Input::Slip, Input::Speed, Input::WheelSpeed],
        Some(Role::Output(_)) => &all[1..4],
        _ => &[],
    };
    deps.iter().map(|&i| vr_of(Role::Input(i))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_has_the_role_its_value_reference_names() {
        let vars = &interface().variables;
        for v in vars {
            let role = role_of(v.value_reference).unwrap_or_else(|| panic!("{} has no role", v.name));
            assert_eq!(vr_of(role), v.value_reference, "{}", v.name);
        }
        let known: std::collections::HashSet<u32> = vars.iter().map(|v| v.value_reference).collect();
        let past_last = COEFFICIENT_VR_BASE + COEFFICIENTS.len() as u32;
        for vr in (0..past_last + 3).chain([u32::MAX, COEFFICIENT_VR_BASE + 65_536]) {
            assert_eq!(role_of(vr).is_some(), known.contains(&vr), "value reference {vr}");
            let output = match role_of(vr) {
                Some(Role::Output(o)) => Some(o as usize),
                _ => None,
            };
            assert_eq!(output_at(vr), output, "value reference {vr}");
        }
    }
}
