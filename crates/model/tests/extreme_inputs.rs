//! Finite outputs over the whole f64 input range (issue #12): the model evaluates
//! `Operating::bounded` inputs, so huge, tiny and denormal loads, speeds and slips
//! give finite outputs and states, with the default set and with every effect on.

use qualityrail_model::model::{LOAD_CONTACT_MIN_N, LOAD_INPUT_MAX_N, SLIP_INPUT_MAX, SPEED_INPUT_MAX_MPS};
use qualityrail_model::{Model, Operating, Outputs, Params};

#[path = "common/all_effects.rs"]
mod all_effects;
use all_effects::all_effects;

fn finite(o: &Outputs) -> bool {
    [o.force_n, o.mu, o.slip_stiffness_n, o.x1, o.y1, o.y2, o.x0].iter().all(|v| v.is_finite())
}

const EXTREMES: [f64; 16] = [
    0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-300, 1e-3, 0.5, 1.0, 25_000.0,
    1e7, 1e300, 1e308, f64::MAX, -1e308, -f64::MAX,
];

#[test]
fn extreme_inputs_give_finite_outputs_and_states() {
    for (name, params) in [("default", Params::default_tyre()), ("effects", all_effects())] {
        let model = Model::new(params).unwrap();
        for &slip in &EXTREMES {
            for &load in &EXTREMES {
                for &speed in &EXTREMES {
                    for wetness in [0.0, 0.5, 1.0] {
                        let first = Operating { slip: -0.3, load_n: 30_000.0, speed_mps: 3.0, wetness };
                        let op = Operating { slip, load_n: load, speed_mps: speed, wetness };
                        let mut s = model.initial_state(&first);
                        for h in [1e-3, 5e-324, 1e300] {
                            model.advance(&mut s, &op, h);
                            let o = model.output(&s, &op);
                            assert!(finite(&o), "{name}: {op:?} h = {h}: {o:?}");
                            assert!(s.to_vec().iter().all(|v| v.is_finite()), "{name}: {op:?}: {s:?}");
                        }
                        assert!(finite(&model.steady(&op)), "{name}: steady at {op:?}");
                        for d in model.output_partials(&s, &op) {
                            assert!(finite(&d), "{name}: partials at {op:?}: {d:?}");
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn inputs_within_the_bounds_are_unchanged() {
    for op in [
        Operating { slip: -SLIP_INPUT_MAX, load_n: LOAD_INPUT_MAX_N, speed_mps: SPEED_INPUT_MAX_MPS, wetness: 0.3 },
        Operating { slip: 0.2, load_n: LOAD_CONTACT_MIN_N, speed_mps: -SPEED_INPUT_MAX_MPS, wetness: 1.0 },
        Operating { slip: -0.7, load_n: 25_000.0, speed_mps: 2.0, wetness: 0.0 },
    ] {
        assert_eq!(op.bounded(), op);
    }
    let b = Operating { slip: 1e9, load_n: 1e-9, speed_mps: -1e9, wetness: 0.5 }.bounded();
    assert_eq!(b, Operating { slip: SLIP_INPUT_MAX, load_n: 0.0, speed_mps: -SPEED_INPUT_MAX_MPS, wetness: 0.5 });
    assert_eq!(Operating { load_n: 1e12, ..b }.bounded().load_n, LOAD_INPUT_MAX_N);
    assert!(Operating { load_n: f64::NAN, ..b }.bounded().load_n.is_nan(), "NaN stays NaN");
}

#[test]
fn a_lagged_force_over_a_vanishing_load_keeps_mu_finite() {
    let mut p = all_effects();
    p.effects = Default::default();
    for params in [p, all_effects()] {
        let model = Model::new(params).unwrap();
        let heavy = Operating { slip: -0.5, load_n: 30_000.0, speed_mps: 3.0, wetness: 0.0 };
        let mut s = model.initial_state(&heavy);
        for load in [5e-324, 1e-300, 1e-4, 2e-3] {
            let light = Operating { load_n: load, ..heavy };
            let o = model.output(&s, &light);
            assert!(finite(&o), "load {load}: {o:?}");
            model.advance(&mut s, &light, 1e-3);
        }
    }
}
