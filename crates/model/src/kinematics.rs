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

/// The wheel's angular speed (rad/s) at slip `slip` (1), rolling radius `radius_m` (m,
/// > 0) and travel speed `speed_mps` (m/s): the inverse of [`longitudinal_slip`],
/// ω = (V + s·max(|V|, [`SLIP_SPEED_FLOOR_MPS`]))/R; (1 + s)·V/R above the floor.
pub fn wheel_speed(slip: f64, radius_m: f64, speed_mps: f64) -> f64 {
    (speed_mps + slip * speed_mps.abs().max(SLIP_SPEED_FLOOR_MPS)) / radius_m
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
