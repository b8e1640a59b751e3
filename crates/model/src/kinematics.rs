//! Wheel kinematics: the steady longitudinal slip of a wheel from its angular speed ω
//! (rad/s), its rolling radius R (m) and its travel speed V (m/s), and back.
//!
//! This is the one definition of the kinematic slip in the workspace: `qualityrail
//! import` computes the campaign's slip with it from raw wheel-speed channels, the
//! virtual rig's raw output inverts it, and the FMU's kinematic mode is to call it too,
//! so that a campaign computed from raw channels has exactly the slip the FMU would see.
//!
//! Sign convention ISO 8855: s = (ω·R − V)/|V|, negative when braking, −1 for a locked
//! wheel (ω = 0), 0 for free rolling (ω·R = V), positive when driving.
//!
//! Low-speed regularisation: the denominator is max(|V|, v_floor) with
//! [`SLIP_SPEED_FLOOR_MPS`] = 0.3 m/s (the `v_floor` of `examples/shunting_model.py`).
//! Above the floor the slip is ISO 8855's exactly; below it the slip is the slip velocity
//! ω·R − V divided by the floor, so it stays finite at standstill (V = 0) and the tyre
//! acts there as a stiff viscous coupling instead of dividing by zero. A locked wheel
//! below the floor therefore shows |s| = |V|/v_floor < 1. Every rig speed (≥ 4 km/h =
//! 1.1 m/s) is above the floor.

/// The least denominator of the slip (m/s): s = (ω·R − V)/max(|V|, this). 0.3 m/s
/// (≈ 1 km/h), the `v_floor` of `examples/shunting_model.py`.
pub const SLIP_SPEED_FLOOR_MPS: f64 = 0.3;

/// Steady longitudinal slip (1) of a wheel turning at `omega_radps` (rad/s) with rolling
/// radius `radius_m` (m) at travel speed `speed_mps` (m/s): (ω·R − V)/max(|V|,
/// [`SLIP_SPEED_FLOOR_MPS`]). Finite for finite inputs; ISO 8855 signs (braking negative,
/// −1 at ω = 0 for V ≥ the floor).
pub fn longitudinal_slip(omega_radps: f64, radius_m: f64, speed_mps: f64) -> f64 {
    longitudinal_slip_with_floor(omega_radps, radius_m, speed_mps, SLIP_SPEED_FLOOR_MPS)
}

/// [`longitudinal_slip`] with the denominator's floor `floor_mps` (m/s, > 0) given:
/// (ω·R − V)/max(|V|, floor_mps).
pub fn longitudinal_slip_with_floor(
    omega_radps: f64,
    radius_m: f64,
    speed_mps: f64,
    floor_mps: f64,
) -> f64 {
    (omega_radps * radius_m - speed_mps) / speed_mps.abs().max(floor_mps)
}

/// The wheel's angular speed (rad/s) at slip `slip` (1), positive rolling radius
/// `radius_m` (m) and travel speed `speed_mps` (m/s): the inverse of [`longitudinal_slip`],
/// ω = (V + s·max(|V|, [`SLIP_SPEED_FLOOR_MPS`]))/R; (1 + s)·V/R above the floor.
pub fn wheel_speed(slip: f64, radius_m: f64, speed_mps: f64) -> f64 {
    (speed_mps + slip * speed_mps.abs().max(SLIP_SPEED_FLOOR_MPS)) / radius_m
}

/// Below this travel speed |V| (m/s) the low-speed damping of [`TransientSlip`] acts,
/// fading out as ½·(1 + cos(π·|V|/this)) to exactly 0 at |V| = this. 1 m/s, so that at
/// |V| ≥ 1 m/s the transient slip settles on (ω·R − V)/|V| exactly (every rig speed,
/// ≥ 1.1 m/s, is above it).
pub const LOW_SPEED_DAMPING_WINDOW_MPS: f64 = 1.0;

/// Default relaxation length of the transient slip (m): 0.15 m. Pacejka's longitudinal
/// relaxation length σκ = C_Fκ/C_x (slip stiffness over longitudinal carcass stiffness)
/// is of the order of the contact half-length to the contact length for a truck tyre,
/// 0.1–0.3 m; 0.15 m also keeps the contact spring on a wheel body (stiffness
/// C_Fκ·R²/σκ) soft enough for a master's explicit coupling at 10 ms steps.
pub const DEFAULT_SLIP_RELAXATION_LENGTH_M: f64 = 0.15;

/// Default rolling radius (m): 0.49 m, the 10R22.5 tyre of `examples/shunting.py`.
pub const DEFAULT_ROLLING_RADIUS_M: f64 = 0.49;

/// Default low-speed damping of the transient slip (s/m): 0.5 s/m, i.e. at standstill
/// a slip velocity of 0.1 m/s adds 0.05 of slip. At a slip stiffness C_Fκ this is a
/// viscous coupling of 0.5·C_Fκ (N·s/m) in the contact, the order of critical damping
/// of a vehicle standing on its tyres (MF-Tyre's low-speed damping plays the same role).
pub const DEFAULT_LOW_SPEED_DAMPING_SPM: f64 = 0.5;

/// Transient (relaxed) longitudinal slip from wheel kinematics, after Pacejka's
/// transient-slip model, well defined through V = 0 and ω = 0.
///
/// State: the longitudinal contact deformation u (m), with
/// `du/dt = (ω·R − V) − |V|·u/σ`, i.e. σ·ds'/dt + |V|·s' = ω·R − V for s' = u/σ.
/// In steady state at |V| > 0, s' = (ω·R − V)/|V| (ISO 8855's slip). At V = 0 the
/// deformation integrates the slip velocity (a standing wheel braked against a pull
/// holds it with a spring force, not with a division by zero) and is bounded by
/// |s'| ≤ max(1, |[`longitudinal_slip`]|) (the contact slides once the slip passes the
/// locked-wheel slip; the curve is flat beyond |s| = 1), so a wheel spinning at rest
/// gets the sliding force and unwinds promptly.
///
/// The slip used by the curve adds a low-speed damping (slip per slip velocity) that
/// fades out by [`LOW_SPEED_DAMPING_WINDOW_MPS`]:
/// `s = u/σ + k(V)·(ω·R − V)`, `k(V) = k0·½·(1 + cos(π·|V|/V_w))` for |V| < V_w, else 0.
///
/// The step [`TransientSlip::advance`] is the exact solution with ω and V held over
/// the step, so it is unconditionally stable: no step size makes it oscillate.
///
/// With σ = 0 there is no state: the slip is [`longitudinal_slip`] (its 0.3 m/s floor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransientSlip {
    /// Rolling radius R (m), > 0: the wheel's circumferential speed is ω·R.
    pub rolling_radius_m: f64,
    /// Relaxation length σ (m), ≥ 0; 0 = no state, the slip is [`longitudinal_slip`].
    pub relaxation_length_m: f64,
    /// Low-speed damping k0 (s/m, slip per m/s of slip velocity), ≥ 0; used with σ > 0.
    pub low_speed_damping_spm: f64,
}

impl Default for TransientSlip {
    fn default() -> Self {
        TransientSlip {
            rolling_radius_m: DEFAULT_ROLLING_RADIUS_M,
            relaxation_length_m: DEFAULT_SLIP_RELAXATION_LENGTH_M,
            low_speed_damping_spm: DEFAULT_LOW_SPEED_DAMPING_SPM,
        }
    }
}

/// `(1 − exp(−x))/x` for x ≥ 0, 1 at x = 0, accurate for small x.
#[inline]
fn phi(x: f64) -> f64 {
    if x < 1e-8 {
        1.0 - 0.5 * x
    } else {
        -(-x).exp_m1() / x
    }
}

impl TransientSlip {
    /// Checks the parameters; the error names the field (`kinematics.rolling_radius_m`,
    /// `kinematics.relaxation_length_m`, `kinematics.low_speed_damping_spm`).
    pub fn validate(&self) -> Result<(), crate::ParamError> {
        use crate::ParamError;
        let r = self.rolling_radius_m;
        if !(r.is_finite() && r > 0.0) {
            return Err(ParamError::new("kinematics.rolling_radius_m", Some(r), "must be a finite number > 0 (m)"));
        }
        let s = self.relaxation_length_m;
        if !(s.is_finite() && s >= 0.0) {
            return Err(ParamError::new("kinematics.relaxation_length_m", Some(s), "must be a finite number >= 0 (m)"));
        }
        let k = self.low_speed_damping_spm;
        if !(k.is_finite() && k >= 0.0) {
            return Err(ParamError::new("kinematics.low_speed_damping_spm", Some(k), "must be a finite number >= 0 (s/m)"));
        }
        Ok(())
    }

    /// The slip velocity ω·R − V (m/s).
    #[inline]
    pub fn slip_velocity(&self, omega_radps: f64, speed_mps: f64) -> f64 {
        omega_radps * self.rolling_radius_m - speed_mps
    }

    /// Bound of |u/σ| (1): max(1, |[`longitudinal_slip`]|).
    #[inline]
    fn slip_bound(&self, omega_radps: f64, speed_mps: f64) -> f64 {
        longitudinal_slip(omega_radps, self.rolling_radius_m, speed_mps).abs().max(1.0)
    }

    /// The deformation u (m) in equilibrium at ω (rad/s) and V (m/s): σ·(ω·R − V)/|V|
    /// within the bound of the type's doc, i.e. σ·[`longitudinal_slip`] bounded; 0 for
    /// σ = 0 or a wheel standing still (ω = 0, V = 0).
    pub fn initial_deformation(&self, omega_radps: f64, speed_mps: f64) -> f64 {
        let sigma = self.relaxation_length_m;
        if sigma <= 0.0 {
            return 0.0;
        }
        let s = longitudinal_slip(omega_radps, self.rolling_radius_m, speed_mps);
        let b = self.slip_bound(omega_radps, speed_mps);
        sigma * s.clamp(-b, b)
    }

    /// Advances the deformation `u_m` (m) over `h_s` (s, < 0 treated as 0) with ω (rad/s)
    /// and V (m/s) held: exactly, `u ← u_ss + (u − u_ss)·exp(−h·|V|/σ)`, u_ss = σ·(ω·R −
    /// V)/|V|, computed as `u + (V_s − |V|·u/σ)·h·(1 − e^(−x))/x` (x = h·|V|/σ) so that it
    /// is exact and finite through V = 0 (u + h·V_s there); then bounded (see the type).
    /// A non-finite `u_m` is reset to [`TransientSlip::initial_deformation`]; σ = 0 keeps 0.
    pub fn advance(&self, u_m: &mut f64, omega_radps: f64, speed_mps: f64, h_s: f64) {
        let sigma = self.relaxation_length_m;
        if sigma <= 0.0 {
            *u_m = 0.0;
            return;
        }
        if !u_m.is_finite() {
            *u_m = self.initial_deformation(omega_radps, speed_mps);
            return;
        }
        let h = h_s.max(0.0);
        let v = speed_mps.abs();
        let vs = self.slip_velocity(omega_radps, speed_mps);
        let x = h * v / sigma;
        let u = *u_m + (vs - v * *u_m / sigma) * h * phi(x);
        let b = sigma * self.slip_bound(omega_radps, speed_mps);
        *u_m = if u > b { b } else if u < -b { -b } else { u };
    }

    /// The low-speed damping factor k(V) (s/m) and its derivative dk/dV (s²/m²).
    #[inline]
    fn damping(&self, speed_mps: f64) -> (f64, f64) {
        let v = speed_mps.abs();
        let w = LOW_SPEED_DAMPING_WINDOW_MPS;
        if v >= w || self.low_speed_damping_spm == 0.0 {
            return (0.0, 0.0);
        }
        let a = std::f64::consts::PI / w;
        let k = 0.5 * self.low_speed_damping_spm * (1.0 + (a * v).cos());
        let dk = -0.5 * self.low_speed_damping_spm * a * (a * v).sin() * speed_mps.signum();
        (k, dk)
    }

    /// The slip the curve sees (1) with deformation `u_m` (m) at ω (rad/s), V (m/s):
    /// u/σ + k(V)·(ω·R − V); with σ = 0, [`longitudinal_slip`].
    pub fn slip(&self, u_m: f64, omega_radps: f64, speed_mps: f64) -> f64 {
        let sigma = self.relaxation_length_m;
        if sigma <= 0.0 {
            return longitudinal_slip(omega_radps, self.rolling_radius_m, speed_mps);
        }
        let (k, _) = self.damping(speed_mps);
        u_m / sigma + k * self.slip_velocity(omega_radps, speed_mps)
    }

    /// ∂[`TransientSlip::slip`]/∂ω (1 per rad/s) and ∂/∂V (1 per m/s) at fixed
    /// deformation (the direct feed-through of the inputs; the deformation is a state).
    pub fn slip_partials(&self, u_m: f64, omega_radps: f64, speed_mps: f64) -> (f64, f64) {
        let _ = u_m;
        let r = self.rolling_radius_m;
        if self.relaxation_length_m <= 0.0 {
            let v = speed_mps.abs();
            if v > SLIP_SPEED_FLOOR_MPS {
                // s = (ωR − V)/|V|: ∂/∂V = −1/|V| − (ωR − V)·sign(V)/V².
                return (r / v, -1.0 / v - (omega_radps * r - speed_mps) * speed_mps.signum() / (v * v));
            }
            return (r / SLIP_SPEED_FLOOR_MPS, -1.0 / SLIP_SPEED_FLOOR_MPS);
        }
        let (k, dk) = self.damping(speed_mps);
        (k * r, dk * self.slip_velocity(omega_radps, speed_mps) - k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_8855_points() {
        assert_eq!(longitudinal_slip(0.0, 0.49, 2.0), -1.0);
        assert_eq!(longitudinal_slip(2.0 / 0.49, 0.49, 2.0), 0.0);
        assert_eq!(longitudinal_slip(4.0 / 0.5, 0.5, 2.0), 1.0);
        // Below the floor: the slip velocity over 0.3 m/s.
        assert!((longitudinal_slip(0.0, 0.5, 0.15) + 0.5).abs() < 1e-15);
        assert_eq!(longitudinal_slip(0.0, 0.5, 0.0), 0.0);
        assert!((wheel_speed(-0.1, 0.5, 2.0) - 3.6).abs() < 1e-12);
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Braking (ω·R < V) is negative slip, driving positive, for either travel direction
        /// taken as |V|; the slip is finite for every finite input.
        #[test]
        fn sign_and_finiteness(omega in -200.0f64..200.0, r in 0.05f64..2.0, v in -60.0f64..60.0) {
            let s = longitudinal_slip(omega, r, v);
            prop_assert!(s.is_finite());
            let slip_velocity = omega * r - v;
            prop_assert_eq!(s.signum() * slip_velocity.signum() >= 0.0, true);
            if slip_velocity == 0.0 {
                prop_assert_eq!(s, 0.0);
            }
        }

        /// A locked wheel (ω = 0) is −1 at forward speeds above the floor, +1 backwards.
        #[test]
        fn locked_wheel(r in 0.05f64..2.0, v in SLIP_SPEED_FLOOR_MPS..60.0) {
            prop_assert_eq!(longitudinal_slip(0.0, r, v), -1.0);
            prop_assert_eq!(longitudinal_slip(0.0, r, -v), 1.0);
            prop_assert!(longitudinal_slip(0.0, r, v * 0.999 * SLIP_SPEED_FLOOR_MPS / 60.0) > -1.0);
        }

        /// Free rolling (ω·R = V) is zero slip, to rounding.
        #[test]
        fn free_rolling(r in 0.05f64..2.0, v in -60.0f64..60.0) {
            let s = longitudinal_slip(v / r, r, v);
            prop_assert!(s.abs() <= 4.0 * f64::EPSILON, "{}", s);
        }

        /// [`wheel_speed`] inverts [`longitudinal_slip`].
        #[test]
        fn inverse(s in -1.5f64..1.5, r in 0.05f64..2.0, v in -60.0f64..60.0) {
            let omega = wheel_speed(s, r, v);
            prop_assert!(omega.is_finite());
            let back = longitudinal_slip(omega, r, v);
            prop_assert!((back - s).abs() <= 1e-12 * (1.0 + s.abs()), "{} vs {}", back, s);
        }
    }
}
