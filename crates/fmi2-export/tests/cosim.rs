//! The exported `fmi2*` functions of the toy model, called directly as a master
//! would: happy path, every class of error, illegal call sequences, FMU state
//! round trips, reset, and instances on several threads.

mod common;

use std::ffi::CString;
use std::ptr::{null, null_mut};

use common::*;
use fmi2_export::ffi::{self, fmi2Error, fmi2FMUstate, fmi2Fatal, fmi2OK};

fmi2_export::export_fmi2!(common::Toy);

fn api() -> Api {
    toy_api!()
}

fn fmu(name: &str) -> Fmu {
    Fmu::new(api(), name)
}

/// An instance in stepComplete at t = 0 with u1 = 1, u2 = 0.5, k = 3, tau = 0.5.
fn running(name: &str) -> Fmu {
    let f = fmu(name);
    assert_eq!(f.setup(0.0, Some(10.0)), fmi2OK);
    assert_eq!(f.set(&[(K, 3.0), (TAU, 0.5)]), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.set(&[(U1, 1.0), (U2, 0.5)]), fmi2OK);
    assert_eq!(f.exit_init(), fmi2OK);
    f
}

#[test]
fn version_and_platform() {
    assert_eq!(c_str(unsafe { fmi2GetVersion() }), "2.0");
    assert_eq!(c_str(unsafe { fmi2GetTypesPlatform() }), "default");
    assert_eq!(fmi2_export::EXPORTED_FUNCTIONS.len(), 34);
}

#[test]
fn happy_path() {
    let f = running("happy");
    assert_eq!(
        f.get(&[K, TAU, K2, X, Y, STEPS]).unwrap(),
        vec![3.0, 0.5, 6.0, 0.0, 3.0, 0.0]
    );
    let h = 0.01;
    let mut t = 0.0;
    for _ in 0..100 {
        assert_eq!(f.step(t, h), fmi2OK);
        t += h;
    }
    // x(t) = k(u1+u2)(1 - exp(-t/tau)), computed step by step exactly.
    let x = f.get1(X);
    let expected = 4.5 * (1.0 - (-1.0f64 / 0.5).exp());
    assert!((x - expected).abs() < 1e-12, "{x} vs {expected}");
    assert_eq!(f.get1(STEPS), 100.0);
    // Tunable parameter and inputs may change at communication points.
    assert_eq!(f.set(&[(TAU, 2.0), (U1, -1.0)]), fmi2OK);
    assert_eq!(f.get1(Y), -3.0);
    assert_eq!(f.step(t, h), fmi2OK);
    t += h;

    let mut last = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, ffi::fmi2LastSuccessfulTime, &mut last) },
        fmi2OK
    );
    assert_eq!(last, t);
    let mut terminated = 7;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(f.c, ffi::fmi2Terminated, &mut terminated) },
        fmi2OK
    );
    assert_eq!(terminated, ffi::fmi2False);

    assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
    assert_eq!(f.get1(STEPS), 101.0, "values stay readable after terminate");
    assert!(
        logs("happy").iter().all(|(l, _)| *l > log::Level::Error),
        "{:#?}",
        logs("happy")
    );
}

#[test]
fn start_time_and_stop_time() {
    let f = fmu("start-stop");
    f.initialize(5.0, Some(5.05));
    let mut t = 0.0;
    unsafe { fmi2GetRealStatus(f.c, ffi::fmi2LastSuccessfulTime, &mut t) };
    assert_eq!(t, 5.0);
    assert_eq!(f.step(5.0, 0.025), fmi2OK);
    // Ends exactly on the stop time (within rounding).
    assert_eq!(f.step(5.025, 0.025), fmi2OK);
    assert_eq!(f.step(5.05, 0.001), fmi2Error);
    assert_logged("start-stop", "after the stop time 5.05");

    let f = fmu("bad-setup");
    assert_eq!(f.setup(1.0, Some(0.5)), fmi2Error);
    assert_logged(
        "bad-setup",
        "fmi2SetupExperiment: stopTime 0.5 is before startTime 1",
    );
    let f = fmu("nan-setup");
    assert_eq!(f.setup(f64::NAN, None), fmi2Error);
    assert_logged("nan-setup", "startTime NaN");

    // Without a stop time any horizon is fine.
    let f = fmu("no-stop");
    f.initialize(0.0, None);
    assert_eq!(f.step(0.0, 1e6), fmi2OK);
}

#[test]
fn do_step_argument_checks() {
    let f = running("dostep-args");
    for (t, h, needle) in [
        (
            0.0,
            0.0,
            "communicationStepSize must be > 0 and finite but is 0",
        ),
        (0.0, -0.1, "but is -0.1"),
        (0.0, f64::NAN, "but is NaN"),
        (0.0, f64::INFINITY, "but is inf"),
        (0.0, f64::NEG_INFINITY, "but is -inf"),
        (0.0, -0.0, "but is -0"),
        (0.5, 0.1, "currentCommunicationPoint is 0.5"),
        (f64::NAN, 0.1, "currentCommunicationPoint is NaN"),
    ] {
        let f = running("dostep-args");
        assert_eq!(f.step(t, h), fmi2Error, "t={t} h={h}");
        assert_logged("dostep-args", needle);
        assert_logged("dostep-args", "fmi2DoStep: ");
    }
    // The smallest positive step is a step.
    assert_eq!(running("dostep-tiny").step(0.0, 5e-324), fmi2OK);
    // A tiny mismatch in the communication point is tolerated, and the FMU then
    // continues on the master's clock (no drift).
    assert_eq!(f.step(1e-12, 0.1), fmi2OK);
    let mut last = 0.0;
    unsafe { fmi2GetRealStatus(f.c, ffi::fmi2LastSuccessfulTime, &mut last) };
    assert_eq!(last, 1e-12 + 0.1);
    assert_eq!(f.step(0.1 + 1e-11, 0.1), fmi2OK);
    unsafe { fmi2GetRealStatus(f.c, ffi::fmi2LastSuccessfulTime, &mut last) };
    assert_eq!(last, 0.1 + 1e-11 + 0.1);
    assert_eq!(f.step(0.2 + 1e-8, 0.1), fmi2Error, "beyond the tolerance");
}

#[test]
fn instantiate_argument_errors() {
    let cb = callbacks();
    let name = CString::new("inst-err").unwrap();
    let guid = CString::new(TOY_GUID).unwrap();
    let empty = CString::new("").unwrap();
    let inst = |n: *const i8, t: u32, g: *const i8, cb: *const ffi::fmi2CallbackFunctions| unsafe {
        fmi2Instantiate(n, t, g, null(), cb, 0, 0)
    };
    assert!(inst(name.as_ptr(), ffi::fmi2CoSimulation, guid.as_ptr(), null()).is_null());
    let no_logger = ffi::fmi2CallbackFunctions { logger: None, ..cb };
    assert!(inst(
        name.as_ptr(),
        ffi::fmi2CoSimulation,
        guid.as_ptr(),
        &no_logger
    )
    .is_null());

    assert!(inst(null(), ffi::fmi2CoSimulation, guid.as_ptr(), &cb).is_null());
    assert_logged("?", "fmi2Instantiate: missing instance name");
    assert!(inst(empty.as_ptr(), ffi::fmi2CoSimulation, guid.as_ptr(), &cb).is_null());
    let blank = CString::new(" \t\n\x0b\x0c\r ").unwrap();
    assert!(inst(blank.as_ptr(), ffi::fmi2CoSimulation, guid.as_ptr(), &cb).is_null());
    assert_logged(" \t\n\x0b\x0c\r ", "instanceName consists of white space only");

    clear_logs("inst-err");
    assert!(inst(name.as_ptr(), ffi::fmi2CoSimulation, null(), &cb).is_null());
    assert_logged("inst-err", "fmi2Instantiate: missing GUID");
    assert!(inst(name.as_ptr(), ffi::fmi2CoSimulation, empty.as_ptr(), &cb).is_null());
    assert!(inst(name.as_ptr(), ffi::fmi2ModelExchange, guid.as_ptr(), &cb).is_null());
    assert_logged(
        "inst-err",
        "fmi2ModelExchange, but this FMU supports Co-Simulation only",
    );
    assert!(inst(name.as_ptr(), 9, guid.as_ptr(), &cb).is_null());
    assert_logged("inst-err", "invalid fmuType 9");
    let wrong = CString::new("{wrong}").unwrap();
    assert!(inst(name.as_ptr(), ffi::fmi2CoSimulation, wrong.as_ptr(), &cb).is_null());
    assert_logged("inst-err", "fmi2Instantiate: wrong GUID {wrong}");
    for (level, _) in logs("inst-err") {
        assert_eq!(level, log::Level::Error);
    }
}

#[test]
fn instantiate_copies_its_arguments() {
    let cb = callbacks();
    let name = CString::new("copied").unwrap();
    let guid = CString::new(TOY_GUID).unwrap();
    let boxed = Box::new(cb);
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            ffi::fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &*boxed,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    drop(boxed);
    drop(name);
    drop(guid);
    // The logger still works and still reports the instance name.
    let bad = 123u32;
    let mut v = 0.0;
    assert_eq!(unsafe { fmi2GetReal(c, &bad, 1, &mut v) }, fmi2Error);
    assert_logged(
        "copied",
        "fmi2GetReal must not be called in state instantiated",
    );
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn resource_location_is_decoded() {
    let base = std::env::temp_dir().join(format!("fmi2 export test ü€ {}", std::process::id()));
    let res = base.join("res dir");
    std::fs::create_dir_all(&res).unwrap();
    std::fs::write(res.join("start.txt"), "4.25\n").unwrap();
    let plain = res.to_str().unwrap().to_string();
    let encoded = file_uri(&res);
    assert!(
        encoded.contains("%C3%BC") && encoded.contains("%20"),
        "{encoded}"
    );
    let forms = [
        encoded.clone(),
        encoded.replacen("file://", "file:", 1),
        encoded.replacen("file://", "file:///", 1),
        encoded.replacen("file://", "file://localhost", 1),
        format!("file://{plain}"),
        format!("{encoded}/"),
        plain.clone(),
    ];
    for (i, uri) in forms.iter().enumerate() {
        let name = format!("res-{i}");
        let f = Fmu::with_resources(api(), &name, Some(uri));
        f.initialize(0.0, None);
        assert_eq!(f.get1(K), 4.25, "{uri}");
    }
    // Unusable locations are ignored with a warning (visible with logging on); the
    // toy then uses its default.
    let f = Fmu::with_resources(api(), "res-http", Some("http://example.org/x"));
    f.initialize(0.0, None);
    assert_eq!(f.get1(K), 2.0);
    // A model error while reading resources makes instantiate fail.
    std::fs::write(res.join("start.txt"), "not a number").unwrap();
    let cb = callbacks();
    let n = CString::new("res-bad").unwrap();
    let g = CString::new(TOY_GUID).unwrap();
    let r = CString::new(encoded).unwrap();
    let c = unsafe {
        fmi2Instantiate(
            n.as_ptr(),
            ffi::fmi2CoSimulation,
            g.as_ptr(),
            r.as_ptr(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert_logged("res-bad", "start.txt: invalid float literal");
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn null_component_is_an_error_everywhere() {
    let c = null_mut();
    let mut d = 0.0;
    let mut i = 0;
    let mut s: ffi::fmi2String = null();
    let mut st: fmi2FMUstate = null_mut();
    let mut size = 0usize;
    let mut status = 0;
    unsafe {
        fmi2FreeInstance(c);
        assert_eq!(fmi2SetDebugLogging(c, 1, 0, null()), fmi2Error);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
        assert_eq!(fmi2Terminate(c), fmi2Error);
        assert_eq!(fmi2Reset(c), fmi2Error);
        assert_eq!(fmi2GetReal(c, null(), 0, null_mut()), fmi2Error);
        assert_eq!(fmi2GetInteger(c, null(), 0, null_mut()), fmi2Error);
        assert_eq!(fmi2GetBoolean(c, null(), 0, null_mut()), fmi2Error);
        assert_eq!(fmi2GetString(c, null(), 0, null_mut()), fmi2Error);
        assert_eq!(fmi2SetReal(c, null(), 0, null()), fmi2Error);
        assert_eq!(fmi2SetInteger(c, null(), 0, null()), fmi2Error);
        assert_eq!(fmi2SetBoolean(c, null(), 0, null()), fmi2Error);
        assert_eq!(fmi2SetString(c, null(), 0, null()), fmi2Error);
        assert_eq!(fmi2GetFMUstate(c, &mut st), fmi2Error);
        assert_eq!(fmi2SetFMUstate(c, st), fmi2Error);
        assert_eq!(fmi2FreeFMUstate(c, &mut st), fmi2Error);
        assert_eq!(fmi2SerializedFMUstateSize(c, st, &mut size), fmi2Error);
        assert_eq!(fmi2SerializeFMUstate(c, st, null_mut(), 0), fmi2Error);
        assert_eq!(fmi2DeSerializeFMUstate(c, null(), 0, &mut st), fmi2Error);
        assert_eq!(
            fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()),
            fmi2Error
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(c, null(), 0, null(), null()),
            fmi2Error
        );
        assert_eq!(
            fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut()),
            fmi2Error
        );
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), fmi2Error);
        assert_eq!(fmi2CancelStep(c), fmi2Error);
        assert_eq!(fmi2GetStatus(c, 0, &mut status), fmi2Error);
        assert_eq!(fmi2GetRealStatus(c, 2, &mut d), fmi2Error);
        assert_eq!(fmi2GetIntegerStatus(c, 0, &mut i), fmi2Error);
        assert_eq!(fmi2GetBooleanStatus(c, 3, &mut i), fmi2Error);
        assert_eq!(fmi2GetStringStatus(c, 1, &mut s), fmi2Error);
    }
    // A pointer that is not an instance of this FMU is refused too.
    let mut not_an_instance = [0u64; 8];
    let c = not_an_instance.as_mut_ptr().cast();
    assert_eq!(unsafe { fmi2DoStep(c, 0.0, 0.1, 0) }, fmi2Error);
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn null_arrays() {
    let f = running("null-arrays");
    // nvr = 0 with NULL arrays is fine.
    unsafe {
        assert_eq!(fmi2GetReal(f.c, null(), 0, null_mut()), fmi2OK);
        assert_eq!(fmi2SetReal(f.c, null(), 0, null()), fmi2OK);
        assert_eq!(fmi2GetInteger(f.c, null(), 0, null_mut()), fmi2OK);
        assert_eq!(fmi2SetBoolean(f.c, null(), 0, null()), fmi2OK);
        assert_eq!(
            fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()),
            fmi2OK
        );
    }
    type Case = (fn(&Fmu) -> u32, &'static str);
    let cases: Vec<Case> = vec![
        (
            |f| unsafe { fmi2GetReal(f.c, null(), 1, [0.0].as_mut_ptr()) },
            "fmi2GetReal: argument vr must not be NULL",
        ),
        (
            |f| unsafe { fmi2GetReal(f.c, [U1].as_ptr(), 1, null_mut()) },
            "fmi2GetReal: argument value must not be NULL",
        ),
        (
            |f| unsafe { fmi2SetReal(f.c, null(), 1, [1.0].as_ptr()) },
            "fmi2SetReal: argument vr must not be NULL",
        ),
        (
            |f| unsafe { fmi2SetReal(f.c, [U1].as_ptr(), 1, null()) },
            "fmi2SetReal: argument value must not be NULL",
        ),
        (
            |f| unsafe { fmi2SetInteger(f.c, [U1].as_ptr(), 1, null()) },
            "fmi2SetInteger: argument value must not be NULL",
        ),
        (
            |f| unsafe { fmi2SetDebugLogging(f.c, 1, 2, null()) },
            "fmi2SetDebugLogging: argument categories must not be NULL",
        ),
        (
            |f| unsafe { fmi2SetDebugLogging(f.c, 1, 1, [null()].as_ptr()) },
            "fmi2SetDebugLogging: argument categories[0] must not be NULL",
        ),
        (
            |f| unsafe {
                fmi2GetDirectionalDerivative(
                    f.c,
                    [Y].as_ptr(),
                    1,
                    [U1].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    null_mut(),
                )
            },
            "argument dvUnknown must not be NULL",
        ),
        (
            |f| unsafe {
                fmi2GetDirectionalDerivative(
                    f.c,
                    [Y].as_ptr(),
                    1,
                    null(),
                    1,
                    [1.0].as_ptr(),
                    [0.0].as_mut_ptr(),
                )
            },
            "argument vKnown_ref must not be NULL",
        ),
        (
            |f| unsafe { fmi2GetFMUstate(f.c, null_mut()) },
            "fmi2GetFMUstate: argument FMUstate must not be NULL",
        ),
        (
            |f| unsafe { fmi2SetFMUstate(f.c, null_mut()) },
            "fmi2SetFMUstate: argument FMUstate must not be NULL",
        ),
        (
            |f| unsafe { fmi2GetRealStatus(f.c, ffi::fmi2LastSuccessfulTime, null_mut()) },
            "fmi2GetRealStatus: argument value must not be NULL",
        ),
        (
            |f| unsafe { fmi2GetBooleanStatus(f.c, ffi::fmi2Terminated, null_mut()) },
            "fmi2GetBooleanStatus: argument value must not be NULL",
        ),
    ];
    for (i, (call, needle)) in cases.iter().enumerate() {
        let name = format!("null-arrays-{i}");
        let f = Fmu::new(api(), &name);
        f.initialize(0.0, None);
        assert_eq!(call(&f), fmi2Error, "{needle}");
        assert_logged(&name, needle);
        // After an error the instance is in the error state.
        assert_eq!(f.step(0.0, 0.1), fmi2Error);
        assert_logged(&name, "fmi2DoStep must not be called in state error");
    }
}

#[test]
fn unknown_value_references() {
    let f = running("unknown-vr");
    let mut v = [-7.0; 2];
    assert_eq!(
        unsafe { fmi2GetReal(f.c, [X, 123].as_ptr(), 2, v.as_mut_ptr()) },
        fmi2Error
    );
    assert_logged("unknown-vr", "fmi2GetReal: unknown value reference 123");
    // The value references are checked before any value is written.
    assert_eq!(v, [-7.0; 2]);

    let f = running("unknown-vr-set");
    assert_eq!(f.set(&[(U1, 1.0), (4_000_000_000, 1.0)]), fmi2Error);
    assert_logged(
        "unknown-vr-set",
        "fmi2SetReal: unknown value reference 4000000000",
    );

    for (i, call) in [
        (|c| unsafe { fmi2GetInteger(c, [0].as_ptr(), 1, [0].as_mut_ptr()) })
            as fn(ffi::fmi2Component) -> u32,
        |c| unsafe { fmi2SetInteger(c, [0].as_ptr(), 1, [0].as_ptr()) },
        |c| unsafe { fmi2GetBoolean(c, [5].as_ptr(), 1, [0].as_mut_ptr()) },
        |c| unsafe { fmi2SetBoolean(c, [5].as_ptr(), 1, [0].as_ptr()) },
        |c| unsafe { fmi2GetString(c, [1].as_ptr(), 1, [null()].as_mut_ptr()) },
        |c| unsafe { fmi2SetString(c, [1].as_ptr(), 1, [c"s".as_ptr()].as_ptr()) },
    ]
    .iter()
    .enumerate()
    {
        let name = format!("non-real-{i}");
        let f = running(&name);
        assert_eq!(call(f.c), fmi2Error);
        assert_logged(&name, "unknown value reference");
        assert_logged(&name, "this FMU has no");
    }
}

#[test]
fn non_finite_and_out_of_range_values() {
    for (i, (vr, value, needle)) in [
        (
            U1,
            f64::NAN,
            "value NaN for variable u1 is not a finite number",
        ),
        (
            U2,
            f64::INFINITY,
            "value inf for variable u2 is not a finite number",
        ),
        (U2, f64::NEG_INFINITY, "value -inf for variable u2"),
        (
            U1,
            100.5,
            "value 100.5 for variable u1 is outside its bounds [-100, 100]",
        ),
        (
            TAU,
            0.0,
            "value 0 for variable tau is outside its bounds [0.001, 100]",
        ),
        (
            U1,
            42.0,
            "fmi2SetReal: variable u1: 100% wrong: 42 is reserved (%s %d)",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let name = format!("bad-value-{i}");
        let f = running(&name);
        assert_eq!(f.set(&[(vr, value)]), fmi2Error);
        assert_logged(&name, needle);
        assert_logged(&name, "fmi2SetReal: ");
    }
    // Bounds are inclusive.
    let f = running("bounds-inclusive");
    assert_eq!(
        f.set(&[(U1, 100.0), (U1, -100.0), (TAU, 1e-3), (TAU, 100.0)]),
        fmi2OK
    );
}

#[test]
fn settability_per_causality_variability_and_state() {
    let f = fmu("settable");
    // instantiated: inputs and all parameters.
    assert_eq!(f.set(&[(U1, 1.0), (K, 1.5), (TAU, 2.0)]), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.set(&[(U2, 1.0), (K, 2.5), (TAU, 3.0)]), fmi2OK);
    assert_eq!(f.exit_init(), fmi2OK);
    assert_eq!(f.get(&[K, K2]).unwrap(), vec![2.5, 5.0]);
    // stepComplete: inputs and tunable parameters, not fixed ones.
    assert_eq!(f.set(&[(U2, 2.0), (TAU, 4.0)]), fmi2OK);
    assert_eq!(f.set(&[(K, 1.0)]), fmi2Error);
    assert_logged(
        "settable",
        "fmi2SetReal: setting fixed parameter k after initialisation is not allowed",
    );

    for (i, (vr, needle)) in [
        (
            X,
            "variable x (causality output, variability continuous) cannot be set",
        ),
        (Y, "variable y (causality output"),
        (
            K2,
            "variable k2 (causality calculatedParameter, variability fixed) cannot be set",
        ),
        (
            STEPS,
            "variable steps (causality local, variability discrete) cannot be set",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let name = format!("not-settable-{i}");
        let f = fmu(&name);
        assert_eq!(f.set(&[(vr, 1.0)]), fmi2Error);
        assert_logged(&name, needle);
    }
}

#[test]
fn illegal_call_sequences() {
    type Call = fn(&Fmu) -> u32;
    let in_instantiated: &[(Call, &str)] = &[
        (
            |f| f.step(0.0, 0.1),
            "fmi2DoStep must not be called in state instantiated",
        ),
        (
            |f| f.exit_init(),
            "fmi2ExitInitializationMode must not be called in state instantiated",
        ),
        (
            |f| f.get(&[X]).err().unwrap_or(0),
            "fmi2GetReal must not be called in state instantiated",
        ),
        (
            |f| unsafe { fmi2Terminate(f.c) },
            "fmi2Terminate must not be called in state instantiated",
        ),
        (
            |f| unsafe {
                fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut())
            },
            "fmi2GetDirectionalDerivative must not be called in state instantiated",
        ),
        (
            |f| unsafe { fmi2GetRealStatus(f.c, ffi::fmi2LastSuccessfulTime, &mut 0.0) },
            "fmi2GetRealStatus must not be called in state instantiated",
        ),
        (
            |f| unsafe { fmi2CancelStep(f.c) },
            "fmi2CancelStep must not be called in state instantiated",
        ),
    ];
    let in_init: &[(Call, &str)] = &[
        (
            |f| f.setup(0.0, None),
            "fmi2SetupExperiment must not be called in state initializationMode",
        ),
        (
            |f| f.enter_init(),
            "fmi2EnterInitializationMode must not be called in state initializationMode",
        ),
        (
            |f| f.step(0.0, 0.1),
            "fmi2DoStep must not be called in state initializationMode",
        ),
    ];
    let in_step_complete: &[(Call, &str)] = &[
        (
            |f| f.setup(0.0, None),
            "fmi2SetupExperiment must not be called in state stepComplete",
        ),
        (
            |f| f.enter_init(),
            "fmi2EnterInitializationMode must not be called in state stepComplete",
        ),
        (
            |f| f.exit_init(),
            "fmi2ExitInitializationMode must not be called in state stepComplete",
        ),
    ];
    let in_terminated: &[(Call, &str)] = &[
        (
            |f| unsafe { fmi2Terminate(f.c) },
            "fmi2Terminate must not be called in state terminated",
        ),
        (
            |f| f.step(0.0, 0.1),
            "fmi2DoStep must not be called in state terminated",
        ),
        (
            |f| f.set(&[(U1, 1.0)]),
            "fmi2SetReal must not be called in state terminated",
        ),
        (
            |f| unsafe { fmi2GetBooleanStatus(f.c, ffi::fmi2Terminated, &mut 0) },
            "",
        ),
    ];
    type Stage<'a> = (fn(&Fmu), &'a [(Call, &'a str)]);
    let prepare: [Stage; 4] = [
        (|_| {}, in_instantiated),
        (|f| assert_eq!(f.enter_init(), fmi2OK), in_init),
        (|f| f.initialize(0.0, None), in_step_complete),
        (
            |f| {
                f.initialize(0.0, None);
                assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
            },
            in_terminated,
        ),
    ];
    let mut n = 0;
    for (prep, calls) in prepare {
        for (call, needle) in calls {
            n += 1;
            let name = format!("illegal-{n}");
            let f = fmu(&name);
            prep(&f);
            if needle.is_empty() {
                assert_eq!(call(&f), fmi2OK, "call {n}");
                continue;
            }
            assert_eq!(call(&f), fmi2Error, "{needle}");
            assert_logged(&name, needle);
            // The instance is now in the error state: only diagnosis and recovery.
            assert_eq!(f.step(0.0, 0.1), fmi2Error);
            assert_logged(&name, "must not be called in state error");
            assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
            f.initialize(0.0, None);
            assert_eq!(f.step(0.0, 0.1), fmi2OK);
        }
    }
}

#[test]
fn error_state_allows_reading_and_reset() {
    let f = running("error-state");
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert_eq!(f.set(&[(U2, 13.0)]), fmi2OK);
    assert_eq!(f.step(0.1, 0.1), fmi2Error);
    assert_logged(
        "error-state",
        "fmi2DoStep: step from t = 0.1 with h = 0.1 failed: u2 = 13 makes the toy fail",
    );
    // error: values readable for diagnosis, FMU state can be taken, no stepping or setting.
    assert_eq!(f.get1(STEPS), 1.0);
    assert_eq!(f.set(&[(U2, 1.0)]), fmi2Error);
    assert_logged(
        "error-state",
        "fmi2SetReal must not be called in state error",
    );
    assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2Error);
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 0, 0, null()) }, fmi2OK);
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    assert_eq!(f.set(&[(U1, 1.0)]), fmi2OK);
}

#[test]
fn exit_initialization_error() {
    let f = fmu("exit-err");
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.set(&[(K, 7.0)]), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.exit_init(), fmi2Error);
    assert_logged(
        "exit-err",
        "fmi2ExitInitializationMode: k = 7 is not allowed",
    );
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert_logged("exit-err", "fmi2DoStep must not be called in state error");
}

#[test]
fn panic_in_the_model_is_fatal_and_contained() {
    let f = running("panic");
    assert_eq!(f.set(&[(U2, 99.0)]), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Fatal);
    assert_logged(
        "panic",
        "fmi2DoStep: internal error (panic): toy panics on u2 = 99",
    );
    for (status, needle) in [
        (
            f.get(&[X]).unwrap_err(),
            "fmi2GetReal must not be called in state fatal",
        ),
        (
            unsafe { fmi2Reset(f.c) },
            "fmi2Reset must not be called in state fatal",
        ),
        (
            unsafe { fmi2SetFMUstate(f.c, null_mut()) },
            "fmi2SetFMUstate must not be called in state fatal",
        ),
    ] {
        assert_eq!(status, fmi2Error);
        assert_logged("panic", needle);
    }
    // FreeInstance (on drop) still works in fatal.
}

#[test]
fn reset_restores_start_values() {
    let f = running("reset");
    for i in 0..10 {
        assert_eq!(f.step(i as f64 * 0.1, 0.1), fmi2OK);
    }
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    // Back in instantiated: GetReal is illegal, setup is legal, start values are back.
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(
        f.get(&[U1, U2, K, TAU, X, STEPS]).unwrap(),
        vec![0.0, 0.0, 2.0, 1.0, 0.0, 0.0]
    );
    assert_eq!(f.exit_init(), fmi2OK);

    // k2 is calculated at exit of initialisation; before it the toy has NaN, which
    // the layer never returns with fmi2OK.
    let g = fmu("reset-k2");
    assert_eq!(g.setup(0.0, None), fmi2OK);
    assert_eq!(g.enter_init(), fmi2OK);
    assert_eq!(g.get(&[K, K2]), Err(fmi2Error));
    assert_logged("reset-k2", "fmi2GetReal: variable k2 has the non-finite value NaN");

    // A reset instance runs exactly like a fresh one.
    let fresh = running("reset-fresh");
    let f = running("reset-again");
    assert_eq!(f.step(0.0, 0.3), fmi2OK);
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    assert_eq!(f.setup(0.0, Some(10.0)), fmi2OK);
    assert_eq!(f.set(&[(K, 3.0), (TAU, 0.5)]), fmi2OK);
    assert_eq!(f.enter_init(), fmi2OK);
    assert_eq!(f.set(&[(U1, 1.0), (U2, 0.5)]), fmi2OK);
    assert_eq!(f.exit_init(), fmi2OK);
    for i in 0..20 {
        let t = i as f64 * 0.05;
        assert_eq!(f.step(t, 0.05), fmi2OK);
        assert_eq!(fresh.step(t, 0.05), fmi2OK);
    }
    assert_eq!(f.get1(X).to_bits(), fresh.get1(X).to_bits());
}

fn get_state(f: &Fmu) -> fmi2FMUstate {
    let mut s: fmi2FMUstate = null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, fmi2OK);
    assert!(!s.is_null());
    s
}

fn serialize(f: &Fmu, s: fmi2FMUstate) -> Vec<u8> {
    let mut size = 0;
    assert_eq!(
        unsafe { fmi2SerializedFMUstateSize(f.c, s, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, bytes.as_mut_ptr().cast(), size) },
        fmi2OK
    );
    bytes
}

fn outputs(f: &Fmu) -> Vec<u64> {
    f.get(&[X, Y, STEPS, U1, TAU])
        .unwrap()
        .iter()
        .map(|v| v.to_bits())
        .collect()
}

/// Step `f` n times from `t0` with an input that changes each step.
fn run(f: &Fmu, t0: f64, n: usize) -> Vec<Vec<u64>> {
    let mut t = t0;
    (0..n)
        .map(|i| {
            assert_eq!(f.set(&[(U1, (i as f64 * 0.7).sin())]), fmi2OK);
            assert_eq!(f.step(t, 0.01), fmi2OK);
            t += 0.01;
            outputs(f)
        })
        .collect()
}

#[test]
fn fmu_state_get_set_free() {
    let f = running("state");
    run(&f, 0.0, 10);
    let s = get_state(&f);
    let after: Vec<_> = run(&f, 0.1, 10);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    // Time is restored too: the next step must start at 0.1 again.
    assert_eq!(
        run(&f, 0.1, 10),
        after,
        "bit-for-bit repeat after set state"
    );

    // Overwrite an existing state in place.
    let mut s2 = s;
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s2) }, fmi2OK);
    assert_eq!(s2, s, "the existing state is reused");
    let later = run(&f, 0.2, 5);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    assert_eq!(run(&f, 0.2, 5), later);

    // Restoring recovers from the error state.
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2OK);
    assert_eq!(run(&f, 0.2, 5), later);

    let mut freed = s;
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut freed) }, fmi2OK);
    assert!(freed.is_null());
    assert_eq!(
        unsafe { fmi2FreeFMUstate(f.c, &mut freed) },
        fmi2OK,
        "freeing NULL is a no-op"
    );

    // A state taken in instantiated restores instantiated.
    let g = fmu("state-instantiated");
    let mut s = get_state(&g);
    g.initialize(0.0, None);
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, s) }, fmi2OK);
    assert_eq!(g.step(0.0, 0.1), fmi2Error);
    assert_logged(
        "state-instantiated",
        "fmi2DoStep must not be called in state instantiated",
    );
    assert_eq!(unsafe { fmi2FreeFMUstate(g.c, &mut s) }, fmi2OK);

    // Garbage is refused.
    let h = running("state-garbage");
    let mut junk = [0u64; 16];
    assert_eq!(
        unsafe { fmi2SetFMUstate(h.c, junk.as_mut_ptr().cast()) },
        fmi2Error
    );
    assert_logged(
        "state-garbage",
        "fmi2SetFMUstate: argument FMUstate is not an FMU state of this FMU",
    );
}

#[test]
fn fmu_state_serialization_round_trip() {
    let f = running("ser");
    run(&f, 0.0, 25);
    let s = get_state(&f);
    let bytes = serialize(&f, s);
    assert_eq!(&bytes[..8], b"FMI2EXPS");
    assert_eq!(serialize(&f, s), bytes, "deterministic");

    // Deserialize in a second instance (same GUID) and continue both: bit-identical.
    let g = running("ser-2");
    let mut d: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr().cast(), bytes.len(), &mut d) },
        fmi2OK
    );
    assert_eq!(
        serialize(&g, d),
        bytes,
        "re-serialising gives the same bytes"
    );
    assert_eq!(unsafe { fmi2SetFMUstate(g.c, d) }, fmi2OK);
    assert_eq!(outputs(&g), outputs(&f));
    assert_eq!(run(&g, 0.25, 30), run(&f, 0.25, 30));

    // Deserialising into an existing state overwrites it.
    let mut d2 = d;
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr().cast(), bytes.len(), &mut d2) },
        fmi2OK
    );
    assert_eq!(d2, d);

    // Size must match.
    let mut buf = vec![0u8; bytes.len() + 1];
    assert_eq!(
        unsafe { fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr().cast(), buf.len()) },
        fmi2Error
    );
    assert_logged(
        "ser",
        &format!(
            "argument size = {}, but the state has {} bytes",
            bytes.len() + 1,
            bytes.len()
        ),
    );

    let mut s = s;
    unsafe {
        assert_eq!(fmi2FreeFMUstate(g.c, &mut d), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
    }
}

#[test]
fn fmu_state_deserialization_errors() {
    let f = running("deser");
    let s = get_state(&f);
    let good = serialize(&f, s);
    let mut corrupt = good.clone();
    let n = corrupt.len();
    corrupt[n - 20] ^= 0x04;
    let mut wrong_version = good.clone();
    wrong_version[8] = 9;
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (corrupt, "serialized FMU state is corrupted (checksum"),
        (good[..n - 1].to_vec(), "says it has"),
        (good[..10].to_vec(), "too short"),
        (wrong_version, "format version 9"),
        (
            b"not a state at all, definitely not".to_vec(),
            "wrong magic bytes",
        ),
    ];
    for (i, (bytes, needle)) in cases.into_iter().enumerate() {
        let name = format!("deser-{i}");
        let g = running(&name);
        let mut d: fmi2FMUstate = null_mut();
        assert_eq!(
            unsafe { fmi2DeSerializeFMUstate(g.c, bytes.as_ptr().cast(), bytes.len(), &mut d) },
            fmi2Error
        );
        assert!(d.is_null());
        assert_logged(&name, "fmi2DeSerializeFMUstate: ");
        assert_logged(&name, needle);
    }
    // A state serialised by an instance with another GUID is refused (the toy only
    // accepts its own GUID, so the image is rewritten with a resealed checksum).
    let mut other = good.clone();
    let guid_at = 20 + 4 + "Toy".len() + 4;
    other[guid_at + 1] = b'X';
    let body = other.len() - 8;
    let sum = fmi2_export::fmu_state::fnv1a64(&other[..body]);
    other[body..].copy_from_slice(&sum.to_le_bytes());
    let g = running("deser-guid");
    let mut d: fmi2FMUstate = null_mut();
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, other.as_ptr().cast(), other.len(), &mut d) },
        fmi2Error
    );
    assert_logged("deser-guid", "this instance has GUID");
    // NULL arguments.
    let g = running("deser-null");
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, null(), 10, &mut d) },
        fmi2Error
    );
    assert_logged("deser-null", "argument serializedState must not be NULL");
    let g = running("deser-null-out");
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(g.c, good.as_ptr().cast(), good.len(), null_mut()) },
        fmi2Error
    );
    assert_logged("deser-null-out", "argument FMUstate must not be NULL");
    let mut s = s;
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut s) }, fmi2OK);
}

#[test]
fn directional_derivatives() {
    let f = running("dd");
    let mut dv = [f64::NAN; 2];
    let status = unsafe {
        fmi2GetDirectionalDerivative(
            f.c,
            [Y, X].as_ptr(),
            2,
            [U1, U2].as_ptr(),
            2,
            [1.0, 2.0].as_ptr(),
            dv.as_mut_ptr(),
        )
    };
    assert_eq!(status, fmi2OK);
    assert_eq!(dv, [3.0, 0.0]);
    let status = unsafe {
        fmi2GetDirectionalDerivative(
            f.c,
            [Y].as_ptr(),
            1,
            [U1].as_ptr(),
            1,
            [0.5].as_ptr(),
            dv.as_mut_ptr(),
        )
    };
    assert_eq!(status, fmi2OK);
    assert_eq!(dv[0], 1.5);
    // No knowns: zero.
    let status = unsafe {
        fmi2GetDirectionalDerivative(f.c, [Y].as_ptr(), 1, null(), 0, null(), dv.as_mut_ptr())
    };
    assert_eq!(status, fmi2OK);
    assert_eq!(dv[0], 0.0);

    for (i, (unknown, known, seed, needle)) in [
        (
            U1,
            U1,
            1.0,
            "variable u1 (causality input) is not an output",
        ),
        (
            Y,
            K,
            1.0,
            "variable k (causality parameter) is not an input",
        ),
        (Y, 77, 1.0, "unknown value reference 77"),
        (77, U1, 1.0, "unknown value reference 77"),
        (Y, U1, f64::NAN, "dvKnown for u1 is NaN"),
    ]
    .into_iter()
    .enumerate()
    {
        let name = format!("dd-{i}");
        let f = running(&name);
        let mut out = [0.0];
        let status = unsafe {
            fmi2GetDirectionalDerivative(
                f.c,
                [unknown].as_ptr(),
                1,
                [known].as_ptr(),
                1,
                [seed].as_ptr(),
                out.as_mut_ptr(),
            )
        };
        assert_eq!(status, fmi2Error);
        assert_logged(&name, "fmi2GetDirectionalDerivative: ");
        assert_logged(&name, needle);
    }
}

#[test]
fn unsupported_functions() {
    type Call = fn(ffi::fmi2Component) -> u32;
    let cases: &[(Call, &str)] = &[
        (
            |c| unsafe {
                fmi2SetRealInputDerivatives(c, [U1].as_ptr(), 1, [1].as_ptr(), [0.0].as_ptr())
            },
            "fmi2SetRealInputDerivatives: not supported",
        ),
        (
            |c| unsafe {
                fmi2GetRealOutputDerivatives(c, [X].as_ptr(), 1, [1].as_ptr(), [0.0].as_mut_ptr())
            },
            "fmi2GetRealOutputDerivatives: not supported",
        ),
        (
            |c| unsafe { fmi2CancelStep(c) },
            "fmi2CancelStep must not be called in state stepComplete",
        ),
    ];
    for (i, (call, needle)) in cases.iter().enumerate() {
        let name = format!("unsupported-{i}");
        let f = running(&name);
        assert_eq!(call(f.c), fmi2Error);
        assert_logged(&name, needle);
    }
}

#[test]
fn status_kinds_without_an_answer_are_discarded_and_harmless() {
    type Call = fn(ffi::fmi2Component) -> u32;
    let cases: &[(Call, &str)] = &[
        (
            |c| unsafe { fmi2GetStatus(c, ffi::fmi2DoStepStatus, &mut 0) },
            "fmi2GetStatus: fmi2DoStepStatus is not supported",
        ),
        (
            |c| unsafe { fmi2GetStatus(c, ffi::fmi2LastSuccessfulTime, &mut 0) },
            "fmi2GetStatus: fmi2LastSuccessfulTime is not supported",
        ),
        (
            |c| unsafe { fmi2GetRealStatus(c, ffi::fmi2DoStepStatus, &mut 0.0) },
            "fmi2GetRealStatus: fmi2DoStepStatus is not supported",
        ),
        (
            |c| unsafe { fmi2GetIntegerStatus(c, ffi::fmi2PendingStatus, &mut 0) },
            "fmi2GetIntegerStatus: fmi2PendingStatus is not supported",
        ),
        (
            |c| unsafe { fmi2GetBooleanStatus(c, 42, &mut 0) },
            "invalid status kind 42 is not supported",
        ),
        (
            |c| unsafe { fmi2GetStringStatus(c, ffi::fmi2PendingStatus, &mut null()) },
            "fmi2GetStringStatus: fmi2PendingStatus is not supported",
        ),
    ];
    for (i, (call, needle)) in cases.iter().enumerate() {
        let name = format!("discard-{i}");
        let f = running(&name);
        // Discard messages are passed on when logStatusDiscard is on (errors always).
        assert_eq!(unsafe { fmi2SetDebugLogging(f.c, ffi::fmi2True, 0, null()) }, fmi2OK);
        assert_eq!(call(f.c), ffi::fmi2Discard, "{needle}");
        assert_logged(&name, needle);
        // The instance is unharmed: it steps on.
        assert_eq!(f.step(0.0, 0.1), fmi2OK, "{needle}");
    }
    // A NULL value pointer is still an error.
    let f = running("discard-null");
    assert_eq!(
        unsafe { fmi2GetStatus(f.c, ffi::fmi2DoStepStatus, null_mut()) },
        fmi2Error
    );
    assert_logged("discard-null", "fmi2GetStatus: argument value must not be NULL");
}

#[test]
fn set_real_is_all_or_nothing() {
    // An unknown reference after a valid one: nothing is written.
    let f = running("atomic-unknown");
    assert_eq!(f.set(&[(U1, 3.0), (4242, 1.0)]), fmi2Error);
    assert_logged("atomic-unknown", "fmi2SetReal: unknown value reference 4242");
    assert_eq!(f.get1(U1), 1.0, "u1 keeps its value (the error state allows reading)");
    // A value the model refuses after a valid one: the valid one is undone.
    let g = fmu("atomic-model");
    assert_eq!(g.setup(0.0, None), fmi2OK);
    assert_eq!(g.enter_init(), fmi2OK);
    assert_eq!(g.set(&[(U2, 5.0), (U1, 42.0)]), fmi2Error);
    assert_logged("atomic-model", "no value of this call was set");
    assert_eq!(g.get(&[U1, U2]), Ok(vec![0.0, 0.0]));
    // Out-of-range second value: the first is not written either.
    let h = running("atomic-range");
    let before = h.get(&[U1, TAU]).unwrap();
    assert_eq!(h.set(&[(TAU, 2.0), (U1, f64::NAN)]), fmi2Error);
    assert_eq!(h.get(&[U1, TAU]).unwrap(), before);
}

#[test]
fn free_instance_frees_the_states_the_master_did_not() {
    // Run under valgrind / ASan by the adversarial suite; here: no crash, and the
    // states are usable until the instance is freed.
    let f = running("owned-states");
    let mut states = Vec::new();
    for _ in 0..5 {
        states.push(get_state(&f));
    }
    let mut one = states[0];
    assert_eq!(unsafe { fmi2FreeFMUstate(f.c, &mut one) }, fmi2OK);
    // A freed state is refused without being read.
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, states[0]) }, fmi2Error);
    assert_logged("owned-states", "is not an FMU state of this FMU instance (or was freed)");
    // NULL is ignored (FMI 2.0 §2.1.8).
    let g = running("free-null");
    assert_eq!(unsafe { fmi2FreeFMUstate(g.c, null_mut()) }, fmi2OK);
    assert_eq!(g.step(0.0, 0.1), fmi2OK);
    // A state of another instance is not this instance's.
    let s = get_state(&g);
    assert_eq!(unsafe { fmi2SetFMUstate(f.c, s) }, fmi2Error);
    // `f` and `g` are freed (with their four and one remaining states) on drop.
}

#[test]
fn debug_logging_categories() {
    let f = running("logging");
    assert!(
        !logged("logging", "fmi2DoStep: t = 0"),
        "events are off by default"
    );
    let events = CString::new("logEvents").unwrap();
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, 1, 1, [events.as_ptr()].as_ptr()) },
        fmi2OK
    );
    assert_eq!(f.step(0.0, 0.25), fmi2OK);
    assert_logged("logging", "fmi2DoStep: t = 0, h = 0.25");
    assert!(logs("logging")
        .iter()
        .any(|(l, m)| *l == log::Level::Info && m.contains("fmi2DoStep -> fmi2OK")));
    // Off again for all categories.
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 0, 0, null()) }, fmi2OK);
    clear_logs("logging");
    assert_eq!(f.step(0.25, 0.25), fmi2OK);
    assert!(logs("logging").is_empty(), "{:#?}", logs("logging"));
    // All on.
    assert_eq!(unsafe { fmi2SetDebugLogging(f.c, 1, 0, null()) }, fmi2OK);
    assert_eq!(f.step(0.5, 0.25), fmi2OK);
    assert_logged("logging", "fmi2DoStep: t = 0.5");
    // Unknown category.
    let bogus = CString::new("logBogus").unwrap();
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, 1, 2, [events.as_ptr(), bogus.as_ptr()].as_ptr()) },
        fmi2Error
    );
    assert_logged(
        "logging",
        "fmi2SetDebugLogging: unknown log category \"logBogus\"",
    );

    // loggingOn at instantiation switches everything on, including the model's own
    // messages during instantiation and warnings about the resource location.
    let cb = callbacks();
    let n = CString::new("logging-on").unwrap();
    let g = CString::new(TOY_GUID).unwrap();
    let r = CString::new("ftp://nowhere/x").unwrap();
    clear_logs("logging-on");
    let c = unsafe {
        fmi2Instantiate(
            n.as_ptr(),
            ffi::fmi2CoSimulation,
            g.as_ptr(),
            r.as_ptr(),
            &cb,
            0,
            1,
        )
    };
    assert!(!c.is_null());
    assert!(logs("logging-on")
        .iter()
        .any(|(l, m)| *l == log::Level::Warn && m.contains("unsupported scheme \"ftp\"")));
    assert_logged(
        "logging-on",
        "fmi2Instantiate: model Toy instance logging-on",
    );
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn messages_with_percent_signs_reach_the_master_verbatim() {
    // The C logger runs vsnprintf on the format; the message must be its argument.
    let f = running("percent");
    assert_eq!(f.set(&[(U1, 42.0)]), fmi2Error);
    assert!(logs("percent").iter().any(|(_, m)| m
        == "fmi2SetReal: variable u1: 100% wrong: 42 is reserved (%s %d) (no value of this call was set)"));
}

#[test]
fn many_instances_on_many_threads() {
    /// Run `names.len()` instances with gain `k` in lockstep; the trace of x per instance.
    fn simulate(names: &[String], k: f64, steps: usize) -> Vec<Vec<u64>> {
        let fmus: Vec<Fmu> = names.iter().map(|n| Fmu::new(api(), n)).collect();
        for f in &fmus {
            assert_eq!(f.setup(0.0, None), fmi2OK);
            assert_eq!(f.set(&[(K, k), (TAU, 0.1 + k / 10.0)]), fmi2OK);
            assert_eq!(f.enter_init(), fmi2OK);
            assert_eq!(f.exit_init(), fmi2OK);
        }
        let mut t = 0.0;
        let mut traces = vec![Vec::with_capacity(steps); fmus.len()];
        for i in 0..steps {
            for (f, trace) in fmus.iter().zip(&mut traces) {
                assert_eq!(
                    f.set(&[(U1, (i as f64 * 0.01 * k).sin()), (U2, 0.1)]),
                    fmi2OK
                );
                assert_eq!(f.step(t, 1e-3), fmi2OK);
                trace.push(f.get1(X).to_bits());
            }
            t += 1e-3;
        }
        traces
    }
    let k = |i: usize| 1.5 + i as f64;
    let reference: Vec<Vec<u64>> = (0..8)
        .map(|i| simulate(&[format!("seq-{i}")], k(i), 2000).remove(0))
        .collect();
    let handles: Vec<_> = (0..8)
        .map(|i| {
            // Two instances per thread, stepped alternately.
            std::thread::spawn(move || {
                simulate(
                    &[format!("thread-{i}-a"), format!("thread-{i}-b")],
                    k(i),
                    2000,
                )
            })
        })
        .collect();
    for (i, h) in handles.into_iter().enumerate() {
        for trace in h.join().unwrap() {
            assert_eq!(trace, reference[i]);
        }
    }
    // Instances side by side in one thread do not influence each other.
    let p = running("side-a");
    let q = running("side-b");
    assert_eq!(q.set(&[(U1, -5.0)]), fmi2OK);
    assert_eq!(p.step(0.0, 0.1), fmi2OK);
    assert_eq!(q.step(0.0, 0.1), fmi2OK);
    assert!(p.get1(X) > 0.0 && q.get1(X) < 0.0);
}

/// Layer overhead per communication step: set 4 reals, doStep, get 6 reals.
/// Run with `cargo test --release -p fmi2-export --test cosim -- --ignored --nocapture`.
#[test]
#[ignore = "timing; meaningful in release builds only"]
fn step_overhead() {
    let f = running("overhead");
    let set_vr = [U1, U2, TAU, U1];
    let get_vr = [X, Y, K, TAU, K2, STEPS];
    let mut set_v = [0.5, 0.25, 0.5, 1.0];
    let mut out = [0.0; 6];
    let n = 1_000_000;
    let start = std::time::Instant::now();
    let mut t = 0.0;
    for i in 0..n {
        set_v[0] = (i & 7) as f64;
        unsafe {
            assert_eq!(fmi2SetReal(f.c, set_vr.as_ptr(), 4, set_v.as_ptr()), fmi2OK);
            assert_eq!(fmi2DoStep(f.c, t, 1e-6, 1), fmi2OK);
            assert_eq!(
                fmi2GetReal(f.c, get_vr.as_ptr(), 6, out.as_mut_ptr()),
                fmi2OK
            );
        }
        t += 1e-6;
    }
    let per_step = start.elapsed().as_secs_f64() / n as f64;
    println!("per step (set 4, doStep, get 6): {:.1} ns", per_step * 1e9);
    std::hint::black_box(out);
    assert!(per_step < 1e-6, "{per_step} s per step");
}
