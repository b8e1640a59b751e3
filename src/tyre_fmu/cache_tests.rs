//! The outputs `TyreFmu` keeps (issue #11) against an uncached reference: the
//! computation as it was before the cache, where every get evaluates the model at the
//! effective inputs and a step advances the states with `Model::advance`.
//!
//! Two instances get the same randomized call sequence: `a` is the instance under
//! test; `b` is a shadow whose steps run the reference step and whose outputs are
//! only ever computed by the reference. After every call their parameters, inputs,
//! states and kinematic states are equal bit for bit, and every output `a` returns
//! (in random orders and subsets, before and after steps, after clones and restored
//! FMU states) equals the reference's bit for bit.

use proptest::prelude::*;
use qualityrail_model::coefficients::coefficient;

use super::*;
use crate::variables::vr_of;

#[path = "../../crates/model/tests/common/all_effects.rs"]
mod all_effects;
use all_effects::all_effects;

const INPUTS: [Input; 5] = [Input::Slip, Input::Load, Input::Speed, Input::Wetness, Input::WheelSpeed];

/// The output `which` as computed before the cache (the old `output_value`).
fn reference_output(f: &TyreFmu, which: Output) -> f64 {
    let op = f.effective_op();
    let o = if f.initialized { f.model.output(&f.state, &op) } else { f.model.steady(&op) };
    match which {
        Output::SlipUsed => op.slip,
        Output::WheelTorque => -o.force_n * f.kin.slip.rolling_radius_m,
        _ => output_field(&o, which),
    }
}

/// A step as it was before the cache (the old `do_step`).
fn reference_step(f: &mut TyreFmu, h: f64) {
    if f.kin.on {
        let (w, v) = f.kin.bounded(f.op.speed_mps);
        f.kin.slip.advance(&mut f.kin.deformation_m, w, v, h);
    }
    let op = f.effective_op();
    f.model.advance(&mut f.state, &op, h);
}

/// The parameter sets the sequences run with: the default, with a force lag, each
/// effect alone, every effect with a force lag.
fn param_sets() -> Vec<Params> {
    let base = Params::default_tyre();
    let with = |f: &dyn Fn(&mut Params)| {
        let mut p = base.clone();
        f(&mut p);
        p.validate().expect("valid test parameters");
        p
    };
    vec![
        base.clone(),
        with(&|p| p.dynamics.relaxation_length_m = 0.4),
        with(&|p| p.effects.rolling_resistance.coefficient = 0.01),
        with(&|p| p.effects.relaxation_lag.length_m = 0.3),
        with(&|p| p.effects.judder.amplitude = 0.05),
        // Thermal: the friction depends on a state (the sliding work), not the points.
        with(&|p| p.effects.thermal.sensitivity_per_mj = 50.0),
        with(&|p| p.effects.thermal.sensitivity_per_mj = -20.0),
        with(&|p| p.effects.sliding_velocity.drop_dry = 0.3),
        with(&|p| p.effects.asymmetry.peak_friction = 0.1),
        all_effects(),
    ]
}

#[derive(Debug, Clone)]
enum Action {
    /// Set input `INPUTS[i]`.
    Set(usize, f64),
    /// Set a coefficient (skipped once initialised unless it is tunable).
    Coefficient(&'static str, f64),
    /// Set a kinematic parameter (before initialisation only).
    Kinematic(Parameter, f64),
    ExitInit,
    /// A step of this size (s), once initialised.
    Step(f64),
    /// Get these outputs (indices into `Output`), in this order.
    Get(Vec<usize>),
    /// Continue with clones (the layer's copy for an all-or-nothing set, FMU states).
    Clone,
    /// Serialise both instances' states (an FMU state image).
    Snapshot,
    /// Restore the last snapshot (`deserialize_state`).
    Restore,
}

/// Input values: mostly a few held values (so that the kept points are reused), also
/// free ones and the extremes the model bounds.
fn input_value(i: usize) -> BoxedStrategy<f64> {
    let finite = proptest::num::f64::ANY.prop_filter("finite", |v| v.is_finite());
    match INPUTS[i] {
        Input::Slip => prop_oneof![4 => -1.5..1.5f64, 1 => prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, 1e-300, 200.0]), 1 => finite].boxed(),
        Input::Load => prop_oneof![4 => prop::sample::select(vec![25_500.0, 18_000.0, 34_000.0]), 2 => 0.0..50_000.0f64, 1 => prop::sample::select(vec![0.0, 1e-4, -5.0, 2e6, 5e-324]), 1 => finite].boxed(),
        Input::Speed => prop_oneof![4 => prop::sample::select(vec![2.33, 4.0, -1.5]), 2 => -8.0..8.0f64, 1 => prop::sample::select(vec![0.0, -0.0, 150.0, -1e9]), 1 => finite].boxed(),
        Input::Wetness => prop_oneof![4 => prop::sample::select(vec![0.0, 0.3, 1.0]), 2 => 0.0..=1.0f64].boxed(),
        Input::WheelSpeed => prop_oneof![3 => -20.0..20.0f64, 1 => prop::sample::select(vec![0.0, 4.9, 1e6]), 1 => finite].boxed(),
    }
}

fn action() -> impl Strategy<Value = Action> {
    let set = (0..INPUTS.len()).prop_flat_map(|i| input_value(i).prop_map(move |v| Action::Set(i, v)));
    let coefficient = prop_oneof![
        (0.7..1.3f64).prop_map(|v| Action::Coefficient("scaling.peak_friction", v)),
        (0.7..1.3f64).prop_map(|v| Action::Coefficient("scaling.locked_friction", v)),
        (0.7..1.3f64).prop_map(|v| Action::Coefficient("scaling.peak_slip", v)),
        prop::sample::select(vec![0.0, 0.4]).prop_map(|v| Action::Coefficient("dynamics.relaxation_length_m", v)),
        prop::sample::select(vec![0.0, 30.0]).prop_map(|v| Action::Coefficient("effects.thermal.sensitivity_per_mj", v)),
        prop::sample::select(vec![0.0, 0.3]).prop_map(|v| Action::Coefficient("effects.relaxation_lag.length_m", v)),
    ];
    let kinematic = prop_oneof![
        prop::sample::select(vec![0.0, 1.0]).prop_map(|v| Action::Kinematic(Parameter::SlipSource, v)),
        prop::sample::select(vec![0.48, 0.5]).prop_map(|v| Action::Kinematic(Parameter::RollingRadius, v)),
        prop::sample::select(vec![0.0, 0.3]).prop_map(|v| Action::Kinematic(Parameter::SlipRelaxationLength, v)),
    ];
    let get = prop::collection::vec(0..N_OUTPUTS, 0..12).prop_map(Action::Get);
    prop_oneof![
        8 => set,
        2 => coefficient,
        2 => kinematic,
        2 => Just(Action::ExitInit),
        8 => prop::sample::select(vec![1e-3, 1e-3, 0.05, 1e-9, 2.0]).prop_map(Action::Step),
        6 => get,
        1 => Just(Action::Clone),
        1 => Just(Action::Snapshot),
        1 => Just(Action::Restore),
    ]
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// `a` and `b` hold the same parameters, inputs and states, bit for bit.
fn assert_same(a: &TyreFmu, b: &TyreFmu, context: &str) {
    assert_eq!(a.params, b.params, "{context}: parameters");
    assert_eq!(a.model, b.model, "{context}: model");
    assert_eq!(bits(&[a.op.slip, a.op.load_n, a.op.speed_mps, a.op.wetness]), bits(&[b.op.slip, b.op.load_n, b.op.speed_mps, b.op.wetness]), "{context}: inputs");
    assert_eq!(bits(&a.state.to_vec()), bits(&b.state.to_vec()), "{context}: states");
    assert_eq!(a.initialized, b.initialized, "{context}: initialised");
    assert_eq!(a.kin.on, b.kin.on, "{context}: slip source");
    assert_eq!(a.kin.slip, b.kin.slip, "{context}: kinematics");
    assert_eq!(bits(&[a.kin.wheel_speed, a.kin.deformation_m]), bits(&[b.kin.wheel_speed, b.kin.deformation_m]), "{context}: wheel");
}

/// Every output of `a` (read in `order`) equals the reference at `b`, bit for bit.
fn assert_outputs(a: &TyreFmu, b: &TyreFmu, order: &[usize], context: &str) {
    for &i in order {
        let which = OUTPUTS[i];
        let got = a.get_real(vr_of(Role::Output(which)));
        let want = reference_output(b, which);
        assert_eq!(got.to_bits(), want.to_bits(), "{context}: output {which:?} = {got:e}, the reference gives {want:e}");
    }
}

fn run(params: &Params, actions: &[Action]) {
    let mut a = TyreFmu::new(params.clone()).unwrap();
    let mut b = TyreFmu::new(params.clone()).unwrap();
    let mut snapshot: Option<(Vec<u8>, Vec<u8>)> = None;
    let mut t = 0.0;
    let all: Vec<usize> = (0..N_OUTPUTS).collect();
    for (k, action) in actions.iter().enumerate() {
        let context = format!("call {k} ({action:?})");
        match action {
            Action::Set(i, v) => {
                let vr = vr_of(Role::Input(INPUTS[*i]));
                a.set_real(vr, *v).unwrap();
                b.set_real(vr, *v).unwrap();
            }
            Action::Coefficient(name, v) => {
                let c = coefficient(name).expect("a coefficient");
                if a.initialized && !c.tunable {
                    continue;
                }
                let i = COEFFICIENTS.iter().position(|x| x.name == c.name).unwrap();
                let vr = vr_of(Role::Coefficient(i.try_into().unwrap()));
                assert_eq!(a.set_real(vr, *v).is_ok(), b.set_real(vr, *v).is_ok(), "{context}");
            }
            Action::Kinematic(p, v) => {
                if a.initialized {
                    continue;
                }
                let vr = vr_of(Role::Parameter(*p));
                assert_eq!(a.set_real(vr, *v).is_ok(), b.set_real(vr, *v).is_ok(), "{context}");
            }
            Action::ExitInit => {
                if a.initialized {
                    continue;
                }
                assert_eq!(a.exit_initialization_mode(0.0).is_ok(), b.exit_initialization_mode(0.0).is_ok(), "{context}");
            }
            Action::Step(h) => {
                if !a.initialized {
                    continue;
                }
                a.do_step(t, *h).unwrap();
                reference_step(&mut b, *h);
                t += h;
            }
            Action::Get(order) => assert_outputs(&a, &b, order, &context),
            Action::Clone => {
                a = a.clone();
                b = b.clone();
            }
            Action::Snapshot => snapshot = Some((a.serialize_state(), b.serialize_state())),
            Action::Restore => {
                if let Some((sa, sb)) = &snapshot {
                    a.deserialize_state(sa).unwrap();
                    b.deserialize_state(sb).unwrap();
                }
            }
        }
        assert_same(&a, &b, &context);
    }
    assert_outputs(&a, &b, &all, "at the end");
    assert_eq!(a.serialize_state(), b.serialize_state(), "the state images");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Randomized call sequences: the kept outputs and the shortened step give what the
    /// uncached computation gives, bit for bit.
    #[test]
    fn kept_outputs_equal_the_uncached_reference(
        set in 0..param_sets().len(),
        actions in prop::collection::vec(action(), 1..80),
    ) {
        run(&param_sets()[set], &actions);
    }
}

/// A long co-simulation per parameter set, in slip and kinematic mode: set 4 inputs
/// (load, speed and wetness held for several steps at a time), step, get 6; the
/// outputs and states stay equal to the reference's over every step.
#[test]
fn long_runs_equal_the_uncached_reference() {
    for (n, params) in param_sets().iter().enumerate() {
        for kinematic in [false, true] {
            let mut actions = Vec::new();
            if kinematic {
                actions.push(Action::Kinematic(Parameter::SlipSource, 1.0));
                actions.push(Action::Kinematic(Parameter::SlipRelaxationLength, 0.3));
            }
            actions.push(Action::ExitInit);
            let mut x: u64 = 0x2545_f491_4f6c_dd1d ^ n as u64;
            let mut next = || {
                x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                (x >> 11) as f64 / (1u64 << 53) as f64
            };
            let (mut load, mut speed, mut wetness) = (25_500.0, 2.33, 0.0);
            for k in 0..3000 {
                if k % 50 == 0 {
                    (load, speed, wetness) = (15_000.0 + 20_000.0 * next(), 6.0 * next() - 1.0, next());
                }
                let slip = -1.1 + 2.2 * ((k % 700) as f64 / 699.0);
                actions.push(Action::Set(0, slip));
                actions.push(Action::Set(1, load));
                actions.push(Action::Set(2, speed));
                actions.push(Action::Set(3, wetness));
                actions.push(Action::Set(4, (1.0 + slip) * speed / 0.5));
                actions.push(Action::Step(1e-3));
                actions.push(Action::Get(vec![0, 1, 2, 3, 4, 5]));
            }
            run(params, &actions);
        }
    }
}

/// Outputs read before and right after the end of initialisation (where a lagged force
/// becomes a state and `mu` is computed from it) equal the reference's.
#[test]
fn outputs_across_initialisation_equal_the_uncached_reference() {
    let all: Vec<usize> = (0..N_OUTPUTS).collect();
    for params in param_sets() {
        for kinematic in [0.0, 1.0] {
            for k in 0..40 {
                let slip = -1.2 + 0.06 * k as f64;
                let mut actions = vec![Action::Kinematic(Parameter::SlipSource, kinematic)];
                actions.extend([(0, slip), (1, 15_000.0 + 517.0 * k as f64), (2, 0.7 + 0.1 * k as f64), (3, 0.025 * k as f64), (4, 3.0 + 0.2 * k as f64)].map(|(i, v)| Action::Set(i, v)));
                actions.extend([Action::Get(all.clone()), Action::ExitInit, Action::Get(all.clone())]);
                run(&params, &actions);
            }
        }
    }
}

/// Reading the outputs in several orders and subsets (also one at a time, repeated, and
/// interleaved with reads of inputs and parameters) gives the same values each time.
#[test]
fn outputs_read_in_any_order_and_subset_are_identical() {
    for params in param_sets() {
        let mut f = TyreFmu::new(params).unwrap();
        let vrs: Vec<u32> = OUTPUTS.iter().map(|&o| vr_of(Role::Output(o))).collect();
        let orders: Vec<Vec<usize>> = vec![
            (0..N_OUTPUTS).collect(),
            (0..N_OUTPUTS).rev().collect(),
            vec![4, 0, 8, 2, 6, 1, 7, 3, 5],
            vec![5],
            vec![0, 0, 0],
            vec![8, 7],
            vec![3, 1, 4, 1, 5],
        ];
        for k in 0..60 {
            match k {
                0 => {}
                10 => f.exit_initialization_mode(0.0).unwrap(),
                _ if k < 10 => f.set_real(vr_of(Role::Input(Input::Slip)), -0.05 * k as f64).unwrap(),
                _ => {
                    if k % 3 == 0 {
                        f.set_real(vr_of(Role::Input(Input::Slip)), -0.03 * k as f64).unwrap();
                    }
                    if k % 7 == 0 {
                        f.set_real(vr_of(Role::Input(Input::Load)), 18_000.0 + 100.0 * k as f64).unwrap();
                    }
                    f.do_step(k as f64 * 1e-3, 1e-3).unwrap();
                }
            }
            // The first read of this point fills what is kept; compare every later
            // read with it, each from a fresh clone too (nothing kept yet there).
            let first: Vec<u64> = vrs.iter().map(|&vr| f.get_real(vr).to_bits()).collect();
            for order in &orders {
                for (n, &i) in order.iter().enumerate() {
                    if n % 2 == 1 {
                        f.get_real(vr_of(Role::Input(Input::Speed)));
                        f.get_real(vr_of(Role::Parameter(Parameter::RollingRadius)));
                    }
                    assert_eq!(f.get_real(vrs[i]).to_bits(), first[i], "step {k}, order {order:?}, output {:?}", OUTPUTS[i]);
                    let fresh = TyreFmu::from_parts(f.params.clone(), f.model.clone(), f.op, f.state.clone(), f.initialized, f.kin.clone());
                    assert_eq!(fresh.get_real(vrs[i]).to_bits(), first[i], "step {k}, fresh instance, output {:?}", OUTPUTS[i]);
                }
            }
        }
    }
}

/// The order of the kept outputs is `Output as usize`.
#[test]
fn output_indices_follow_the_enum() {
    for (i, o) in OUTPUTS.iter().enumerate() {
        assert_eq!(*o as usize, i);
    }
    assert_eq!(OUTPUTS.len(), N_OUTPUTS);
}
