//! `TyreFmu`: the tyre model behind the generic FMI layer. Maps value references to
//! inputs, outputs and coefficients, and steps the model's internal states.

use fmi2_export::{CoSimModel, InstantiateContext, ModelInterface};
use qualityrail_model::params::{Params, COEFFICIENTS};
use qualityrail_model::{Model, Operating, Outputs, TyreState};

use crate::guid::guid_for;
use crate::state_image;
use crate::variables::{self, Input, Output, Role};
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

fn output_field(o: &Outputs, which: Output) -> f64 {
    match which {
        Output::Force => o.force_n,
        Output::Mu => o.mu,
        Output::SlipStiffness => o.slip_stiffness_n,
        Output::X1 => o.x1,
        Output::Y1 => o.y1,
        Output::Y2 => o.y2,
        Output::X0 => o.x0,
    }
}

impl TyreFmu {
    /// A fresh instance from a parameter set (validated), with start inputs.
    pub fn new(params: Params) -> Result<Self, String> {
        let model = Model::new(params.clone()).map_err(|e| e.to_string())?;
        let op = start_inputs(&params);
        let state = model.initial_state(&op);
        Ok(TyreFmu { params, model, op, state, initialized: false })
    }

    fn current_state(&self) -> TyreState {
        if self.initialized {
            self.state.clone()
        } else {
            self.model.initial_state(&self.op)
        }
    }

    /// Current outputs (before initialisation ends: the steady state at the inputs).
    pub fn outputs(&self) -> Outputs {
        if self.initialized {
            self.model.output(&self.state, &self.op)
        } else {
            self.model.steady(&self.op)
        }
    }

    fn input_mut(&mut self, which: Input) -> &mut f64 {
        match which {
            Input::Slip => &mut self.op.slip,
            Input::Load => &mut self.op.load_n,
            Input::Speed => &mut self.op.speed_mps,
            Input::Wetness => &mut self.op.wetness,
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

    fn get_real(&self, vr: u32) -> f64 {
        match variables::role_of(vr) {
            Some(Role::Input(i)) => match i {
                Input::Slip => self.op.slip,
                Input::Load => self.op.load_n,
                Input::Speed => self.op.speed_mps,
                Input::Wetness => self.op.wetness,
            },
            Some(Role::Output(o)) => output_field(&self.outputs(), o),
            Some(Role::Coefficient(i)) => (COEFFICIENTS[i].get)(&self.params),
            None => f64::NAN,
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        match variables::role_of(vr) {
            Some(Role::Input(i)) => {
                *self.input_mut(i) = value;
                Ok(())
            }
            Some(Role::Coefficient(i)) => {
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
                Ok(())
            }
            Some(Role::Output(_)) | None => Err("not settable".to_string()),
        }
    }

    fn set_real_can_fail(vr: u32) -> bool {
        // Inputs are stored as given (the layer has checked them); only a coefficient
        // can be refused (it must leave a valid parameter set once initialised).
        !matches!(variables::role_of(vr), Some(Role::Input(_)))
    }

    fn exit_initialization_mode(&mut self, _start_time: f64) -> Result<(), String> {
        self.model = Model::new(self.params.clone()).map_err(|e| format!("invalid parameters: {e}"))?;
        self.state = self.model.initial_state(&self.op);
        self.initialized = true;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        self.model.advance(&mut self.state, &self.op, h);
        Ok(())
    }

    fn directional_derivative(&self, unknown_vr: u32, known_vr: u32) -> Result<f64, String> {
        let Some(Role::Output(o)) = variables::role_of(unknown_vr) else {
            return Err(format!("value reference {unknown_vr} is not an output"));
        };
        let Some(Role::Input(i)) = variables::role_of(known_vr) else {
            return Err(format!("value reference {known_vr} is not an input"));
        };
        let partials = self.model.output_partials(&self.current_state(), &self.op);
        Ok(output_field(&partials[i as usize], o))
    }

    fn serialize_state(&self) -> Vec<u8> {
        state_image::write(self)
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        *self = state_image::read(bytes, &self.params)?;
        Ok(())
    }
}
