//! The internal state of the tyre and the exact first-order relaxation step.

/// Internal states of the model: at present the lagged longitudinal force.
///
/// Serialised as a flat `Vec<f64>` (for FMU state snapshots); later optional
/// effects append their states after the existing ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TyreState {
    /// Lagged longitudinal force (N); equals the steady force when σ = 0.
    pub force_n: f64,
    /// Lagged slip seen by the curve (1), used by the `relaxation_lag` effect.
    pub slip_lag: f64,
    /// Stored sliding work (J), used by the `thermal` effect; 0 at the start of a run.
    pub sliding_work_j: f64,
    /// Judder oscillator phase (rad), used by the `judder` effect.
    pub judder_phase_rad: f64,
}

impl TyreState {
    /// Number of values in [`TyreState::to_vec`].
    pub const LEN: usize = 4;

    /// The states as a flat vector: `[force_n (N), slip_lag (1), sliding_work_j (J),
    /// judder_phase_rad (rad)]`.
    pub fn to_vec(&self) -> Vec<f64> {
        vec![self.force_n, self.slip_lag, self.sliding_work_j, self.judder_phase_rad]
    }

    /// The state from [`TyreState::to_vec`] output (or the older one-value form
    /// `[force_n]`, the effect states then 0); `None` if the length is wrong or a value
    /// is not finite.
    pub fn from_slice(values: &[f64]) -> Option<TyreState> {
        if !values.iter().all(|v| v.is_finite()) {
            return None;
        }
        match values {
            [force_n] => Some(TyreState { force_n: *force_n, ..TyreState::default() }),
            [force_n, slip_lag, sliding_work_j, judder_phase_rad] => Some(TyreState {
                force_n: *force_n,
                slip_lag: *slip_lag,
                sliding_work_j: *sliding_work_j,
                judder_phase_rad: *judder_phase_rad,
            }),
            _ => None,
        }
    }
}

/// One exact step of the first-order lag `dF/dt = (F_ss − F)·|V|/σ` with F_ss and V
/// held over the step: `F_ss + (F − F_ss)·exp(−h·|V|/σ)` (N).
///
/// Computed as `F + (F_ss − F)·(1 − exp(−x))` with `1 − exp(−x)` from `exp_m1`, so the
/// force holds exactly at x = 0 and small steps stay accurate. `sigma_m` > 0 (m),
/// `h_s` ≥ 0 (s; negative is treated as 0). Finite as V → 0, where the force holds.
#[inline]
pub fn relax(force_n: f64, steady_n: f64, speed_mps: f64, sigma_m: f64, h_s: f64) -> f64 {
    relax_by(force_n, steady_n, approach(speed_mps, sigma_m, h_s))
}

/// The approach `1 − exp(−h·|V|/σ)` (1) of one [`relax`] step, from `exp_m1`: it depends
/// on the speed (m/s), σ (m) and the step h (s; negative is treated as 0) only.
#[inline]
pub fn approach(speed_mps: f64, sigma_m: f64, h_s: f64) -> f64 {
    let x = h_s.max(0.0) * speed_mps.abs() / sigma_m;
    -(-x).exp_m1()
}

/// One [`relax`] step of `force_n` towards `steady_n` (N) with its [`approach`] (1)
/// known: `F + (F_ss − F)·approach` (N).
#[inline(always)]
pub fn relax_by(force_n: f64, steady_n: f64, approach: f64) -> f64 {
    force_n + (steady_n - force_n) * approach
}
