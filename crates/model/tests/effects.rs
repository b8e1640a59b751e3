//! Model-side effects: off = bit-identical to the base model; on = the intended physics.

use qualityrail_model::{DefiningPoints, Model, Operating, Params, TyreState};

fn op(slip: f64, speed: f64, wet: f64) -> Operating {
    Operating { slip, load_n: 25_000.0, speed_mps: speed, wetness: wet }
}

/// Force along a slip sweep with time integration (1 ms steps).
fn sweep(model: &Model, ops: &[Operating]) -> Vec<f64> {
    let mut s = model.initial_state(&ops[0]);
    let mut out = vec![model.output(&s, &ops[0]).force_n];
    for w in ops.windows(2) {
        model.advance(&mut s, &w[0], 1e-3);
        out.push(model.output(&s, &w[1]).force_n);
    }
    out
}

fn ramp(speed: f64, wet: f64) -> Vec<Operating> {
    (0..2000).map(|k| op(-(k as f64 / 1500.0).min(1.0), speed, wet)).collect()
}

#[test]
fn off_is_bit_identical() {
    let base = Model::new(Params::default_tyre()).unwrap();
    let mut p = Params::default_tyre();
    // Shape parameters changed, every switch (amplitude, coefficient, drop, …) at 0.
    p.effects.judder.frequency_hz = 33.0;
    p.effects.thermal.cooling_time_s = 5.0;
    p.effects.sliding_velocity.velocity_mps = 3.0;
    assert!(p.effects.is_off());
    let other = Model::new(p).unwrap();
    for (speed, wet) in [(1.1, 0.0), (4.5, 1.0), (2.3, 0.5)] {
        let ops = ramp(speed, wet);
        let a = sweep(&base, &ops);
        let b = sweep(&other, &ops);
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        for o in &ops {
            assert_eq!(base.steady(o), other.steady(o));
        }
    }
    assert!(!Params::default_tyre().to_toml_string().contains("effects"));
}

fn with(f: impl Fn(&mut Params)) -> Model {
    let mut p = Params::default_tyre();
    f(&mut p);
    let text = p.to_toml_string();
    let back = Params::from_toml_str(&text, "effects").unwrap();
    assert_eq!(back, p, "TOML round trip");
    Model::new(p).unwrap()
}

/// `has_state` is on exactly for the effects with a state (lag, thermal, judder); with
/// the others on, a transient sweep is the steady curve bit for bit.
#[test]
fn only_the_lag_thermal_and_judder_carry_a_state() {
    let stateless: [fn(&mut Params); 3] = [
        |p| p.effects.rolling_resistance.coefficient = 0.008,
        |p| p.effects.sliding_velocity.drop_dry = 0.2,
        |p| p.effects.asymmetry.peak_friction = 0.05,
    ];
    for set in stateless {
        let m = with(set);
        assert!(!m.params().effects.has_state(), "{:?}", m.params().effects.active());
        let ops = ramp(2.3, 0.0);
        let steady: Vec<u64> = ops.iter().map(|o| m.steady(o).force_n.to_bits()).collect();
        assert_eq!(sweep(&m, &ops).iter().map(|f| f.to_bits()).collect::<Vec<_>>(), steady);
    }
    let stateful: [fn(&mut Params); 3] = [
        |p| p.effects.relaxation_lag.length_m = 0.05,
        |p| p.effects.thermal.sensitivity_per_mj = 0.5,
        |p| {
            p.effects.judder.amplitude = 0.02;
            p.effects.judder.frequency_hz = 15.0;
        },
    ];
    for set in stateful {
        assert!(with(set).params().effects.has_state());
    }
    assert!(!Params::default_tyre().effects.has_state());
}

#[test]
fn rolling_resistance_opposes_travel_at_zero_slip() {
    let m = with(|p| p.effects.rolling_resistance.coefficient = 0.008);
    let f = m.steady(&op(0.0, 2.0, 0.0)).force_n;
    assert!((f + 0.008 * 25_000.0).abs() < 1.0, "{f}");
    let base = Model::new(Params::default_tyre()).unwrap();
    let d = m.steady(&op(-0.5, 2.0, 1.0)).force_n - base.steady(&op(-0.5, 2.0, 1.0)).force_n;
    assert!((d + 200.0).abs() < 1.0);
}

#[test]
fn relaxation_lag_delays_the_force() {
    let m = with(|p| p.effects.relaxation_lag.length_m = 0.2);
    let base = Model::new(Params::default_tyre()).unwrap();
    let ops = ramp(4.0, 0.0);
    let (a, b) = (sweep(&base, &ops), sweep(&m, &ops));
    // Early in the ramp the lagged force is smaller in magnitude, later it catches up.
    assert!(b[100].abs() < a[100].abs());
    assert!((b[1999] - a[1999]).abs() < 1e-3 * a[1999].abs());
}

/// The tread damping leads the lagged force while the slip moves, by c·(2·y1/x1)·Fz·(s − s′),
/// and leaves the steady curve and a held slip alone; 0 is the plain slip lag bit for bit.
#[test]
fn tread_damping_leads_the_lag_while_the_slip_moves() {
    let lag = with(|p| p.effects.relaxation_lag.length_m = 0.2);
    let damped = with(|p| {
        p.effects.relaxation_lag.length_m = 0.2;
        p.effects.relaxation_lag.damping = 0.06;
    });
    let zero = with(|p| {
        p.effects.relaxation_lag.length_m = 0.2;
        p.effects.relaxation_lag.damping = 0.0;
    });
    let ops = ramp(2.0, 0.0);
    let (a, b, z) = (sweep(&lag, &ops), sweep(&damped, &ops), sweep(&zero, &ops));
    assert!(a.iter().zip(&z).all(|(x, y)| x.to_bits() == y.to_bits()));
    // Braking: while the slip runs ahead of the lagged slip the damped force is larger in
    // magnitude, by the damping term of the lagged state.
    let mut s = damped.initial_state(&ops[0]);
    for w in ops.windows(2).take(100) {
        damped.advance(&mut s, &w[0], 1e-3);
    }
    let o = &ops[100];
    let pts = damped.points(o.load_n, o.speed_mps, o.wetness);
    let want = 0.06 * 2.0 * pts.y1 / pts.x1 * o.load_n * (o.slip - s.slip_lag);
    assert!(want < -10.0, "the slip leads: {want}");
    assert!((b[100] - a[100] - want).abs() < 1e-6 * want.abs(), "{} vs {want}", b[100] - a[100]);
    // Held at lock for five time constants, the lagged slip has nearly caught up.
    assert!((b[1999] - a[1999]).abs() < 1e-3 * a[1999].abs(), "{} vs {}", b[1999], a[1999]);
    assert_eq!(damped.steady(&op(-0.3, 2.0, 0.0)), lag.steady(&op(-0.3, 2.0, 0.0)));
}

#[test]
fn judder_oscillates_past_the_peak_on_dry_rail_only_by_default() {
    let m = with(|p| {
        p.effects.judder.amplitude = 0.04;
        p.effects.judder.frequency_hz = 18.0;
    });
    let base = Model::new(Params::default_tyre()).unwrap();
    for (wet, expect) in [(0.0, true), (1.0, false)] {
        let ops: Vec<Operating> = (0..1000).map(|_| op(-1.0, 2.0, wet)).collect();
        let d: Vec<f64> = sweep(&m, &ops).iter().zip(sweep(&base, &ops)).map(|(a, b)| a - b).collect();
        let amp = d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert_eq!(amp > 900.0, expect, "wet {wet}: {amp}");
        if expect {
            let crossings = d.windows(2).filter(|w| w[0] < 0.0 && w[1] >= 0.0).count();
            assert!((17..=19).contains(&crossings), "{crossings} cycles in 1 s");
        }
    }
    let below: Vec<Operating> = (0..200).map(|_| op(-0.05, 2.0, 0.0)).collect();
    assert_eq!(sweep(&m, &below), sweep(&base, &below));
}

#[test]
fn thermal_friction_drops_with_sliding_work_and_recovers() {
    let m = with(|p| {
        p.effects.thermal.sensitivity_per_mj = 2.0;
        p.effects.thermal.cooling_time_s = 10.0;
    });
    let lock = op(-1.0, 4.0, 0.0);
    let mut s = m.initial_state(&lock);
    let f0 = m.output(&s, &lock).force_n;
    for _ in 0..2000 {
        m.advance(&mut s, &lock, 1e-3);
    }
    let f1 = m.output(&s, &lock).force_n;
    assert!(f1.abs() < 0.99 * f0.abs(), "{f0} → {f1}");
    let free = op(0.0, 4.0, 0.0);
    let w = s.sliding_work_j;
    for _ in 0..10_000 {
        m.advance(&mut s, &free, 1e-3);
    }
    assert!(s.sliding_work_j < 0.4 * w);
}

#[test]
fn negative_thermal_sensitivity_raises_friction_as_its_mirror() {
    let (k, tau) = (2.0, 10.0);
    let glaze = with(|p| {
        p.effects.thermal.sensitivity_per_mj = k;
        p.effects.thermal.cooling_time_s = tau;
    });
    let clean = with(|p| {
        p.effects.thermal.sensitivity_per_mj = -k;
        p.effects.thermal.cooling_time_s = tau;
    });
    let lock = op(-1.0, 4.0, 0.0);
    let (mut a, mut b) = (glaze.initial_state(&lock), clean.initial_state(&lock));
    let f0 = glaze.output(&a, &lock).force_n;
    for _ in 0..2000 {
        glaze.advance(&mut a, &lock, 1e-3);
        clean.advance(&mut b, &lock, 1e-3);
    }
    let (fa, fb) = (glaze.output(&a, &lock).force_n, clean.output(&b, &lock).force_n);
    assert!(fb.abs() > 1.01 * f0.abs(), "{f0} → {fb}");
    // The same stored work (to the force's own feedback) lowers one as the other raises.
    let (ka, kb) = (glaze.params().effects.thermal.factor(a.sliding_work_j), clean.params().effects.thermal.factor(a.sliding_work_j));
    assert!((ka + kb - 2.0).abs() < 1e-12, "{ka} + {kb}");
    assert!(fa.abs() < f0.abs());
    let mut p = Params::default_tyre();
    p.effects.thermal.sensitivity_per_mj = -101.0;
    assert!(Model::new(p).is_err());
}

#[test]
fn thermal_off_ignores_any_stored_work() {
    let m = Model::new(Params::default_tyre()).unwrap();
    let with_rr = with(|p| p.effects.rolling_resistance.coefficient = 0.01);
    for model in [&m, &with_rr] {
        for slip in [-1.0, -0.1, 0.05] {
            let o = op(slip, 4.0, 0.0);
            let cold = model.initial_state(&o);
            for work in [1e6, f64::INFINITY] {
                let warm = TyreState { sliding_work_j: work, ..cold.clone() };
                let (a, b) = (model.output(&cold, &o), model.output(&warm, &o));
                assert_eq!(a.force_n.to_bits(), b.force_n.to_bits(), "slip {slip}, work {work}");
            }
        }
    }
}

#[test]
fn thermal_scales_the_whole_curve_by_its_factor() {
    // Scaling y1 and y2 by k leaves x0 where it is (it depends on y2/y1), so the curve is
    // k times the unscaled one: the model evaluates the unscaled curve and multiplies its
    // force and slope by k, exactly. The points it reports are the scaled ones.
    for k in [3.0, -3.0] {
        for saturation in [1.0, 0.3] {
            let m = with(|p| {
                p.effects.thermal.sensitivity_per_mj = k;
                p.effects.thermal.cooling_time_s = 20.0;
                p.effects.thermal.saturation = saturation;
            });
            for slip in [-1.5, -1.0, -0.6, -0.17, -0.05, 0.0, 0.02, 0.3, 1.0] {
                for wet in [0.0, 1.0] {
                    let o = op(slip, 4.0, wet);
                    let cold = m.initial_state(&o);
                    let warm = TyreState { sliding_work_j: 40_000.0, ..cold.clone() };
                    let factor = m.params().effects.thermal.factor(warm.sliding_work_j);
                    assert!((factor - 1.0).abs() > 0.05, "the work must change the friction: {factor}");
                    let (a, b) = (m.output(&cold, &o), m.output(&warm, &o));
                    assert_eq!(b.force_n, a.force_n * factor, "force at slip {slip}, k {k}, S {saturation}");
                    assert_eq!(b.slip_stiffness_n, a.slip_stiffness_n * factor, "slope at slip {slip}");
                    assert_eq!((b.y1, b.y2, b.x1), (a.y1 * factor, a.y2 * factor, a.x1));
                    assert!((b.x0 - a.x0).abs() <= 1e-12, "x0 {} vs {}", b.x0, a.x0);
                    // The curve of the scaled points it reports, to rounding.
                    let scaled = DefiningPoints { x1: b.x1, y1: b.y1, y2: b.y2 }.mu_and_slope(slip);
                    let near = |u: f64, v: f64| (u - v).abs() <= 1e-12 * v.abs().max(1.0);
                    assert!(near(b.force_n, scaled.0 * o.load_n), "force {} vs the scaled points' {}", b.force_n, scaled.0 * o.load_n);
                    assert!(near(b.slip_stiffness_n, scaled.1 * o.load_n), "slope {} vs {}", b.slip_stiffness_n, scaled.1 * o.load_n);
                }
            }
        }
    }
}

#[test]
fn sliding_velocity_lowers_friction_with_sliding_speed() {
    let m = with(|p| p.effects.sliding_velocity.drop_wet = 0.2);
    let base = Model::new(Params::default_tyre()).unwrap();
    let ratio = |v: f64| m.steady(&op(-1.0, v, 1.0)).force_n / base.steady(&op(-1.0, v, 1.0)).force_n;
    assert!(ratio(4.0) < ratio(1.0) && ratio(1.0) < 1.0);
    // Unchanged to rounding: with an effect on, the points come through the effects
    // code path, whose tangent slip may differ from the fast path in the last bit.
    let same = |a: qualityrail_model::Outputs, b: qualityrail_model::Outputs, what: &str| {
        for (x, y) in [(a.force_n, b.force_n), (a.mu, b.mu), (a.slip_stiffness_n, b.slip_stiffness_n),
                       (a.x1, b.x1), (a.y1, b.y1), (a.y2, b.y2), (a.x0, b.x0)] {
            assert!((x - y).abs() <= 1e-14 * x.abs().max(y.abs()), "{what}: {a:?} vs {b:?}");
        }
    };
    same(m.steady(&op(-1.0, 4.0, 0.0)), base.steady(&op(-1.0, 4.0, 0.0)), "dry unchanged");
    same(m.steady(&op(-0.05, 4.0, 1.0)), base.steady(&op(-0.05, 4.0, 1.0)), "below the peak unchanged");
}

#[test]
fn asymmetry_changes_the_driving_curve_only() {
    let m = with(|p| {
        p.effects.asymmetry.peak_friction = -0.1;
        p.effects.asymmetry.locked_friction = -0.1;
        p.effects.asymmetry.peak_slip = 0.2;
    });
    let base = Model::new(Params::default_tyre()).unwrap();
    for s in [-1.0, -0.3, -0.1] {
        assert_eq!(m.steady(&op(s, 2.0, 0.0)).force_n, base.steady(&op(s, 2.0, 0.0)).force_n);
    }
    assert!(m.steady(&op(1.0, 2.0, 0.0)).force_n < 0.95 * base.steady(&op(1.0, 2.0, 0.0)).force_n);
}

#[test]
fn state_round_trip() {
    let m = with(|p| p.effects.judder.amplitude = 0.01);
    let mut s = m.initial_state(&op(-1.0, 2.0, 0.0));
    m.advance(&mut s, &op(-1.0, 2.0, 0.0), 0.013);
    let v = s.to_vec();
    assert_eq!(v.len(), qualityrail_model::TyreState::LEN);
    assert_eq!(qualityrail_model::TyreState::from_slice(&v), Some(s));
}

/// The effects' factors and forces when off take a shortcut past their division,
/// exponential or tanh: the result equals the formula's bit for bit (signed zeros and
/// NaN included) over ordinary and extreme inputs.
#[test]
fn off_shortcuts_equal_the_formulas_bit_for_bit() {
    use qualityrail_model::effects::{RollingResistance, SlidingVelocity, Thermal, ROLLING_RESISTANCE_REGULARISATION_MPS};
    let extremes = [0.0, -0.0, 1e-320, -1e-320, 0.3, -0.3, 1.0, -1.0, 2.5, 1e3, -1e3, 1e308, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
    let same = |a: f64, b: f64, what: &str| assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{what}: {a} vs the formula's {b}");
    for k in [0.0, -0.0] {
        let t = Thermal { sensitivity_per_mj: k, cooling_time_s: 30.0, saturation: 1.0 };
        for w in extremes {
            let drop = 1.0 / (1.0 + k.abs() * w.max(0.0) * 1e-6);
            same(t.factor(w), if k >= 0.0 { drop } else { 2.0 - drop }, &format!("thermal k {k} work {w}"));
        }
    }
    for (dry, wet) in [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0)] {
        for velocity in [2.0, 1e-300, -2.0] {
            let sv = SlidingVelocity { drop_dry: dry, drop_wet: wet, velocity_mps: velocity };
            for (slip, x1, speed, wetness) in extremes.iter().flat_map(|&a| extremes.iter().map(move |&b| (a, 0.1, b, 0.4))).chain(extremes.iter().map(|&w| (-0.5, 0.1, 3.0, w))).chain(extremes.iter().map(|&x| (-0.5, x, 3.0, 0.0))) {
                let past = slip.abs().min(1.0) - x1;
                let formula = if past <= 0.0 {
                    1.0
                } else {
                    let w = wetness.clamp(0.0, 1.0);
                    let drop = (1.0 - w) * dry + w * wet;
                    1.0 + drop * (-(past * speed.abs() / velocity)).exp_m1()
                };
                same(sv.factor(slip, x1, speed, wetness), formula, &format!("sliding velocity {velocity} at s {slip} x1 {x1} V {speed} w {wetness}"));
            }
        }
    }
    for (c0, c1) in [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0)] {
        let rr = RollingResistance { coefficient: c0, speed_coefficient_spm: c1 };
        for load in extremes {
            for speed in extremes {
                let formula = if load <= 0.0 { 0.0 } else { -load * (c0 + c1 * speed.abs()) * (speed / ROLLING_RESISTANCE_REGULARISATION_MPS).tanh() };
                same(rr.force_n(load, speed), formula, &format!("rolling resistance at load {load} V {speed}"));
            }
        }
    }
}

/// The thermal saturation S: 1 keeps the law 1/(1 + k·W) (and its mirror) bit for bit; a
/// smaller S keeps the initial slope −k and changes the friction by at most S.
#[test]
fn thermal_saturation_bounds_the_change_and_keeps_the_initial_slope() {
    use qualityrail_model::effects::Thermal;
    for k in [0.8, -0.8, 40.0, -40.0] {
        let full = Thermal { sensitivity_per_mj: k, cooling_time_s: 30.0, saturation: 1.0 };
        for w in [0.0, 1e3, 5e4, 1e6, 1e8] {
            let x = k.abs() * w * 1e-6;
            let law = if k >= 0.0 { 1.0 / (1.0 + x) } else { 2.0 - 1.0 / (1.0 + x) };
            assert_eq!(full.factor(w).to_bits(), law.to_bits(), "k {k} W {w}");
        }
        for sat in [0.05, 0.2, 0.999] {
            let t = Thermal { saturation: sat, ..full.clone() };
            // Initial slope −k per MJ.
            let slope = (t.factor(0.01) - 1.0) / 1e-8;
            assert!((slope + k).abs() < 1e-4 * k.abs(), "k {k} S {sat}: slope {slope}");
            // Saturated: the change tends to S, never beyond, monotone.
            let far = t.factor(1e12);
            assert!((far - (1.0 - k.signum() * sat)).abs() < 1e-4, "k {k} S {sat}: {far}");
            let mut last = 1.0;
            for w in [1e3, 1e4, 1e5, 1e6, 1e7, 1e9] {
                let f = t.factor(w);
                assert!((f - 1.0).abs() <= sat && (f - 1.0).abs() >= (last - 1.0f64).abs(), "k {k} S {sat} W {w}: {f}");
                last = f;
            }
        }
    }
    // Endless work: the limit, not NaN.
    let t = Thermal { sensitivity_per_mj: 2.0, cooling_time_s: 30.0, saturation: 0.3 };
    assert_eq!(t.factor(f64::INFINITY), 0.7);
    let t = Thermal { sensitivity_per_mj: -2.0, ..t };
    assert_eq!(t.factor(f64::INFINITY), 1.3);
    // Out of (0, 1] is an error naming the field.
    let mut p = qualityrail_model::Params::default_tyre();
    p.effects.thermal.saturation = 0.0;
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("effects.thermal.saturation"), "{e}");
}

/// The judder's wet factor k: 0 keeps the dry-only weight bit for bit; k > 0 puts k times
/// the dry amplitude on a wet rail (blended linearly with the wetness); out of [0, 4] is
/// an error naming the field.
#[test]
fn judder_wet_factor_scales_the_wet_rail_amplitude() {
    use qualityrail_model::effects::Judder;
    let dry_only = Judder { amplitude: 0.04, frequency_hz: 18.0, onset_slip: 0.1, wet_factor: 0.0 };
    for (slip, w) in [(-0.5, 0.0), (-0.5, 0.3), (-0.5, 1.0), (-0.16, 0.0), (-0.05, 0.0), (-0.5, 2.0)] {
        let x1 = 0.15;
        let past = (f64::abs(slip).min(1.0) - x1) / 0.1;
        let old = past.clamp(0.0, 1.0) * (1.0 - f64::clamp(w, 0.0, 1.0));
        assert_eq!(dry_only.weight(slip, x1, w).to_bits(), old.to_bits(), "s {slip} w {w}");
    }
    let amplitude_on = |k: f64, wet: f64| {
        let m = with(|p| {
            p.effects.judder.amplitude = 0.04;
            p.effects.judder.frequency_hz = 18.0;
            p.effects.judder.wet_factor = k;
        });
        let base = Model::new(Params::default_tyre()).unwrap();
        let ops: Vec<Operating> = (0..1000).map(|_| op(-1.0, 2.0, wet)).collect();
        sweep(&m, &ops).iter().zip(sweep(&base, &ops)).map(|(a, b)| (a - b).abs()).fold(0.0f64, f64::max)
    };
    let dry = amplitude_on(0.0, 0.0);
    assert!((dry - 0.04 * 25_000.0).abs() < 5.0, "{dry}");
    assert_eq!(amplitude_on(0.0, 1.0), 0.0);
    assert_eq!(amplitude_on(1.5, 0.0).to_bits(), dry.to_bits());
    let wet = amplitude_on(1.5, 1.0);
    assert!((wet / dry - 1.5).abs() < 0.01, "{wet} vs {dry}");
    let half = amplitude_on(1.5, 0.5);
    assert!((half / dry - 1.25).abs() < 0.01, "{half} vs {dry}");
    for bad in [-0.1, 4.5, f64::NAN] {
        let mut p = Params::default_tyre();
        p.effects.judder.wet_factor = bad;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("effects.judder.wet_factor"), "{bad}: {e}");
    }
}
