//! The QUALITYRAIL tyre-to-rail longitudinal force model (Müller & Blundell):
//! a parabola from A(0,0) with its vertex at the peak B(x1,y1), continued by the
//! straight line through the locked-wheel point C(1,y2) that touches the parabola
//! at D(x0, p(x0)). x1, y1, y2 depend on vertical load and speed (dry and wet sets,
//! blended by wetness). Plain Rust; knows nothing of FMI.
//!
//! Sign convention ISO 8855: slip s = (ω·R − V)/|V|, negative when braking
//! (−1 = locked wheel); force positive forward; F(−s) = −F(s).
//!
//! CONTRACT: the public items listed here are used by the FMU binding and the CLI.
//! Names and signatures are fixed; add more items freely.
//!
//! - `curve::DefiningPoints { x1, y1, y2 }` (y = friction coefficient, force/load),
//!   `DefiningPoints::tangent_slip(&self) -> Option<f64>` (x0, None if no real tangent
//!   point in [0,1)), `DefiningPoints::mu(&self, s) -> f64` and
//!   `DefiningPoints::mu_and_slope(&self, s) -> (f64, f64)` (odd in s, holds at |s|>1).
//! - `params::Params` (serde, TOML, `#[serde(deny_unknown_fields)]`, Clone, Debug, PartialEq):
//!   `Params::from_toml_str(text: &str, source: &str) -> Result<Params, ParamError>`,
//!   `Params::from_file(path: &Path) -> Result<Params, ParamError>`,
//!   `Params::validate(&self) -> Result<(), ParamError>`,
//!   `Params::to_toml_string(&self) -> String`.
//!   `ParamError: std::error::Error + Display` naming the source, line (where known) and
//!   the field, e.g. `data/x.toml:12: dry.x1.at_reference = 1.2: must be in (0, 1)`.
//! - `params::COEFFICIENTS: &[Coefficient]`, every scalar of `Params` once, in a fixed
//!   order: `Coefficient { name: &'static str /* dotted TOML path, e.g. "dry.x1.at_reference",
//!   "dry.x1.load_c2" */, unit: &'static str /* "1", "N", "m/s", "m" */,
//!   description: &'static str, tunable: bool, min: Option<f64>, max: Option<f64>
//!   /* physical bounds where they exist, e.g. a length ≥ 0 */, get: fn(&Params) -> f64,
//!   set: fn(&mut Params, f64) }`.
//! - `Operating { slip, load_n, speed_mps, wetness }` (Copy).
//! - `Outputs { force_n, mu, slip_stiffness_n, x1, y1, y2, x0 }` (Copy, Default):
//!   force (N), force/load (1), ∂F/∂s (N), current defining points (1), tangent slip (1).
//! - `TyreState` (Clone, Default, PartialEq, Debug): internal states (lagged force, N);
//!   `TyreState::to_vec(&self) -> Vec<f64>`, `TyreState::from_slice(&[f64]) -> Option<TyreState>`.
//! - `Model::new(params: Params) -> Result<Model, ParamError>` (validates),
//!   `Model::params(&self) -> &Params`,
//!   `Model::points(&self, load_n, speed_mps, wetness) -> DefiningPoints` (scaled, clamped),
//!   `Model::steady(&self, op: &Operating) -> Outputs`,
//!   `Model::initial_state(&self, op: &Operating) -> TyreState` (steady state at op),
//!   `Model::advance(&self, state: &mut TyreState, op: &Operating, h_s: f64)`
//!   (exact over h with op held constant; finite as V → 0),
//!   `Model::output(&self, state: &TyreState, op: &Operating) -> Outputs`
//!   (equals `steady` when relaxation length is 0),
//!   `Model::output_partials(&self, state: &TyreState, op: &Operating) -> [Outputs; 4]`
//!   (∂outputs/∂slip, ∂/∂load_n, ∂/∂speed_mps, ∂/∂wetness).
//! - `Model::points_at(&self, op: &Operating) -> PointsAt` (the defining points, and for the
//!   base model the curve, at op's bounded load, speed and wetness) and the evaluations
//!   reusing them, each equal bit for bit to the one without `_at`:
//!   `Model::steady_at(&self, op, &PointsAt) -> Outputs`,
//!   `Model::output_at(&self, state, op, &PointsAt) -> Outputs`,
//!   `Model::advance_at(&self, &mut state, op, h_s, &PointsAt)`
//!   (points for another load, speed or wetness are not used: fresh ones are computed).
//! - `magic_formula::MagicFormula` (pure-longitudinal Fx0 with load-dependent B,C,D,E) for
//!   the benchmark and later comparison: `MagicFormula::force(&self, slip, load_n) -> f64`.
//!
//! Modules: [`curve`] (μ(s) for one point set), [`surfaces`] (points vs load, speed,
//! wetness), [`params`] (TOML file, [`params::COEFFICIENTS`], errors),
//! [`validation`] (the rules), [`state`] (state and relaxation step), [`model`]
//! (the evaluation), [`magic_formula`] (comparison model), [`kinematics`] (the kinematic
//! slip (ω·R − V)/max(|V|, 0.3 m/s) and the transient slip
//! [`kinematics::TransientSlip`]: a relaxation-length deformation state that gives the
//! slip from ω (rad/s), R (m) and V (m/s) through standstill, for the FMU's kinematic mode).
//!
//! Optional effects ([`effects`]: rolling resistance, relaxation lag, judder, thermal,
//! sliding velocity, asymmetry): each an optional `[effects.*]` parameter table, off by
//! default, with its states appended to [`TyreState`].

#![warn(missing_docs)]

pub mod coefficients;
pub mod curve;
pub mod effects;
mod error;
pub mod kinematics;
pub mod magic_formula;
pub mod model;
pub mod params;
mod spans;
pub mod state;
pub mod stepper;
pub mod surfaces;
pub mod validation;

pub use coefficients::{Coefficient, COEFFICIENTS};
pub use curve::DefiningPoints;
pub use magic_formula::MagicFormula;
pub use model::{Model, Operating, Outputs, PointsAt};
pub use params::{ParamError, Params};
pub use state::TyreState;
pub use stepper::{StepForce, Stepper};
