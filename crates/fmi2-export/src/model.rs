//! The trait a model implements to be exported as an FMI 2.0 Co-Simulation FMU.
//!
//! The layer (state machine, argument checks, logging, FMU state handling) is
//! generic over this trait; the model sees only plain Rust values.

use std::path::Path;

use crate::logger::Logger;
use crate::variables::ModelInterface;

/// What `fmi2Instantiate` was given, already checked and copied.
pub struct InstantiateContext<'a> {
    /// `instanceName` (non-empty).
    pub instance_name: &'a str,
    /// `fmuGUID` as given by the master (non-empty); the model checks it.
    pub guid: &'a str,
    /// `fmuResourceLocation` decoded to a local directory, when it was a `file:` URI.
    pub resource_dir: Option<&'a Path>,
    /// Logger of this instance, for messages during instantiation.
    pub logger: &'a Logger,
}

/// A co-simulation model. One value of `Self` is one FMU instance's model data.
///
/// Value references passed to `get_real`, `set_real` and `directional_derivative`
/// have already been checked by the layer: they exist in [`CoSimModel::interface`],
/// the value is finite and within min/max, and the call is legal in the current
/// state for the variable's causality and variability.
pub trait CoSimModel: Clone + Send + 'static {
    /// The model's interface. Must return the same table on every call.
    fn interface() -> &'static ModelInterface;

    /// Create an instance: read resources, check the GUID. An `Err` message is
    /// logged by the layer and `fmi2Instantiate` returns NULL.
    fn instantiate(ctx: &InstantiateContext<'_>) -> Result<Self, String>
    where
        Self: Sized;

    /// Current value of a variable. A non-finite value is not passed on: the layer
    /// turns it into `fmi2Error` with a message naming the variable.
    fn get_real(&self, vr: u32) -> f64;

    /// Set a variable; `Err` names the problem (the layer adds the variable name).
    /// On `Err` the model must be unchanged.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;

    /// Whether [`CoSimModel::set_real`] can return `Err` for `vr` with a value the
    /// layer's checks passed (default: `true`). An `fmi2SetReal` of several values
    /// is all or nothing: the layer copies the model before writing only when one of
    /// the values can be refused, so answering `false` for plain inputs keeps that
    /// copy off the hot path. Asked once per variable when an instance is made (the
    /// answer is kept with the variable), so it must depend on `vr` alone.
    fn set_real_can_fail(vr: u32) -> bool {
        let _ = vr;
        true
    }

    /// Called at `fmi2ExitInitializationMode`: validate parameters, set initial states.
    fn exit_initialization_mode(&mut self, start_time: f64) -> Result<(), String>;

    /// Advance from `t` by `h` (> 0) with the inputs held constant.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;

    /// Partial derivative ∂(unknown)/∂(known) at the current point.
    fn directional_derivative(&self, unknown_vr: u32, known_vr: u32) -> Result<f64, String>;

    /// Pointer-free byte image of the model state (values, parameters, internal states).
    fn serialize_state(&self) -> Vec<u8>;

    /// Restore a state written by [`CoSimModel::serialize_state`] of the same model.
    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String>;
}
