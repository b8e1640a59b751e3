//! The rig's truth: the QUALITYRAIL model of a documented parameter set, with the
//! truth-side [`Effects`] that act on the curve itself (asymmetry, thermal drift,
//! sliding-velocity dependence). Lag, judder, rolling resistance and load oscillation
//! act in time and are applied by the rig's integrator ([`super::simulate_run`]).

use qualityrail_model::{Model, ParamError, Params};

use crate::effects::Effects;

/// The truth model and the effects.
#[derive(Clone, Debug)]
pub struct Truth {
    model: Model,
    effects: Effects,
}

/// The curve force at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveForce {
    /// Steady-state curve force (N), ISO 8855 sign.
    pub force_n: f64,
    /// Its slip stiffness ∂F/∂s (N), effects' own slip dependence left out.
    pub stiffness_n: f64,
    /// Peak slip x1 of the curve in use (1).
    pub x1: f64,
    /// Peak friction y1 of the curve in use (1), thermal factor included.
    pub y1: f64,
}

impl Truth {
    /// Validates `params` (the truth parameter set) and combines it with `effects` as
    /// given (forms' parameters not drawn: see [`Effects::drawn`] and [`Truth::drawn`]).
    pub fn new(params: Params, effects: Effects) -> Result<Truth, ParamError> {
        Ok(Truth {
            model: Model::new(params)?,
            effects,
        })
    }

    /// Validates `params` and combines it with `effects` whose per-campaign form
    /// parameters are drawn from the campaign seed `seed` ([`Effects::drawn`]), as
    /// [`simulate`](super::simulate) does.
    pub fn drawn(params: Params, effects: Effects, seed: u64) -> Result<Truth, ParamError> {
        Truth::new(params, effects.drawn(seed))
    }

    /// The truth model (without effects).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The effects.
    pub fn effects(&self) -> &Effects {
        &self.effects
    }

    /// Relaxation length of the force lag (m): the truth set's own plus the
    /// `relaxation_lag` effect's at the reference load 25 kN; 0 = no lag.
    pub fn relaxation_length_m(&self) -> f64 {
        self.model.relaxation_length_m() + self.effects.relaxation_length_m()
    }

    /// Relaxation length of the force lag (m) at the run's nominal vertical load
    /// `load_n` (N): the truth set's own plus the `relaxation_lag` effect's force lag
    /// (0 with its `slip_lag` form); 0 = no lag.
    pub fn force_lag_length_m(&self, load_n: f64) -> f64 {
        self.model.relaxation_length_m() + self.effects.force_lag_length_m(load_n)
    }

    /// Relaxation length of the slip lag (m) of `relaxation_lag@slip_lag`; 0 otherwise.
    pub fn slip_lag_length_m(&self) -> f64 {
        self.effects.slip_lag_length_m()
    }

    /// Largest friction coefficient of the curve at these conditions over both
    /// directions (1): max(y1, y2) of the braking and of the driving curve, times the
    /// largest thermal factor (1 unless a thermal form can raise friction).
    pub fn max_friction(&self, load_n: f64, speed_mps: f64, wetness: f64) -> f64 {
        let p = self.model.points(load_n, speed_mps, wetness);
        let d = self.effects.points_at(p, 1.0);
        let mu = p.y1.max(p.y2).max(d.y1).max(d.y2);
        let k = self.effects.max_thermal_factor();
        if k > 1.0 {
            mu * k
        } else {
            mu
        }
    }

    /// The steady curve force at slip (1), actual vertical load (N), speed (m/s),
    /// wetness (1) and accumulated sliding work `thermal_j` (J).
    pub fn curve(
        &self,
        slip: f64,
        load_n: f64,
        speed_mps: f64,
        wetness: f64,
        thermal_j: f64,
    ) -> CurveForce {
        if load_n <= 0.0 {
            return CurveForce {
                force_n: 0.0,
                stiffness_n: 0.0,
                x1: 0.0,
                y1: 0.0,
            };
        }
        let points = self
            .effects
            .points_at(self.model.points(load_n, speed_mps, wetness), slip);
        let k = self.effects.thermal_factor(thermal_j);
        let points = qualityrail_model::DefiningPoints {
            y1: points.y1 * k,
            y2: points.y2 * k,
            ..points
        };
        let (mu, slope) = points.mu_and_slope(slip);
        let sliding = self
            .effects
            .sliding_factor(slip, points.x1, speed_mps, wetness);
        CurveForce {
            force_n: mu * sliding * load_n,
            stiffness_n: slope * sliding * load_n,
            x1: points.x1,
            y1: points.y1,
        }
    }
}
