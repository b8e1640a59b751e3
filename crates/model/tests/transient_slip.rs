//! The transient (relaxed) kinematic slip (`kinematics::TransientSlip`): steady-state
//! agreement with `kinematics::longitudinal_slip`, regular behaviour through V = 0 and
//! ω = 0, and a simple wheel + vehicle loop started from rest (no chatter, converging
//! with the step size, a standstill holding force within the friction limit).

use qualityrail_model::kinematics::{longitudinal_slip, TransientSlip};
use qualityrail_model::params::Params;
use qualityrail_model::{Model, Operating};

const LOAD: f64 = 18_800.0;

fn model() -> Model {
    Model::new(Params::default_tyre()).unwrap()
}

fn force(m: &Model, slip: f64, v: f64) -> f64 {
    m.steady(&Operating { slip, load_n: LOAD, speed_mps: v, wetness: 0.0 }).force_n
}

/// Settles u at (ω, V) by many long exact steps.
fn settle(ts: &TransientSlip, omega: f64, v: f64) -> f64 {
    let mut u = 0.0;
    for _ in 0..200 {
        ts.advance(&mut u, omega, v, 1.0);
    }
    u
}

#[test]
fn steady_state_equals_the_kinematic_slip_above_1_mps() {
    let ts = TransientSlip::default();
    let m = model();
    let r = ts.rolling_radius_m;
    let mut worst: f64 = 0.0;
    let mut worst_force: f64 = 0.0;
    for &v in &[1.0, 1.1, 2.0, 5.0, 20.0, -1.0, -3.0] {
        for &s_want in &[-1.0, -0.5, -0.15, -0.02, 0.0, 0.05, 0.15, 0.6, 1.0, 2.5] {
            let omega = (v + s_want * f64::abs(v)) / r;
            let u = settle(&ts, omega, v);
            let s = ts.slip(u, omega, v);
            let kin = longitudinal_slip(omega, r, v);
            worst = worst.max((s - kin).abs());
            let (f_kin, f_slip) = (force(&m, s, v), force(&m, kin, v));
            worst_force = worst_force.max((f_kin - f_slip).abs() / LOAD);
            // Equilibrium is a fixed point: one more step does not move it.
            let mut u2 = u;
            ts.advance(&mut u2, omega, v, 0.01);
            assert!((u2 - u).abs() <= 1e-12, "{u} -> {u2}");
        }
    }
    assert!(worst <= 1e-6, "slip differs from kinematics::longitudinal_slip by {worst}");
    assert!(worst_force <= 1e-6, "force/load differs by {worst_force}");
    eprintln!("steady agreement: |s - s_kin| <= {worst:e}, |dF|/Fz <= {worst_force:e}");
}

#[test]
fn finite_and_continuous_through_standstill_both_signs() {
    let ts = TransientSlip::default();
    let r = ts.rolling_radius_m;
    let h = 1e-3;
    // V and ω sweep linearly from -1 m/s to +1 m/s through zero together (a wheel
    // rolling backwards, stopping, rolling forwards, with 5 % driving slip).
    let mut u = ts.initial_deformation(-1.05 / r, -1.0);
    let mut prev = ts.slip(u, -1.05 / r, -1.0);
    for k in 0..=2000 {
        let v = -1.0 + k as f64 * 1e-3;
        let omega = (v + 0.05 * v.abs()) / r;
        ts.advance(&mut u, omega, v, h);
        let s = ts.slip(u, omega, v);
        assert!(s.is_finite() && s.abs() <= 1.0, "{s} at V = {v}");
        assert!((s - prev).abs() < 0.01, "jump {prev} -> {s} at V = {v}");
        prev = s;
    }
    // Exactly at V = 0 and ω = 0 from any finite state: finite, the deformation holds.
    for u0 in [-0.1, 0.0, 0.1] {
        let mut u = u0;
        ts.advance(&mut u, 0.0, 0.0, 10.0);
        assert_eq!(u, u0);
        assert!(ts.slip(u, 0.0, 0.0).is_finite());
    }
    // The slip's partials exist at V = 0 and are the damping's.
    let (ds_domega, ds_dv) = ts.slip_partials(0.0, 0.0, 0.0);
    assert_eq!(ds_domega, ts.low_speed_damping_spm * r);
    assert_eq!(ds_dv, -ts.low_speed_damping_spm);
}

#[test]
fn wheel_spinning_at_rest_and_locked_wheel_at_rest() {
    let ts = TransientSlip::default();
    let m = model();
    let r = ts.rolling_radius_m;
    let limit = m.points(LOAD, 0.0, 0.0).y1.max(m.points(LOAD, 0.0, 0.0).y2) * LOAD;
    // Spinning at rest, either way: the deformation winds up to its bound and holds there;
    // the force is the sliding force, within the friction limit, with the spin's sign.
    for dir in [1.0, -1.0] {
        let omega = dir * 2.0 / r;
        let mut u = 0.0;
        for _ in 0..10_000 {
            ts.advance(&mut u, omega, 0.0, 1e-3);
        }
        let s = ts.slip(u, omega, 0.0);
        assert!(s.is_finite() && s * dir > 1.0, "{s}");
        let f = force(&m, s, 0.0);
        assert!(f * dir > 0.5 * limit && f.abs() <= limit * (1.0 + 1e-12), "{f} vs limit {limit}");
        assert!(u.abs() <= ts.relaxation_length_m * longitudinal_slip(omega, r, 0.0).abs() + 1e-12);
        // Stopping the spin unwinds it within a fraction of a wheel turn of slip travel.
        let mut steps = 0;
        while ts.slip(u, 0.0, 0.0).abs() > 1e-9 && steps < 100_000 {
            ts.advance(&mut u, -dir * 0.5 / r, 0.0, 1e-3);
            if u * dir < 0.0 {
                break;
            }
            steps += 1;
        }
        assert!(steps < 2_000, "unwinding took {steps} ms");
    }
    // Locked wheel at rest: nothing moves, nothing changes, zero force.
    let mut u = 0.0;
    for _ in 0..1000 {
        ts.advance(&mut u, 0.0, 0.0, 5e-3);
    }
    assert_eq!(ts.slip(u, 0.0, 0.0), 0.0);
    assert_eq!(force(&m, ts.slip(u, 0.0, 0.0), 0.0), 0.0);
}

#[test]
fn validation_names_the_field() {
    let bad = TransientSlip { rolling_radius_m: -0.49, ..TransientSlip::default() };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("kinematics.rolling_radius_m") && e.contains("-0.49"), "{e}");
    let bad = TransientSlip { relaxation_length_m: f64::NAN, ..TransientSlip::default() };
    assert!(bad.validate().unwrap_err().to_string().contains("kinematics.relaxation_length_m"));
    let bad = TransientSlip { low_speed_damping_spm: -1.0, ..TransientSlip::default() };
    assert!(bad.validate().unwrap_err().to_string().contains("kinematics.low_speed_damping_spm"));
    assert!(TransientSlip::default().validate().is_ok());
}

/// One axle (two tyres) of a 10 t vehicle share, J = 40 kg·m², driven from rest by a
/// torque ramp to 3 kN·m at 2 s, then braked with the wheel locked from 6 s: the
/// master's loop of examples/shunting_model.py in its simplest form (the tyre steps
/// first with ω and V held, the wheel and the vehicle then use its force; the wheel
/// linearly implicit in the direct feed-through ∂F/∂ω, the vehicle explicit).
/// Returns (t, V, force) per step.
fn wheel_vehicle(h: f64, t_end: f64) -> Vec<(f64, f64, f64)> {
    let ts = TransientSlip::default();
    let m = model();
    let (r, j, mass) = (ts.rolling_radius_m, 40.0, 5_000.0);
    let (mut v, mut omega, mut u) = (0.0f64, 0.0f64, 0.0f64);
    let n = (t_end / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * h;
        let locked = t >= 6.0;
        ts.advance(&mut u, omega, v, h);
        let s = ts.slip(u, omega, v);
        let op = Operating { slip: s, load_n: LOAD, speed_mps: v, wetness: 0.0 };
        let o = m.steady(&op);
        let f = 2.0 * o.force_n;
        let df_domega = 2.0 * o.slip_stiffness_n.max(0.0) * ts.slip_partials(u, omega, v).0;
        if locked {
            omega = 0.0;
        } else {
            let torque = 3_000.0 * (t / 2.0).min(1.0);
            omega += h * (torque - r * f) / (j + h * r * df_domega);
        }
        v += h * (f - 300.0 * (v / 0.01).tanh()) / mass;
        out.push((t + h, v, f));
    }
    out
}

#[test]
fn wheel_and_vehicle_start_and_stop_without_chatter_and_converge_in_the_step() {
    let mut finals = Vec::new();
    for &h in &[1e-4, 1e-3, 5e-3, 1e-2] {
        let run = wheel_vehicle(h, 12.0);
        // No sign flip of the force while the drive is on (the input never reverses) ...
        let driving: Vec<_> = run.iter().filter(|p| p.0 > 2.0 * h && p.0 < 6.0).collect();
        assert!(driving.iter().all(|p| p.2 > 0.0), "h = {h}: a driving force changed sign");
        // ... nor while braking with the locked wheel until the vehicle stops; then the
        // stored deformation rebounds the vehicle once or twice and the force settles
        // within ~1 s (no limit cycle at standstill).
        let stopped = run.iter().position(|p| p.0 > 6.0 && p.1 <= 0.0).expect("vehicle stops");
        assert!(run[..stopped].iter().filter(|p| p.0 > 6.0 + 0.05).all(|p| p.2 < 0.0), "h = {h}");
        let tail: Vec<f64> = run.iter().filter(|p| p.0 > 11.0).map(|p| p.2).collect();
        let spread = tail.iter().cloned().fold(f64::MIN, f64::max) - tail.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread < 50.0, "h = {h}: force at standstill oscillates by {spread} N");
        let at = |t: f64| run.iter().find(|p| p.0 >= t - 1e-12).unwrap();
        finals.push((h, at(1.0).2, at(4.0).1, at(6.5).2));
    }
    let (_, f_ref, v_ref, fb_ref) = finals[0];
    for &(h, f1, v4, fb) in &finals {
        eprintln!("h = {h:e} s: F(1 s) = {f1:.1} N, V(4 s) = {v4:.5} m/s, F(6.5 s) = {fb:.1} N");
        // Converges, to first order (the master's staggered coupling): the difference
        // from the 0.1 ms run is at most ~65 N of force and ~15 mm/s of speed per ms of step.
        assert!((f1 - f_ref).abs() <= 8e4 * h, "h = {h}: {f1} vs {f_ref}");
        assert!((v4 - v_ref).abs() <= 20.0 * h, "h = {h}: {v4} vs {v_ref}");
        assert!((fb - fb_ref).abs() <= 2e4 * h, "h = {h}: {fb} vs {fb_ref}");
    }
}

#[test]
fn standstill_holding_force_is_bounded_by_friction() {
    // A locked wheel at rest under a growing pull: the vehicle creeps, the deformation
    // builds the holding force; it never exceeds the friction limit, whatever the pull.
    let ts = TransientSlip::default();
    let m = model();
    let limit = m.points(LOAD, 0.0, 0.0).y1.max(m.points(LOAD, 0.0, 0.0).y2) * LOAD;
    let (mass, h) = (2_000.0, 1e-3);
    let (mut v, mut u, mut fmax) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..20_000 {
        let pull = 2.0 * limit * (k as f64 * h / 10.0); // 0 .. 2 x the limit over 20 s
        ts.advance(&mut u, 0.0, v, h);
        let f = force(&m, ts.slip(u, 0.0, v), v);
        assert!(f.is_finite());
        fmax = fmax.max(f.abs());
        v += h * (pull + f) / mass;
    }
    assert!(fmax <= limit * (1.0 + 1e-12), "{fmax} > {limit}");
    assert!(fmax > 0.95 * limit, "holds up to {fmax} of {limit}");
    eprintln!("standstill holding force max {fmax:.1} N, friction limit {limit:.1} N");
}
