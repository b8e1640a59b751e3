//! Parameterisation of the QUALITYRAIL model from braked-wheel rig campaigns
//! (format: `qualityrail_campaign::format`).
//!
//! The fit has three steps, as in the paper's procedure:
//!
//! 1. [`points`]: per scenario (one load, speed and rail condition), the defining points
//!    B(x1, y1) and C(1, y2), from all its samples, robust against noise and oscillation.
//! 2. [`surface`]: per condition and coordinate, the load and speed dependence
//!    `A·f_load·f_speed`, each factor linear or quadratic as chosen by leave-one-scenario-out
//!    cross-validation.
//! 3. [`refine`] (optional): all coefficients of a condition together, by direct least
//!    squares on the raw force samples.
//!
//! [`pipeline::fit_campaign`] runs them and assembles a valid parameter set. [`magic`] fits
//! the comparison model, a pure-longitudinal Magic Formula, to the same data; [`metrics`]
//! has the per-scenario errors (RMSE in N, RMSE / peak force) and a noise estimate.
//! [`lm`] is the small Levenberg–Marquardt solver all fits use.
//!
//! [`bootstrap`] gives every fitted coefficient an uncertainty by resampling whole runs
//! within each scenario and refitting (in parallel), plus scenario-level residuals of the
//! laws and a campaign-level model-form term ([`form`]).
//!
//! Measured inputs: [`noise`] estimates every run's slip offset and slip and force noise
//! from its free rolling; with a noisy slip, steps 1 and 3 fit by errors in variables
//! ([`eiv`]: orthogonal distance with the measured variances) instead of regressing the
//! force on the noisy slip, which would flatten the initial slope. Raw channels (wheel
//! speed instead of slip): [`calibration`] finds each run's rolling radius from the same
//! free rolling.
//!
//! Units: forces in N, loads in N, speeds in m/s; slips, friction coefficients and
//! factor coefficients dimensionless. Sign convention ISO 8855 (braking negative).
#![warn(missing_docs)]

pub mod bootstrap;
pub mod calibration;
pub mod data;
pub mod eiv;
pub mod form;
pub mod lm;
pub mod magic;
pub mod metrics;
pub mod noise;
pub mod params;
pub mod pipeline;
pub mod points;
pub mod refine;
pub mod surface;

pub use data::{Condition, ScenarioData};
pub use pipeline::{default_holdout, fit_campaign, Fit, FitError, FitOptions, Stage};
