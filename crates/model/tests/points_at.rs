//! Evaluating with precomputed defining points (`Model::points_at` and the `*_at`
//! evaluations, issue #11) equals the evaluation without them bit for bit: in the base
//! model and with every effect, reusing one `PointsAt` over many slips, states and
//! steps while load, speed and wetness hold (also with the thermal effect, whose
//! friction factor depends on a state), and with stale points (for another load,
//! speed or wetness), which are not used. `Model::output_and_advance`, the step of a
//! simulation that shares the points and the curve between the output and the advance,
//! equals `Model::output` then `Model::advance` bit for bit along a run of changing inputs,
//! and so does `Stepper::output_and_advance`, which keeps the points, the curve and the
//! decay factors it met before, along runs whose inputs and steps repeat or change.
//! `Model::steady_force` is `Model::steady`'s force bit for bit.

use proptest::prelude::*;
use qualityrail_model::{Model, Operating, Outputs, Params, Stepper, TyreState};

/// The base model, a force lag, each effect alone, every effect with a force lag.
fn models() -> Vec<Model> {
    let base = Params::default_tyre();
    let with = |f: &dyn Fn(&mut Params)| {
        let mut p = base.clone();
        f(&mut p);
        Model::new(p).expect("valid test parameters")
    };
    vec![
        with(&|_| {}),
        with(&|p| p.dynamics.relaxation_length_m = 0.4),
        with(&|p| {
            p.effects.rolling_resistance.coefficient = 0.01;
            p.effects.rolling_resistance.speed_coefficient_spm = 0.002;
        }),
        with(&|p| p.effects.relaxation_lag.length_m = 0.3),
        with(&|p| p.effects.judder.amplitude = 0.05),
        with(&|p| p.effects.thermal.sensitivity_per_mj = 50.0),
        with(&|p| p.effects.thermal.sensitivity_per_mj = -20.0),
        with(&|p| p.effects.sliding_velocity.drop_dry = 0.3),
        with(&|p| {
            p.effects.asymmetry.peak_slip = 0.1;
            p.effects.asymmetry.peak_friction = 0.05;
        }),
        with(&|p| {
            p.dynamics.relaxation_length_m = 0.4;
            let e = &mut p.effects;
            e.rolling_resistance.coefficient = 0.01;
            e.relaxation_lag.length_m = 0.3;
            e.judder.amplitude = 0.05;
            e.thermal.sensitivity_per_mj = 2.0;
            e.thermal.cooling_time_s = 20.0;
            e.sliding_velocity.drop_dry = 0.2;
            e.sliding_velocity.drop_wet = 0.3;
            e.asymmetry.peak_slip = 0.1;
        }),
    ]
}

fn bits(o: &Outputs) -> [u64; 7] {
    [o.force_n, o.mu, o.slip_stiffness_n, o.x1, o.y1, o.y2, o.x0].map(f64::to_bits)
}

fn state_bits(s: &TyreState) -> Vec<u64> {
    s.to_vec().into_iter().map(f64::to_bits).collect()
}

fn finite() -> impl Strategy<Value = f64> {
    proptest::num::f64::ANY.prop_filter("finite", |v| v.is_finite())
}

fn slip() -> impl Strategy<Value = f64> {
    prop_oneof![6 => -1.5..1.5f64, 1 => prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, 300.0]), 1 => finite()]
}

fn load() -> impl Strategy<Value = f64> {
    prop_oneof![6 => 0.0..50_000.0f64, 1 => prop::sample::select(vec![0.0, 1e-4, -3.0, 5e6, 5e-324]), 1 => finite()]
}

fn speed() -> impl Strategy<Value = f64> {
    prop_oneof![6 => -8.0..8.0f64, 1 => prop::sample::select(vec![0.0, -0.0, 150.0, -1e12]), 1 => finite()]
}

fn wetness() -> impl Strategy<Value = f64> {
    prop_oneof![3 => 0.0..=1.0f64, 1 => prop::sample::select(vec![0.0, 1.0, -0.5, 2.0])]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    /// One `PointsAt` reused over a run of steps whose slips change but whose load,
    /// speed and wetness hold: steady, output and advance equal the plain ones bit for
    /// bit at every step (the states included: thermal work, lagged slip, judder phase).
    #[test]
    fn reused_points_give_the_plain_evaluation(
        m in 0..models().len(),
        load in load(), speed in speed(), wetness in wetness(),
        slips in prop::collection::vec(slip(), 1..40),
        h in prop::sample::select(vec![1e-3, 0.02, 1e-9, 3.0]),
    ) {
        let model = &models()[m];
        let first = Operating { slip: slips[0], load_n: load, speed_mps: speed, wetness };
        let at = model.points_at(&first);
        prop_assert!(at.matches(&first));
        let mut plain = model.initial_state(&first);
        let mut reused = plain.clone();
        for &s in &slips {
            let op = Operating { slip: s, ..first };
            prop_assert!(at.matches(&op), "the slip is not part of the key");
            prop_assert_eq!(bits(&model.steady_at(&op, &at)), bits(&model.steady(&op)));
            prop_assert_eq!(bits(&model.output_at(&reused, &op, &at)), bits(&model.output(&plain, &op)));
            model.advance(&mut plain, &op, h);
            model.advance_at(&mut reused, &op, h, &at);
            prop_assert_eq!(state_bits(&reused), state_bits(&plain));
            prop_assert_eq!(bits(&model.output_at(&reused, &op, &at)), bits(&model.output(&plain, &op)));
        }
    }

    /// Points for another load, speed or wetness are not used: the evaluations still
    /// equal the plain ones. (Points are valid for the model that made them only; a
    /// caller keeping them drops them with the model.)
    #[test]
    fn stale_points_are_not_used(
        m in 0..models().len(),
        a in (slip(), load(), speed(), wetness()),
        b in (slip(), load(), speed(), wetness()),
        differ in 0..4usize,
        work in prop_oneof![Just(0.0), 0.0..5e7f64],
    ) {
        let model = &models()[m];
        let op = Operating { slip: a.0, load_n: a.1, speed_mps: a.2, wetness: a.3 };
        // Other in the load, the speed, the wetness alone, or in all of them.
        let elsewhere = match differ {
            0 => Operating { slip: b.0, load_n: b.1, ..op },
            1 => Operating { slip: b.0, speed_mps: b.2, ..op },
            2 => Operating { slip: b.0, wetness: b.3, ..op },
            _ => Operating { slip: b.0, load_n: b.1, speed_mps: b.2, wetness: b.3 },
        };
        let at = model.points_at(&elsewhere);
        let mut state = model.initial_state(&op);
        state.sliding_work_j = work;
        prop_assert_eq!(bits(&model.steady_at(&op, &at)), bits(&model.steady(&op)));
        prop_assert_eq!(bits(&model.output_at(&state, &op, &at)), bits(&model.output(&state, &op)));
        let (mut x, mut y) = (state.clone(), state.clone());
        model.advance(&mut x, &op, 1e-3);
        model.advance_at(&mut y, &op, 1e-3, &at);
        prop_assert_eq!(state_bits(&x), state_bits(&y));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    /// Along a run whose inputs all change from step to step, the fused step gives the
    /// outputs and the states of the output-then-advance pair bit for bit, also from a
    /// state whose lagged slip is not finite (which the advance resets first).
    #[test]
    fn output_and_advance_is_output_then_advance(
        m in 0..models().len(),
        steps in prop::collection::vec((slip(), load(), speed(), wetness()), 1..30),
        h in prop::sample::select(vec![1e-3, 0.02, 1e-9, 3.0, 0.0, -1.0]),
        broken_lag in any::<bool>(),
    ) {
        let model = &models()[m];
        let op_of = |(slip, load_n, speed_mps, wetness): (f64, f64, f64, f64)| Operating { slip, load_n, speed_mps, wetness };
        let mut plain = model.initial_state(&op_of(steps[0]));
        if broken_lag {
            plain.slip_lag = f64::NAN;
        }
        let mut fused = plain.clone();
        for &step in &steps {
            let op = op_of(step);
            prop_assert_eq!(model.steady_force(&op).to_bits(), model.steady(&op).force_n.to_bits());
            let expected = model.output(&plain, &op);
            model.advance(&mut plain, &op, h);
            let got = model.output_and_advance(&mut fused, &op, h);
            prop_assert_eq!(bits(&got), bits(&expected));
            prop_assert_eq!(state_bits(&fused), state_bits(&plain));
        }
    }
}

/// Stretches of held load, speed and wetness (each with its slips), as the stepper tests
/// draw them.
type Stretches = Vec<(f64, f64, f64, Vec<f64>)>;

/// The run of `stretches` sample by sample, the steps taken from `steps` in turn: each
/// sample's inputs and the time step after it (s).
fn samples(stretches: &Stretches, steps: &[f64]) -> Vec<(Operating, f64)> {
    let ops = stretches.iter().flat_map(|(load_n, speed_mps, wetness, slips)| {
        slips.iter().map(move |&slip| Operating { slip, load_n: *load_n, speed_mps: *speed_mps, wetness: *wetness })
    });
    ops.enumerate().map(|(k, op)| (op, steps[k % steps.len()])).collect()
}

/// The equilibrium state of `model` at the first stretch's inputs in free rolling, with a
/// non-finite lagged slip if `broken_lag`.
fn first_state(model: &Model, stretches: &Stretches, broken_lag: bool) -> TyreState {
    let (load_n, speed_mps, wetness, _) = stretches[0];
    let mut state = model.initial_state(&Operating { slip: 0.0, load_n, speed_mps, wetness });
    if broken_lag {
        state.slip_lag = f64::NAN;
    }
    state
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    /// A stepper along a run whose load, speed and wetness hold for stretches (held
    /// points and curve reused) and change between them, with a few recurring steps
    /// (decay factors reused, slots shared), gives the outputs and states of the
    /// output-then-advance pair bit for bit, also from a non-finite lagged slip.
    #[test]
    fn a_stepper_is_output_then_advance(
        m in 0..models().len(),
        stretches in prop::collection::vec((load(), speed(), wetness(), prop::collection::vec(slip(), 1..12)), 1..6),
        steps in prop::collection::vec(prop::sample::select(vec![2e-3, 2.000000000000668e-3, 1.9999999999988916e-3, 1e-9, 3.0, 0.0, -1.0]), 1..8),
        broken_lag in any::<bool>(),
    ) {
        let model = &models()[m];
        let mut plain = first_state(model, &stretches, broken_lag);
        let mut stepped = plain.clone();
        let mut stepper = Stepper::new(model);
        for (op, h) in samples(&stretches, &steps) {
            let expected = model.output(&plain, &op);
            model.advance(&mut plain, &op, h);
            let got = stepper.output_and_advance(&mut stepped, &op, h);
            prop_assert_eq!(bits(&got), bits(&expected));
            prop_assert_eq!(state_bits(&stepped), state_bits(&plain));
        }
    }

    /// A stepper's steady force is the model's, bit for bit, along stretches of held and
    /// changing inputs.
    #[test]
    fn a_steppers_steady_force_is_the_models(
        m in 0..models().len(),
        stretches in prop::collection::vec((load(), speed(), wetness(), prop::collection::vec(slip(), 1..12)), 1..6),
    ) {
        let model = &models()[m];
        let mut stepper = Stepper::new(model);
        for (op, _) in samples(&stretches, &[1e-3]) {
            prop_assert_eq!(stepper.steady_force(&op).to_bits(), model.steady_force(&op).to_bits());
        }
    }

    /// The force-only step of a stepper gives the force and peak slip of the full step
    /// and the same states, bit for bit, along stretches of held and changing inputs,
    /// also from a non-finite lagged slip; a second stepper shares nothing with the first.
    #[test]
    fn a_force_step_is_the_full_steps_force(
        m in 0..models().len(),
        stretches in prop::collection::vec((load(), speed(), wetness(), prop::collection::vec(slip(), 1..12)), 1..6),
        steps in prop::collection::vec(prop::sample::select(vec![2e-3, 2.000000000000668e-3, 1e-9, 3.0, 0.0, -1.0]), 1..8),
        broken_lag in any::<bool>(),
    ) {
        let model = &models()[m];
        let mut full_state = first_state(model, &stretches, broken_lag);
        let mut force_state = full_state.clone();
        let mut full = Stepper::new(model);
        let mut force = Stepper::new(model);
        for (op, h) in samples(&stretches, &steps) {
            let expected = full.output_and_advance(&mut full_state, &op, h);
            let got = force.force_and_advance(&mut force_state, &op, h);
            prop_assert_eq!(got.force_n.to_bits(), expected.force_n.to_bits());
            prop_assert_eq!(got.x1.to_bits(), expected.x1.to_bits());
            prop_assert_eq!(state_bits(&force_state), state_bits(&full_state));
        }
    }
}

/// The points do not depend on any state: with the thermal effect strong, a run of
/// braking steps at held load, speed and wetness builds up sliding work (the friction
/// changes), while one `PointsAt` made before the run still gives the plain results.
#[test]
fn thermal_state_changes_the_friction_not_the_points() {
    let mut p = Params::default_tyre();
    p.effects.thermal.sensitivity_per_mj = 80.0;
    p.effects.thermal.cooling_time_s = 100.0;
    let model = Model::new(p).unwrap();
    let op = Operating { slip: -0.6, load_n: 30_000.0, speed_mps: 4.0, wetness: 0.2 };
    let at = model.points_at(&op);
    let mut plain = model.initial_state(&op);
    let mut reused = plain.clone();
    let start = model.output(&plain, &op);
    for _ in 0..20_000 {
        model.advance(&mut plain, &op, 1e-3);
        model.advance_at(&mut reused, &op, 1e-3, &at);
        assert_eq!(state_bits(&reused), state_bits(&plain));
    }
    let end = model.output(&plain, &op);
    assert!(plain.sliding_work_j > 0.0 && end.y1 < 0.98 * start.y1, "the sliding work lowers the friction: {start:?} -> {end:?}");
    assert_eq!(bits(&model.output_at(&reused, &op, &at)), bits(&end));
    assert_eq!(at.points(), model.points(op.load_n, op.speed_mps, op.wetness), "the kept points are the surfaces' points");
}
