//! Loads the packed FMU with the fmi crate's importer (rust-fmi), runs a
//! co-simulation and compares every step with the model's plain Rust API.
//!
//! Needs target/fmu/QualityRail.fmu (scripts/test.sh builds it first; the path
//! can be overridden with QUALITYRAIL_FMU).


use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiStatus};
use qualityrail_model::params::Params;
use qualityrail_model::{Model, Operating};

mod common;
use common::fmu_path;

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("variable {name} not in modelDescription.xml"))
        .value_reference
}

#[test]
fn cosimulation_through_the_fmi_crate_matches_the_model_api() {
    let import: Fmi2Import = fmi::import::from_path(fmu_path()).expect("import the FMU");
    let params_file = import.archive_path().join("resources").join(qualityrail_fmu::PARAMS_RESOURCE);
    let params = Params::from_file(&params_file).expect("packed parameter file");
    let model = Model::new(params).expect("valid parameters");

    let inputs: Vec<u32> = ["slip", "load", "speed", "wetness"].iter().map(|n| vr(&import, n)).collect();
    let force = vr(&import, "force");
    let mu = vr(&import, "mu");

    let mut inst = import.instantiate_cs("rust-fmi", false, true).expect("instantiate");
    inst.setup_experiment(None, 0.0, Some(2.0)).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");

    let dt = 0.01;
    let mut max_force: f64 = 0.0;
    for k in 0..200 {
        let t = k as f64 * dt;
        let op = Operating {
            slip: -(k as f64 / 150.0).min(1.2),
            load_n: 18_500.0 + 60.0 * k as f64,
            speed_mps: 1.1 + 0.01 * k as f64,
            wetness: if k < 100 { 0.0 } else { 1.0 },
        };
        inst.set_real(&inputs, &[op.slip, op.load_n, op.speed_mps, op.wetness]).expect("set inputs");
        inst.do_step(t, dt, true).expect("doStep");
        let mut out = [0.0; 2];
        inst.get_real(&[force, mu], &mut out).expect("get outputs");
        let want = model.steady(&op);
        assert_eq!(out[0], want.force_n, "force at step {k}");
        assert_eq!(out[1], want.mu, "mu at step {k}");
        max_force = max_force.max(out[0].abs());
    }
    assert!(max_force > 5_000.0, "the run must reach a substantial force, got {max_force}");
    inst.terminate().expect("terminate");
}

#[test]
fn fmu_state_round_trip_through_the_fmi_crate() {
    let import: Fmi2Import = fmi::import::from_path(fmu_path()).expect("import the FMU");
    let inputs: Vec<u32> = ["slip", "load", "speed", "wetness"].iter().map(|n| vr(&import, n)).collect();
    let force = vr(&import, "force");
    let mut inst = import.instantiate_cs("state", false, false).expect("instantiate");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    inst.set_real(&inputs, &[-0.2, 25_000.0, 2.0, 0.5]).expect("set");
    inst.do_step(0.0, 0.01, true).expect("step");
    let state = inst.get_fmu_state().expect("get state");
    let bytes = inst.serialize_fmu_state(&state).expect("serialise");
    let mut a = [0.0];
    inst.get_real(&[force], &mut a).expect("get");
    inst.set_real(&inputs, &[-0.9, 30_000.0, 4.0, 1.0]).expect("set");
    inst.do_step(0.01, 0.01, true).expect("step");
    let restored = inst.deserialize_fmu_state(&bytes).expect("deserialise");
    inst.set_fmu_state(&restored).ok().expect("set state");
    let mut b = [0.0];
    inst.get_real(&[force], &mut b).expect("get");
    assert_eq!(a[0].to_bits(), b[0].to_bits());
}

/// The kinematic mode (slip_source = 1) through the fmi crate: ω and V pass through zero
/// both ways, and every step equals the model crate's `TransientSlip` + `Model` API;
/// the wheel torque is −force·R.
#[test]
fn kinematic_mode_through_the_fmi_crate_matches_the_model_api() {
    use qualityrail_model::kinematics::TransientSlip;
    let import: Fmi2Import = fmi::import::from_path(fmu_path()).expect("import the FMU");
    let params_file = import.archive_path().join("resources").join(qualityrail_fmu::PARAMS_RESOURCE);
    let model = Model::new(Params::from_file(&params_file).expect("params")).expect("valid");
    let inputs: Vec<u32> = ["wheel_speed", "load", "speed", "wetness"].iter().map(|n| vr(&import, n)).collect();
    let outs: Vec<u32> = ["force", "slip_used", "wheel_torque"].iter().map(|n| vr(&import, n)).collect();
    let radius = 0.5;
    let ts = TransientSlip { rolling_radius_m: radius, relaxation_length_m: 0.2, ..TransientSlip::default() };

    let mut inst = import.instantiate_cs("kinematic", false, true).expect("instantiate");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    let params = [vr(&import, "slip_source"), vr(&import, "rolling_radius"), vr(&import, "slip_relaxation_length")];
    inst.set_real(&params, &[1.0, radius, 0.2]).expect("kinematic parameters");
    inst.set_real(&inputs, &[0.0, 20_000.0, 0.0, 0.0]).expect("standing start");
    inst.exit_initialization_mode().expect("exit init");

    let dt = 0.005;
    let mut u = ts.initial_deformation(0.0, 0.0);
    let (mut fmin, mut fmax) = (0.0f64, 0.0f64);
    for k in 0..800 {
        let t = k as f64 * dt;
        // Speed −1 → +1 m/s and back, the wheel 10 % braked, then locked for a while.
        let v = (t * 1.5).sin() * 1.2;
        let omega = if (2.0..2.5).contains(&t) { 0.0 } else { 0.9 * v / radius };
        inst.set_real(&inputs, &[omega, 20_000.0, v, 0.0]).expect("set");
        inst.do_step(t, dt, true).expect("doStep");
        let mut out = [0.0; 3];
        inst.get_real(&outs, &mut out).expect("get");
        ts.advance(&mut u, omega, v, dt);
        let s = ts.slip(u, omega, v);
        let want = model.steady(&Operating { slip: s, load_n: 20_000.0, speed_mps: v, wetness: 0.0 });
        assert_eq!(out[1], s, "slip_used at step {k}");
        assert_eq!(out[0], want.force_n, "force at step {k}");
        assert_eq!(out[2], -want.force_n * radius, "wheel_torque at step {k}");
        fmin = fmin.min(out[0]);
        fmax = fmax.max(out[0]);
    }
    assert!(fmin < -1_000.0 && fmax > 1_000.0, "both signs of force: {fmin} .. {fmax}");
    inst.terminate().expect("terminate");
}

/// Issue #11: the outputs are computed once per change and read from what the FMU
/// keeps. Through the fmi crate, every output read in several orders and subsets (all
/// at once, reversed, one at a time, repeated, mixed with inputs and parameters, before
/// and after steps, in slip mode and with a force lag restored from an FMU state) is
/// the same value each time, and equal to the model crate's plain evaluation.
#[test]
fn outputs_read_in_any_order_and_subset_are_identical() {
    let import: Fmi2Import = fmi::import::from_path(fmu_path()).expect("import the FMU");
    let params_file = import.archive_path().join("resources").join(qualityrail_fmu::PARAMS_RESOURCE);
    let model = Model::new(Params::from_file(&params_file).expect("params")).expect("valid");
    let names = ["force", "mu", "slip_stiffness", "x1", "y1", "y2", "x0", "slip_used", "wheel_torque"];
    let outs: Vec<u32> = names.iter().map(|n| vr(&import, n)).collect();
    let inputs: Vec<u32> = ["slip", "load", "speed", "wetness"].iter().map(|n| vr(&import, n)).collect();
    let others: Vec<u32> = ["speed", "slip_source", "rolling_radius", "scaling.peak_friction"].iter().map(|n| vr(&import, n)).collect();
    let orders: Vec<Vec<usize>> = vec![
        (0..names.len()).rev().collect(),
        vec![4, 0, 8, 2, 6, 1, 7, 3, 5],
        vec![0],
        vec![5, 5, 5],
        vec![8, 7],
        vec![1, 3, 5, 0, 2, 4],
        vec![6, 0, 6],
    ];
    let mut inst = import.instantiate_cs("orders", false, false).expect("instantiate");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.set_real(&inputs, &[-0.1, 21_000.0, 1.5, 0.2]).expect("set in initialisation mode");
    let read_all = |inst: &mut fmi::fmi2::instance::InstanceCS, what: &str| -> Vec<f64> {
        let mut all = vec![0.0; outs.len()];
        inst.get_real(&outs, &mut all).ok().unwrap_or_else(|| panic!("get all ({what})"));
        for order in &orders {
            let vrs: Vec<u32> = order.iter().map(|&i| outs[i]).collect();
            let mut got = vec![0.0; vrs.len()];
            inst.get_real(&vrs, &mut got).expect("get a subset");
            for (&i, g) in order.iter().zip(&got) {
                assert_eq!(g.to_bits(), all[i].to_bits(), "{what}: {} read in order {order:?}", names[i]);
            }
            // Mixed with reads of inputs and parameters, one value per call.
            for &i in order {
                let mut one = [0.0; 1];
                let mut other = [0.0; 4];
                inst.get_real(&others, &mut other).expect("get inputs and parameters");
                inst.get_real(&[outs[i]], &mut one).expect("get one");
                assert_eq!(one[0].to_bits(), all[i].to_bits(), "{what}: {} read alone", names[i]);
            }
        }
        all
    };
    let first = read_all(&mut inst, "initialisation mode");
    let want = model.steady(&Operating { slip: -0.1, load_n: 21_000.0, speed_mps: 1.5, wetness: 0.2 });
    assert_eq!(first[0].to_bits(), want.force_n.to_bits(), "force before initialisation ends");
    inst.exit_initialization_mode().expect("exit init");
    let dt = 1e-3;
    let mut state = None;
    for k in 0..300 {
        let t = k as f64 * dt;
        // Load, speed and wetness held for 25 steps at a time, the slip moving.
        let block = (k / 25) as f64;
        let op = Operating {
            slip: -1.1 + 2.2 * (k % 97) as f64 / 96.0,
            load_n: 16_000.0 + 1_500.0 * block,
            speed_mps: 0.6 + 0.35 * block,
            wetness: (block / 12.0).min(1.0),
        };
        if k % 4 != 3 {
            inst.set_real(&inputs, &[op.slip, op.load_n, op.speed_mps, op.wetness]).expect("set");
        } else {
            // One input per call, and the outputs read in between (after a set, before
            // the step).
            for (&vr, v) in inputs.iter().zip([op.slip, op.load_n, op.speed_mps, op.wetness]) {
                inst.set_real(&[vr], &[v]).expect("set one");
                read_all(&mut inst, &format!("between the sets of step {k}"));
            }
        }
        if k == 150 {
            state = Some(inst.get_fmu_state().expect("get state"));
        }
        inst.do_step(t, dt, true).expect("doStep");
        let all = read_all(&mut inst, &format!("step {k}"));
        let want = model.steady(&op);
        assert_eq!(all[0].to_bits(), want.force_n.to_bits(), "force at step {k}");
        assert_eq!(all[1].to_bits(), want.mu.to_bits(), "mu at step {k}");
        assert_eq!(all[2].to_bits(), want.slip_stiffness_n.to_bits(), "slip stiffness at step {k}");
        assert_eq!(all[7].to_bits(), op.slip.to_bits(), "slip_used at step {k}");
    }
    // A restored FMU state: the outputs are those of the restored inputs (nothing kept
    // from before the restore).
    let state = state.expect("a state");
    inst.set_fmu_state(&state).ok().expect("set state");
    let restored = read_all(&mut inst, "restored state");
    let block = (150 / 25) as f64;
    let op = Operating {
        slip: -1.1 + 2.2 * (150 % 97) as f64 / 96.0,
        load_n: 16_000.0 + 1_500.0 * block,
        speed_mps: 0.6 + 0.35 * block,
        wetness: (block / 12.0).min(1.0),
    };
    assert_eq!(restored[0].to_bits(), model.steady(&op).force_n.to_bits(), "force after the restore");
    inst.terminate().expect("terminate");
}
