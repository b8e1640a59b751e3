//! `TyreFmu`: the tyre model behind the generic FMI layer. Maps value references to
//! inputs, outputs and coefficients, and steps the model's internal states.

use std::cell::OnceCell;

use fmi2_export::{CoSimModel, InstantiateContext, ModelInterface};
use qualityrail_model::params::{Params, COEFFICIENTS};
use qualityrail_model::kinematics::TransientSlip;
use qualityrail_model::model::SPEED_INPUT_MAX_MPS;
use qualityrail_model::{Model, Operating, Outputs, PointsAt, TyreState};

use crate::guid::guid_for;
use crate::state_image;
use crate::variables::{self, Input, Output, Parameter, Role};
use crate::PARAMS_RESOURCE;

/// One FMU instance: current parameters, the validated model built from them,
/// the current inputs and the model's internal states.
#[derive(Clone)]
pub struct TyreFmu {
    /// Parameter values as last set (may be invalid until initialisation ends).
    pub(crate) params: Params,
    /// Model built from the last valid parameter set.
    pub(crate) model: Model,
    /// Current inputs.
    pub(crate) op: Operating,
    /// Internal states (lagged force); meaningful once initialised.
    pub(crate) state: TyreState,
    /// Whether fmi2ExitInitializationMode has run.
    pub(crate) initialized: bool,
    /// The binding's kinematic mode: slip source, wheel and transient-slip state.
    pub(crate) kin: Kinematic,
    /// Values derived from all of the above, kept between calls (never serialised).
    derived: Derived,
}

/// Number of outputs ([`Output`] as an index).
const N_OUTPUTS: usize = Output::WheelTorque as usize + 1;

/// What the outputs are computed from, kept so that a get of several outputs and a step
/// with nothing to advance do not compute them again: a cache, derived from the
/// instance's parameters, inputs and states and from nothing else.
///
/// * `outputs`: every output's value, computed at the first get (or step) after a
///   change. Emptied by every change of what the outputs depend on: a set of an input,
///   coefficient or kinematic parameter, a step, the end of initialisation; a restored
///   FMU state (`deserialize_state`) starts without one.
/// * `points`: the model's defining points (and curve) at the load, speed and wetness
///   of the last step, keyed on their bounded values; reused while those are unchanged
///   (`Model::*_at` recompute them when they are not). Emptied when the model (the
///   parameter set) changes. Kept by steps only (a get reads them), so that a get
///   borrows the instance without copying them.
///
/// A clone of the instance (the layer's copy for an all-or-nothing set, an FMU state)
/// clones the cache with what it was derived from, so it stays right.
#[derive(Clone, Default)]
struct Derived {
    /// The outputs, indexed by `Output as usize`.
    outputs: OnceCell<[f64; N_OUTPUTS]>,
    /// The model's points at the last step's load, speed and wetness.
    points: Option<PointsAt>,
}

/// The kinematic mode's parameters, input and state.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Kinematic {
    /// `slip_source` = 1: the slip comes from the wheel kinematics, not the `slip` input.
    pub(crate) on: bool,
    /// Rolling radius, relaxation length and low-speed damping (m, m, s/m).
    pub(crate) slip: TransientSlip,
    /// Input `wheel_speed` ω (rad/s).
    pub(crate) wheel_speed: f64,
    /// Transient-slip state: contact deformation u (m); meaningful once initialised.
    pub(crate) deformation_m: f64,
}

impl Kinematic {
    /// Off, the default wheel, free rolling at `speed_mps` (m/s).
    fn new(speed_mps: f64) -> Kinematic {
        let slip = TransientSlip::default();
        Kinematic { on: false, wheel_speed: speed_mps / slip.rolling_radius_m, slip, deformation_m: 0.0 }
    }

    /// ω (rad/s) and V (m/s) as the transient slip evaluates them: ω·R and V limited to
    /// ±[`SPEED_INPUT_MAX_MPS`] (so every result stays finite); unchanged within.
    fn bounded(&self, speed_mps: f64) -> (f64, f64) {
        let r = self.slip.rolling_radius_m;
        let lim = SPEED_INPUT_MAX_MPS;
        let w = self.wheel_speed.clamp(-lim / r, lim / r);
        (w, speed_mps.clamp(-lim, lim))
    }
}

/// Start values of the inputs for a parameter set: zero slip, dry rail, the
/// reference load and speed.
pub(crate) fn start_inputs(params: &Params) -> Operating {
    Operating {
        slip: 0.0,
        load_n: params.reference.load_n,
        speed_mps: params.reference.speed_mps,
        wetness: 0.0,
    }
}

/// Every output, in the order of its index (`Output as usize`).
#[cfg(test)]
const OUTPUTS: [Output; N_OUTPUTS] = [
    Output::Force,
    Output::Mu,
    Output::SlipStiffness,
    Output::X1,
    Output::Y1,
    Output::Y2,
    Output::X0,
    Output::SlipUsed,
    Output::WheelTorque,
];

fn output_field(o: &Outputs, which: Output) -> f64 {
    match which {
        Output::Force => o.force_n,
        Output::Mu => o.mu,
        Output::SlipStiffness => o.slip_stiffness_n,
        Output::X1 => o.x1,
        Output::Y1 => o.y1,
        Output::Y2 => o.y2,
        Output::X0 => o.x0,
        // Filled in by the callers (they know the slip and the radius).
        Output::SlipUsed | Output::WheelTorque => f64::NAN,
    }
}

impl TyreFmu {
    /// A fresh instance from a parameter set (validated), with start inputs.
    pub fn new(params: Params) -> Result<Self, String> {
        let model = Model::new(params.clone()).map_err(|e| e.to_string())?;
        let op = start_inputs(&params);
        let state = model.initial_state(&op);
        let kin = Kinematic::new(op.speed_mps);
        Ok(TyreFmu::from_parts(params, model, op, state, false, kin))
    }

    /// An instance from its parts (nothing derived yet).
    pub(crate) fn from_parts(
        params: Params,
        model: Model,
        op: Operating,
        state: TyreState,
        initialized: bool,
        kin: Kinematic,
    ) -> TyreFmu {
        TyreFmu { params, model, op, state, initialized, kin, derived: Derived::default() }
    }

    /// Forgets the outputs (after a change of inputs, parameters or states).
    #[inline]
    fn outputs_changed(&mut self) {
        self.derived.outputs = OnceCell::new();
    }

    /// Forgets everything derived (after a change of the model).
    fn model_changed(&mut self) {
        self.derived = Derived::default();
    }

    /// Every output's value now, computed once per change.
    #[inline]
    fn output_values(&self) -> &[f64; N_OUTPUTS] {
        match self.derived.outputs.get() {
            Some(values) => values,
            None => self.computed_output_values(),
        }
    }

    /// [`TyreFmu::output_values`] where they are not kept yet: computed and kept. Out of
    /// line, so that a get of kept values stays a few instructions.
    #[inline(never)]
    fn computed_output_values(&self) -> &[f64; N_OUTPUTS] {
        self.derived.outputs.get_or_init(|| {
            let op = &self.effective_op();
            let fresh;
            let at = match &self.derived.points {
                Some(at) => at,
                None => {
                    fresh = self.model.points_at(op);
                    &fresh
                }
            };
            self.compute_output_values(op, at)
        })
    }

    /// Every output's value at the effective inputs `op` (what
    /// [`TyreFmu::output_values`] keeps), with the points `at` (used where they are for
    /// `op`'s load, speed and wetness, else the model computes fresh ones).
    #[inline]
    fn compute_output_values(&self, op: &Operating, at: &PointsAt) -> [f64; N_OUTPUTS] {
        let o = if self.initialized {
            self.model.output_at(&self.state, op, at)
        } else {
            self.model.steady_at(op, at)
        };
        // In the order of `Output as usize`.
        [
            o.force_n,
            o.mu,
            o.slip_stiffness_n,
            o.x1,
            o.y1,
            o.y2,
            o.x0,
            op.slip,
            -o.force_n * self.kin.slip.rolling_radius_m,
        ]
    }

    /// The transient-slip deformation (m): the state once initialised, else its
    /// equilibrium at the inputs.
    fn deformation(&self) -> f64 {
        if self.initialized {
            self.kin.deformation_m
        } else {
            let (w, v) = self.kin.bounded(self.op.speed_mps);
            self.kin.slip.initial_deformation(w, v)
        }
    }

    /// The inputs the tyre model evaluates: in slip mode the inputs as set (bit for
    /// bit); in the kinematic mode with the transient slip in place of `slip`.
    #[inline]
    pub fn effective_op(&self) -> Operating {
        if !self.kin.on {
            return self.op;
        }
        self.kinematic_op()
    }

    /// The inputs with the kinematic mode's transient slip in place of `slip`.
    fn kinematic_op(&self) -> Operating {
        let (w, v) = self.kin.bounded(self.op.speed_mps);
        Operating { slip: self.kin.slip.slip(self.deformation(), w, v), ..self.op }
    }

    fn current_state(&self) -> TyreState {
        if self.initialized {
            self.state.clone()
        } else {
            self.model.initial_state(&self.effective_op())
        }
    }

    /// Current outputs (before initialisation ends: the steady state at the inputs).
    pub fn outputs(&self) -> Outputs {
        let v = self.output_values();
        let at = |o: Output| v[o as usize];
        Outputs {
            force_n: at(Output::Force),
            mu: at(Output::Mu),
            slip_stiffness_n: at(Output::SlipStiffness),
            x1: at(Output::X1),
            y1: at(Output::Y1),
            y2: at(Output::Y2),
            x0: at(Output::X0),
        }
    }

    /// The value of output `which` now.
    #[inline]
    fn output_value(&self, which: Output) -> f64 {
        self.output_values()[which as usize]
    }

    fn parameter(&self, which: Parameter) -> f64 {
        match which {
            Parameter::SlipSource => self.kin.on as u8 as f64,
            Parameter::RollingRadius => self.kin.slip.rolling_radius_m,
            Parameter::SlipRelaxationLength => self.kin.slip.relaxation_length_m,
        }
    }

    #[inline(never)]
    fn set_parameter(&mut self, which: Parameter, value: f64) -> Result<(), String> {
        let mut kin = self.kin.clone();
        match which {
            Parameter::SlipSource => {
                kin.on = match value {
                    0.0 => false,
                    1.0 => true,
                    v => return Err(format!("{v} is not a slip source: must be 0 (slip input) or 1 (kinematic)")),
                }
            }
            Parameter::RollingRadius => kin.slip.rolling_radius_m = value,
            Parameter::SlipRelaxationLength => kin.slip.relaxation_length_m = value,
        }
        kin.slip.validate().map_err(|e| match which {
            Parameter::RollingRadius => format!("rolling radius {value} m {}", e.message),
            _ => format!("{value} m {}", e.message),
        })?;
        self.kin = kin;
        Ok(())
    }

    /// Sets coefficient `i` (a new model). Not inlined into `set_real`, whose input
    /// path (every step) then stays a small function.
    #[inline(never)]
    fn set_coefficient(&mut self, i: usize, value: f64) -> Result<(), String> {
        let mut params = self.params.clone();
        (COEFFICIENTS[i].set)(&mut params, value);
        if self.initialized {
            // Tunable during the simulation: must leave a valid model.
            self.model = Model::new(params.clone()).map_err(|e| e.to_string())?;
        } else if let Ok(model) = Model::new(params.clone()) {
            // Before initialisation ends an intermediate set may be invalid;
            // it is checked at fmi2ExitInitializationMode.
            self.model = model;
        }
        self.params = params;
        self.model_changed();
        Ok(())
    }

    /// [`CoSimModel::get_real`] of a variable with role `role`, any role (NaN for none):
    /// out of line; `get_real` reads an output, the usual request, before calling it.
    #[inline(never)]
    fn get_other(&self, role: Option<Role>) -> f64 {
        match role {
            Some(Role::Input(i)) => match i {
                Input::Slip => self.op.slip,
                Input::Load => self.op.load_n,
                Input::Speed => self.op.speed_mps,
                Input::Wetness => self.op.wetness,
                Input::WheelSpeed => self.kin.wheel_speed,
            },
            Some(Role::Output(o)) => self.output_value(o),
            Some(Role::Coefficient(i)) => (COEFFICIENTS[usize::from(i)].get)(&self.params),
            Some(Role::Parameter(p)) => self.parameter(p),
            None => f64::NAN,
        }
    }

    /// [`CoSimModel::set_real`] of a variable with role `role`, any role (an output or
    /// none is not settable): out of line; `set_real` sets an input, the usual request,
    /// before calling it.
    #[inline(never)]
    fn set_other(&mut self, role: Option<Role>, value: f64) -> Result<(), String> {
        match role {
            Some(Role::Input(i)) => {
                self.set_input(i, value);
                Ok(())
            }
            Some(Role::Coefficient(i)) => self.set_coefficient(usize::from(i), value),
            Some(Role::Parameter(p)) => {
                self.set_parameter(p, value)?;
                self.outputs_changed();
                Ok(())
            }
            Some(Role::Output(_)) | None => Err("not settable".to_string()),
        }
    }

    /// Input `which` set to `value` (the outputs then change).
    #[inline]
    fn set_input(&mut self, which: Input, value: f64) {
        *self.input_mut(which) = value;
        self.outputs_changed();
    }

    #[inline]
    fn input_mut(&mut self, which: Input) -> &mut f64 {
        match which {
            Input::Slip => &mut self.op.slip,
            Input::Load => &mut self.op.load_n,
            Input::Speed => &mut self.op.speed_mps,
            Input::Wetness => &mut self.op.wetness,
            Input::WheelSpeed => &mut self.kin.wheel_speed,
        }
    }
}

impl CoSimModel for TyreFmu {
    fn interface() -> &'static ModelInterface {
        variables::interface()
    }

    fn instantiate(ctx: &InstantiateContext<'_>) -> Result<Self, String> {
        let dir = ctx
            .resource_dir
            .ok_or("fmuResourceLocation is missing or not a file: URI; the parameter file cannot be read")?;
        let path = dir.join(PARAMS_RESOURCE);
        let bytes = std::fs::read(&path)
            .map_err(|e| format!("cannot read parameter file {}: {e}", path.display()))?;
        let expected = guid_for(&bytes);
        if ctx.guid != expected {
            return Err(format!(
                "GUID mismatch: this FMU expects {expected} (for the packed {PARAMS_RESOURCE}), but \
                 fmi2Instantiate was given {}",
                ctx.guid
            ));
        }
        let text = std::str::from_utf8(&bytes)
            .map_err(|_| format!("parameter file {} is not UTF-8", path.display()))?;
        let params = Params::from_toml_str(text, &path.display().to_string()).map_err(|e| e.to_string())?;
        TyreFmu::new(params)
    }

    #[inline]
    fn get_real(&self, vr: u32) -> f64 {
        // An output, the usual request, inline (a byte look-up and a kept value); the
        // rest out of line.
        match variables::output_at(vr) {
            Some(o) => self.output_values()[o],
            None => self.get_other(variables::role_of(vr)),
        }
    }

    #[inline]
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        // An input, the usual request, inline; the rest out of line.
        match variables::role_of(vr) {
            Some(Role::Input(i)) => {
                self.set_input(i, value);
                Ok(())
            }
            role => self.set_other(role, value),
        }
    }

    #[inline]
    fn set_real_can_fail(vr: u32) -> bool {
        // Inputs are stored as given (the layer has checked them); only a coefficient
        // can be refused (it must leave a valid parameter set once initialised).
        !matches!(variables::role_of(vr), Some(Role::Input(_)))
    }

    fn exit_initialization_mode(&mut self, _start_time: f64) -> Result<(), String> {
        self.model = Model::new(self.params.clone()).map_err(|e| format!("invalid parameters: {e}"))?;
        self.kin.deformation_m = self.deformation();
        self.state = self.model.initial_state(&self.effective_op());
        self.initialized = true;
        self.model_changed();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        if self.kin.on {
            let (w, v) = self.kin.bounded(self.op.speed_mps);
            self.kin.slip.advance(&mut self.kin.deformation_m, w, v, h);
            // The transient slip moved, and with it the outputs.
            self.outputs_changed();
        }
        let base_without_lag = !self.model.effects_on() && self.model.relaxation_length_m() <= 0.0;
        if base_without_lag {
            // The base model without a lag: its state is the steady force at the inputs
            // (`Model::advance`), which is the force output, and the outputs do not
            // depend on the state, so they stay as they are (computed if need be).
            if let Some(values) = self.derived.outputs.get() {
                self.state.force_n = values[Output::Force as usize];
                return Ok(());
            }
        }
        let op = &self.effective_op();
        // Keep the points at these inputs (reused while load, speed and wetness hold).
        if !self.derived.points.as_ref().is_some_and(|at| at.matches(op)) {
            self.derived.points = Some(self.model.points_at(op));
        }
        let at = self.derived.points.as_ref().expect("just kept");
        if base_without_lag {
            let values = self.compute_output_values(op, at);
            self.state.force_n = values[Output::Force as usize];
            self.derived.outputs = OnceCell::from(values);
            return Ok(());
        }
        self.model.advance_at(&mut self.state, op, h, at);
        self.outputs_changed();
        Ok(())
    }

    fn directional_derivative(&self, unknown_vr: u32, known_vr: u32) -> Result<f64, String> {
        let Some(Role::Output(o)) = variables::role_of(unknown_vr) else {
            return Err(format!("value reference {unknown_vr} is not an output"));
        };
        let Some(Role::Input(i)) = variables::role_of(known_vr) else {
            return Err(format!("value reference {known_vr} is not an input"));
        };
        let op = self.effective_op();
        let p = self.model.output_partials(&self.current_state(), &op);
        let r = self.kin.slip.rolling_radius_m;
        // ∂(model input k)/∂(FMU input i): identity, except that in the kinematic mode
        // the slip is not the `slip` input but a function of wheel_speed and speed.
        let (ds_dw, ds_dv) = if self.kin.on {
            let (w, v) = self.kin.bounded(self.op.speed_mps);
            let (dw, dv) = self.kin.slip.slip_partials(self.deformation(), w, v);
            // Beyond the bounds ω and V act as constants.
            let r_lim = SPEED_INPUT_MAX_MPS / r;
            (if self.kin.wheel_speed.abs() < r_lim { dw } else { 0.0 },
             if self.op.speed_mps.abs() < SPEED_INPUT_MAX_MPS { dv } else { 0.0 })
        } else {
            (0.0, 0.0)
        };
        let via_slip = |k: usize, field: &dyn Fn(&Outputs) -> f64| -> f64 {
            let direct = if k < 4 { field(&p[k]) } else { 0.0 };
            if !self.kin.on {
                return direct;
            }
            match k {
                0 => 0.0, // the slip input is ignored
                2 => direct + field(&p[0]) * ds_dv,
                4 => field(&p[0]) * ds_dw,
                _ => direct,
            }
        };
        let k = i as usize;
        Ok(match o {
            Output::SlipUsed => match (self.kin.on, i) {
                (false, Input::Slip) => 1.0,
                (true, Input::Speed) => ds_dv,
                (true, Input::WheelSpeed) => ds_dw,
                _ => 0.0,
            },
            Output::WheelTorque => -r * via_slip(k, &|x: &Outputs| x.force_n),
            _ => via_slip(k, &|x: &Outputs| output_field(x, o)),
        })
    }

    fn serialize_state(&self) -> Vec<u8> {
        state_image::write(self)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        *self = state_image::read(bytes, &self.params)?;
        Ok(())
    }
}

#[cfg(test)]
mod cache_tests;
