//! The model: surfaces + curve + optional relaxation, evaluated at an operating point.

use crate::curve::{Curve, DefiningPoints};
use crate::params::{ParamError, Params};
use crate::state::{relax, TyreState};
use crate::surfaces::Surfaces;

/// Inputs of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Operating {
    /// Longitudinal slip s = (ω·R − V)/|V| (1), ISO 8855: negative when braking, −1 locked.
    pub slip: f64,
    /// Vertical load Fz (N), positive pressing the tyre on the rail; below
    /// [`LOAD_CONTACT_MIN_N`] (also ≤ 0) = wheel lifted.
    pub load_n: f64,
    /// Longitudinal speed V (m/s); the surfaces use |V|.
    pub speed_mps: f64,
    /// Rail wetness (1): 0 dry, 1 wet, blended linearly between (clamped to [0, 1]).
    pub wetness: f64,
}

/// Largest vertical load the model evaluates (N): a larger load acts as this one.
/// The plausibility limit of the parameter loads
/// ([`crate::validation::LOAD_MAX_PLAUSIBLE_N`], 100 t on one tyre), so every output
/// stays finite up to `f64::MAX`.
pub const LOAD_INPUT_MAX_N: f64 = crate::validation::LOAD_MAX_PLAUSIBLE_N;

/// Smallest vertical load that counts as contact (N): a smaller load (also a
/// denormal one) is a lifted wheel with zero force, so `mu` = force/load stays finite
/// while a lagged force decays.
pub const LOAD_CONTACT_MIN_N: f64 = 1.0e-3;

/// Largest speed magnitude |V| the model evaluates (m/s, 360 km/h): a faster speed
/// acts as ±this one (the surfaces clamp further, to their validity range).
pub const SPEED_INPUT_MAX_MPS: f64 = 100.0;

/// Largest slip magnitude the model evaluates (1): a larger slip acts as ±this one.
/// The curve and every effect but the slip lag already hold beyond |s| = 1.
pub const SLIP_INPUT_MAX: f64 = 100.0;

/// `x` limited to [−max, max] by comparisons; NaN stays NaN.
#[inline(always)]
fn symmetric_limit(x: f64, max: f64) -> f64 {
    if x > max {
        max
    } else if x < -max {
        -max
    } else {
        x
    }
}

impl Operating {
    /// The inputs as the model evaluates them, finite outputs over the whole `f64`
    /// range: slip limited to ±[`SLIP_INPUT_MAX`] (1), load below
    /// [`LOAD_CONTACT_MIN_N`] set to 0 (lifted) and above [`LOAD_INPUT_MAX_N`] limited
    /// to it (N), speed limited to ±[`SPEED_INPUT_MAX_MPS`] (m/s); wetness is clamped
    /// to [0, 1] where it is used. Inputs within these ranges are unchanged (bit for
    /// bit); a NaN stays NaN.
    #[inline(always)]
    pub fn bounded(&self) -> Operating {
        let load_n = if self.load_n < LOAD_CONTACT_MIN_N {
            0.0
        } else if self.load_n > LOAD_INPUT_MAX_N {
            LOAD_INPUT_MAX_N
        } else {
            self.load_n
        };
        Operating {
            slip: symmetric_limit(self.slip, SLIP_INPUT_MAX),
            load_n,
            speed_mps: symmetric_limit(self.speed_mps, SPEED_INPUT_MAX_MPS),
            wetness: self.wetness,
        }
    }
}

/// Outputs of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Outputs {
    /// Longitudinal force (N), positive forward, odd in slip.
    pub force_n: f64,
    /// Force / load (1); 0 when the wheel is lifted (load < [`LOAD_CONTACT_MIN_N`]).
    pub mu: f64,
    /// Steady-state slip stiffness ∂F/∂s (N); 0 when the wheel is lifted.
    pub slip_stiffness_n: f64,
    /// Current peak slip x1 (1).
    pub x1: f64,
    /// Current peak friction coefficient y1 (1).
    pub y1: f64,
    /// Current locked-wheel friction coefficient y2 (1).
    pub y2: f64,
    /// Current tangent slip x0 (1), in [0, 1].
    pub x0: f64,
}

/// The defining points, and for the base model the curve through them, at one load,
/// speed and wetness: what [`Model::steady_at`], [`Model::output_at`] and
/// [`Model::advance_at`] reuse while only the slip or the states change (the usual
/// case inside one communication step of a co-simulation master, where load, speed
/// and wetness are held).
///
/// Made by [`Model::points_at`] for one model and valid only for that model (a new
/// parameter set needs new points). It is keyed on the bit patterns of the
/// [`Operating::bounded`] load, speed and wetness; an evaluation given points for
/// other inputs computes fresh ones, so a stale value costs time, never accuracy.
/// None of the effects makes the points depend on a state: the asymmetry acts on a copy
/// of them inside each evaluation, and the thermal and sliding-velocity factors on the
/// force of the curve through them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointsAt {
    /// Bit patterns of the bounded load (N), speed (m/s) and wetness (1).
    key: [u64; 3],
    /// The defining points there (1), as [`Model::points`] returns them.
    points: DefiningPoints,
    /// The curve through `points`, for the base model (no effect on); `None` with effects.
    curve: Option<Curve>,
}

impl PointsAt {
    /// The defining points (1).
    pub fn points(&self) -> DefiningPoints {
        self.points
    }

    /// Whether these are the points for `op`'s load, speed and wetness (compared as
    /// [`Operating::bounded`] bit patterns; the slip does not matter).
    #[inline]
    pub fn matches(&self, op: &Operating) -> bool {
        self.matches_bounded(&op.bounded())
    }

    /// [`PointsAt::matches`] for inputs already bounded.
    #[inline(always)]
    fn matches_bounded(&self, op: &Operating) -> bool {
        // Three scalar comparisons (not an array compare, which the compiler would
        // assemble in memory first).
        (self.key[0] == op.load_n.to_bits())
            & (self.key[1] == op.speed_mps.to_bits())
            & (self.key[2] == op.wetness.to_bits())
    }
}

/// The base model's outputs (force N, μ 1, slip stiffness N, x1, y1, y2, x0) at bounded
/// `op` from the curve through its defining points.
#[inline(always)]
pub(crate) fn base_outputs(op: &Operating, curve: &Curve) -> [f64; 7] {
    let points = curve.points;
    let (mu, slope) = curve.mu_and_slope(op.slip);
    let load = if op.load_n > 0.0 { op.load_n } else { 0.0 };
    let mu = if load > 0.0 { mu } else { 0.0 };
    [mu * load, mu, slope * load, points.x1, points.y1, points.y2, curve.x0]
}

/// A validated parameter set, ready to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    params: Params,
    surfaces: Surfaces,
    /// Whether any optional effect is on (then evaluation goes through [`crate::effects`]).
    effects_on: bool,
}

impl Model {
    /// Validates `params` and precomputes the surfaces.
    pub fn new(params: Params) -> Result<Model, ParamError> {
        params.validate()?;
        let surfaces = Surfaces::new(&params);
        let effects_on = !params.effects.is_off();
        Ok(Model {
            params,
            surfaces,
            effects_on,
        })
    }

    /// The parameters (N, m/s, m, 1 as named).
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Replaces the parameters (e.g. after changing a tunable scaling factor);
    /// on error the model is unchanged.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        *self = Model::new(params)?;
        Ok(())
    }

    /// The precomputed surfaces.
    pub fn surfaces(&self) -> &Surfaces {
        &self.surfaces
    }

    /// The relaxation length σ (m); 0 = steady state.
    pub fn relaxation_length_m(&self) -> f64 {
        self.params.dynamics.relaxation_length_m
    }

    /// The defining points (1) at load (N), speed (m/s) and wetness (1): scaled, with
    /// the inputs clamped to the validity ranges. Validation guarantees x1 ∈ (0, 1),
    /// y1 > 0, y2 > 0 over the whole clamped input box (the factor ranges are checked
    /// exactly and blending is convex), so no further clamping is needed here.
    /// Finite inputs give finite outputs; a NaN input gives NaN outputs.
    #[inline]
    pub fn points(&self, load_n: f64, speed_mps: f64, wetness: f64) -> DefiningPoints {
        self.surfaces.points(load_n, speed_mps, wetness)
    }

    /// Whether any optional effect ([`crate::effects`]) is on.
    pub fn effects_on(&self) -> bool {
        self.effects_on
    }

    /// Steady-state outputs at `op` (no relaxation; with effects: their equilibrium,
    /// i.e. no stored sliding work and judder phase 0). Like every evaluation it uses
    /// [`Operating::bounded`] inputs, so finite inputs give finite outputs.
    #[inline(always)]
    pub fn steady(&self, op: &Operating) -> Outputs {
        let op = &op.bounded();
        // The two paths join as plain numbers, not as an `Outputs` returned through
        // memory by the effects path, so that the plain path, inlined into a caller's
        // loop, writes its outputs once and directly.
        let [force_n, mu, slip_stiffness_n, x1, y1, y2, x0] = if self.effects_on {
            let o = crate::effects::steady(self, op);
            [o.force_n, o.mu, o.slip_stiffness_n, o.x1, o.y1, o.y2, o.x0]
        } else {
            let points = self.points(op.load_n, op.speed_mps, op.wetness);
            base_outputs(op, &Curve::new(points))
        };
        Outputs { force_n, mu, slip_stiffness_n, x1, y1, y2, x0 }
    }

    /// [`Model::steady`]'s force (N) at `op`, bit for bit, without the other outputs.
    #[inline]
    pub fn steady_force(&self, op: &Operating) -> f64 {
        let op = &op.bounded();
        if self.effects_on {
            return crate::effects::steady_force(self, op);
        }
        let points = self.points(op.load_n, op.speed_mps, op.wetness);
        base_outputs(op, &Curve::new(points))[0]
    }

    /// The defining points (and for the base model the curve) at `op`'s load, speed
    /// and wetness, for [`Model::steady_at`], [`Model::output_at`] and
    /// [`Model::advance_at`] at any slip and state there.
    #[inline(always)]
    pub fn points_at(&self, op: &Operating) -> PointsAt {
        let op = &op.bounded();
        let points = self.points(op.load_n, op.speed_mps, op.wetness);
        PointsAt {
            key: [op.load_n.to_bits(), op.speed_mps.to_bits(), op.wetness.to_bits()],
            points,
            curve: (!self.effects_on).then(|| Curve::new(points)),
        }
    }

    /// `at` if it holds the points for bounded `op`, else fresh ones made in `fresh`:
    /// what every `*_at` evaluation uses, so stale points cost time, never accuracy.
    #[inline(always)]
    fn points_for<'a>(&self, op: &Operating, at: &'a PointsAt, fresh: &'a mut Option<PointsAt>) -> &'a PointsAt {
        if at.matches_bounded(op) {
            at
        } else {
            fresh.insert(self.points_at(op))
        }
    }

    /// The base model's outputs at bounded `op` with the points `at` (for `op`).
    #[inline(always)]
    fn base_at(&self, op: &Operating, at: &PointsAt) -> [f64; 7] {
        match &at.curve {
            Some(curve) => base_outputs(op, curve),
            None => base_outputs(op, &Curve::new(at.points)),
        }
    }

    /// [`Model::steady`] with the points `at` computed beforehand
    /// ([`Model::points_at`]): equal to it bit for bit. Points for another load,
    /// speed or wetness are not used (fresh ones are computed).
    #[inline]
    pub fn steady_at(&self, op: &Operating, at: &PointsAt) -> Outputs {
        let op = &op.bounded();
        let mut fresh = None;
        let at = self.points_for(op, at, &mut fresh);
        let [force_n, mu, slip_stiffness_n, x1, y1, y2, x0] = if self.effects_on {
            let o = crate::effects::steady_with(self, op, at.points);
            [o.force_n, o.mu, o.slip_stiffness_n, o.x1, o.y1, o.y2, o.x0]
        } else {
            self.base_at(op, at)
        };
        Outputs { force_n, mu, slip_stiffness_n, x1, y1, y2, x0 }
    }

    /// The state in equilibrium at `op`: the steady force (N).
    pub fn initial_state(&self, op: &Operating) -> TyreState {
        let op = &op.bounded();
        if self.effects_on {
            return crate::effects::initial_state(self, op);
        }
        TyreState {
            force_n: self.steady(op).force_n,
            ..TyreState::default()
        }
    }

    /// Advances `state` over `h_s` (s) with `op` held constant, exactly:
    /// `F ← F_ss + (F − F_ss)·exp(−h·|V|/σ)`. With σ = 0 the state becomes the
    /// steady force; with load ≤ 0 (wheel lifted) it becomes 0; a non-finite state
    /// is reset to the steady force. Finite as V → 0 (the force holds).
    pub fn advance(&self, state: &mut TyreState, op: &Operating, h_s: f64) {
        let op = &op.bounded();
        if self.effects_on {
            return crate::effects::advance(self, state, op, h_s);
        }
        let steady = self.steady(op).force_n;
        self.relax_to(state, op, steady, h_s);
    }

    /// The base model's force lag towards `steady` (N) over `h_s` (s) at bounded `op`.
    #[inline(always)]
    fn relax_to(&self, state: &mut TyreState, op: &Operating, steady: f64, h_s: f64) {
        let sigma = self.relaxation_length_m();
        state.force_n = if sigma <= 0.0 || op.load_n <= 0.0 || !state.force_n.is_finite() {
            steady
        } else {
            relax(state.force_n, steady, op.speed_mps, sigma, h_s)
        };
    }

    /// The base model's [`Model::output_and_advance`] at bounded `op` from the curve
    /// through its points there and the force lag's approach over the step
    /// ([`crate::state::approach`]; not read without a lag).
    #[inline(always)]
    pub(crate) fn base_step(&self, state: &mut TyreState, op: &Operating, curve: &Curve, approach: f64) -> Outputs {
        let [force_n, mu, slip_stiffness_n, x1, y1, y2, x0] = base_outputs(op, curve);
        let out = self.lagged(Outputs { force_n, mu, slip_stiffness_n, x1, y1, y2, x0 }, state, op);
        self.relax_by(state, op, force_n, approach);
        out
    }

    /// The base model's force lag over a step at bounded `op` towards the steady force
    /// `steady_n` (N), with the step's `approach` ([`crate::state::approach`]; not read
    /// without a lag): the state becomes the steady force without a lag, with the wheel
    /// lifted or from a non-finite state.
    #[inline(always)]
    fn relax_by(&self, state: &mut TyreState, op: &Operating, steady_n: f64, approach: f64) {
        let sigma = self.relaxation_length_m();
        state.force_n = if sigma <= 0.0 || op.load_n <= 0.0 || !state.force_n.is_finite() {
            steady_n
        } else {
            crate::state::relax_by(state.force_n, steady_n, approach)
        };
    }

    /// [`Model::advance`] with the points `at` computed beforehand
    /// ([`Model::points_at`]): equal to it bit for bit (see [`Model::steady_at`]).
    #[inline]
    pub fn advance_at(&self, state: &mut TyreState, op: &Operating, h_s: f64, at: &PointsAt) {
        let op = &op.bounded();
        let mut fresh = None;
        let at = self.points_for(op, at, &mut fresh);
        if self.effects_on {
            return crate::effects::advance_with(self, state, op, h_s, at.points);
        }
        let steady = self.base_at(op, at)[0];
        self.relax_to(state, op, steady, h_s);
    }

    /// Outputs at `op` with the current state. Equals [`Model::steady`] when σ = 0;
    /// otherwise the force is the lagged state (0 while load ≤ 0), `mu` = force/load,
    /// and the slip stiffness is the steady-state one.
    pub fn output(&self, state: &TyreState, op: &Operating) -> Outputs {
        let op = &op.bounded();
        if self.effects_on {
            return crate::effects::output(self, state, op);
        }
        let out = self.steady(op);
        self.lagged(out, state, op)
    }

    /// [`Model::base_step`]'s force output (N) and peak slip x1 (1), bit for bit,
    /// without the other outputs.
    #[inline(always)]
    pub(crate) fn base_force_step(&self, state: &mut TyreState, op: &Operating, curve: &Curve, approach: f64) -> (f64, f64) {
        // The other outputs are not read, so they are not computed.
        let force_n = base_outputs(op, curve)[0];
        // As `lagged` (kept apart: `lagged` written through a shared helper made the FMU's
        // step 1-2 ns slower through the C importer): the force is the state's (before
        // the step) where there is a lag.
        let out = if self.relaxation_length_m() > 0.0 {
            if op.load_n > 0.0 {
                state.force_n
            } else {
                0.0
            }
        } else {
            force_n
        };
        self.relax_by(state, op, force_n, approach);
        (out, curve.points.x1)
    }

    /// The base model's outputs with the lagged force of `state`, from the steady
    /// outputs `out` at bounded `op`.
    #[inline(always)]
    fn lagged(&self, mut out: Outputs, state: &TyreState, op: &Operating) -> Outputs {
        if self.relaxation_length_m() > 0.0 {
            if op.load_n > 0.0 {
                out.force_n = state.force_n;
                out.mu = state.force_n / op.load_n;
            } else {
                out.force_n = 0.0;
                out.mu = 0.0;
            }
        }
        out
    }

    /// [`Model::output`] at `state` and `op`, then [`Model::advance`] of `state` over
    /// `h_s` (s) with `op` held: equal to those two calls bit for bit, with the points and
    /// the curve they share computed once. The step of a simulation along sampled
    /// inputs (the output at a sample, the state carried to the next sample's time).
    #[inline]
    pub fn output_and_advance(&self, state: &mut TyreState, op: &Operating, h_s: f64) -> Outputs {
        let op = &op.bounded();
        if self.effects_on {
            let points = self.points(op.load_n, op.speed_mps, op.wetness);
            return crate::effects::output_and_advance_with(self, state, op, h_s, points);
        }
        let steady = self.steady(op);
        let out = self.lagged(steady, state, op);
        self.relax_to(state, op, steady.force_n, h_s);
        out
    }

    /// [`Model::output`] with the points `at` computed beforehand
    /// ([`Model::points_at`]): equal to it bit for bit (see [`Model::steady_at`]).
    #[inline]
    pub fn output_at(&self, state: &TyreState, op: &Operating, at: &PointsAt) -> Outputs {
        let op = &op.bounded();
        let mut fresh = None;
        let at = self.points_for(op, at, &mut fresh);
        if self.effects_on {
            return crate::effects::output_with(self, state, op, at.points);
        }
        let [force_n, mu, slip_stiffness_n, x1, y1, y2, x0] = self.base_at(op, at);
        self.lagged(Outputs { force_n, mu, slip_stiffness_n, x1, y1, y2, x0 }, state, op)
    }

    /// ∂(each [`Outputs`] field)/∂(slip, load_n, speed_mps, wetness), in that order
    /// (units: field unit per input unit). Analytic; at kinks (clamp edges, s = x0,
    /// |s| = 1, V = 0) the one-sided value of one side. With σ > 0 the force is a state,
    /// so its partials are 0 and `mu` = F/load has only ∂/∂load = −F/load².
    pub fn output_partials(&self, state: &TyreState, op: &Operating) -> [Outputs; 4] {
        let op = &op.bounded();
        if self.effects_on {
            return crate::effects::output_partials(self, state, op);
        }
        let points = self.points(op.load_n, op.speed_mps, op.wetness);
        let curve = Curve::new(points);
        let (mu, slope) = curve.mu_and_slope(op.slip);
        let sens = curve.sensitivity(op.slip);
        let pp = self.surfaces.partials(op.load_n, op.speed_mps, op.wetness);
        let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let lifted = op.load_n <= 0.0;
        let load = if lifted { 0.0 } else { op.load_n };

        let mut d = [Outputs::default(); 4];
        for (k, dp) in [(1, &pp.load), (2, &pp.speed), (3, &pp.wetness)] {
            d[k].x1 = dp[0];
            d[k].y1 = dp[1];
            d[k].y2 = dp[2];
            d[k].x0 = dot(&sens.x0, dp);
        }
        if !lifted {
            d[0].mu = slope;
            d[0].force_n = slope * load;
            d[0].slip_stiffness_n = sens.slope_ds * load;
            for (k, dp) in [(1, &pp.load), (2, &pp.speed), (3, &pp.wetness)] {
                let dmu = dot(&sens.mu, dp);
                let dslope = dot(&sens.slope, dp);
                d[k].mu = dmu;
                d[k].force_n = load * dmu;
                d[k].slip_stiffness_n = load * dslope;
            }
            d[1].force_n += mu;
            d[1].slip_stiffness_n += slope;
        }
        if self.relaxation_length_m() > 0.0 {
            for dk in &mut d {
                dk.force_n = 0.0;
                dk.mu = 0.0;
            }
            if !lifted {
                d[1].mu = -state.force_n / (load * load);
            }
        }
        d
    }
}
