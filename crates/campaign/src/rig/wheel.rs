//! The rig's braked wheel: a rigid wheel spinning about its axle, towed at constant
//! speed, with the tyre force at the contact and the applied (brake or drive) torque.
//!
//! `J·dω/dt = T − R·F`, slip `s = (ω·R − V)/V` (V > 0 towed speed, R rolling radius,
//! F longitudinal tyre force, T applied torque: negative brake, positive drive).
//! The brake cannot turn the wheel backwards (ω ≥ 0: lock, s = −1 holds while the brake
//! torque exceeds R·|F|) and the drive motor limits wheelspin at s = +1 (ω ≤ 2·V/R).

/// Wheel constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wheel {
    /// Rolling radius R (m).
    pub radius_m: f64,
    /// Polar moment of inertia J of tyre, rim, hub and brake (kg·m²).
    pub inertia_kg_m2: f64,
}

impl Default for Wheel {
    /// A 10R22.5 HGV wheel: R = 0.49 m, J = 15 kg·m².
    fn default() -> Self {
        Wheel {
            radius_m: 0.49,
            inertia_kg_m2: 15.0,
        }
    }
}

impl Wheel {
    /// Slip (1) at angular speed `omega` (rad/s) and towed speed `speed_mps` (m/s, > 0):
    /// the model's kinematic slip ([`qualityrail_model::kinematics::longitudinal_slip`]),
    /// (ω·R − V)/V at every rig speed (all above its 0.3 m/s floor).
    pub fn slip(&self, omega: f64, speed_mps: f64) -> f64 {
        qualityrail_model::kinematics::longitudinal_slip(omega, self.radius_m, speed_mps)
    }

    /// Angular speed (rad/s) of slip `slip` (1) at `speed_mps` (m/s).
    pub fn omega(&self, slip: f64, speed_mps: f64) -> f64 {
        (1.0 + slip) * speed_mps / self.radius_m
    }

    /// One linearly implicit Euler step of the spin equation over `h_s` (s): torque
    /// `torque_nm` (N·m), tyre force `force_n` (N) with slip stiffness `stiffness_n`
    /// (∂F/∂s, N; pass 0 where the force is a lagged state). The stiffness enters the
    /// effective inertia `J + h·R²·max(∂F/∂s, 0)/V`, which keeps the step stable on the
    /// steep low-slip branch (time constants down to ~0.3 ms at 4 km/h) while the
    /// unstable branch past a falling peak still runs away as it physically does. The
    /// result is limited to [0, 2·V/R] (lock, motor limit).
    pub fn step(
        &self,
        omega: f64,
        speed_mps: f64,
        torque_nm: f64,
        force_n: f64,
        stiffness_n: f64,
        h_s: f64,
    ) -> f64 {
        let r = self.radius_m;
        let inertia = self.inertia_kg_m2 + h_s * r * r * stiffness_n.max(0.0) / speed_mps;
        let next = omega + h_s * (torque_nm - r * force_n) / inertia;
        next.clamp(0.0, 2.0 * speed_mps / r)
    }
}
