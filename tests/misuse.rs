//! Loads the packed FMU's binary with libloading and misuses it: null and bad
//! arguments, illegal call sequences, bad values. Every call must return the
//! right fmi2 status (or NULL) and log a message that says what was wrong;
//! nothing may crash. Also runs several instances on several threads.
//!
//! Needs target/fmu/QualityRail.fmu (scripts/test.sh packs it first).

use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};

use fmi::fmi2::binding as b;
use fmi::fmi2::CallbackFunctions;

mod common;
use common::{fmu_path, url_of};

// ---- captured log messages -------------------------------------------------

/// Collects what the FMU logs (through fmi-sys's C logger, which formats the
/// variadic message and forwards it to the `log` crate with the instance name as target).
struct Capture(Mutex<Vec<(String, String)>>);

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        self.0.lock().unwrap().push((record.target().to_string(), record.args().to_string()));
    }
    fn flush(&self) {}
}

fn capture() -> &'static Capture {
    static CAPTURE: OnceLock<&'static Capture> = OnceLock::new();
    CAPTURE.get_or_init(|| {
        let c: &'static Capture = Box::leak(Box::new(Capture(Mutex::new(Vec::new()))));
        log::set_logger(c).expect("one logger per test binary");
        log::set_max_level(log::LevelFilter::Trace);
        c
    })
}

/// All messages logged so far by the instance called `name`.
fn messages(name: &str) -> String {
    let all = capture().0.lock().unwrap();
    all.iter().filter(|(t, _)| t == name).map(|(_, m)| m.as_str()).collect::<Vec<_>>().join("\n")
}

// ---- the FMU ---------------------------------------------------------------

struct Unpacked {
    _dir: tempfile::TempDir,
    lib: libloading::Library,
    guid: String,
    resource_uri: String,
}

fn unpack() -> &'static Unpacked {
    static FMU: OnceLock<Unpacked> = OnceLock::new();
    FMU.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let file = std::fs::File::open(fmu_path()).unwrap();
        zip::ZipArchive::new(file).unwrap().extract(dir.path()).unwrap();
        let md = std::fs::read_to_string(dir.path().join("modelDescription.xml")).unwrap();
        let guid = md.split("guid=\"").nth(1).unwrap().split('"').next().unwrap().to_string();
        let so = dir.path().join("binaries/linux64/QualityRail.so");
        let lib = unsafe { libloading::Library::new(&so) }.expect("load QualityRail.so");
        let resource_uri = url_of(&dir.path().join("resources"));
        Unpacked { _dir: dir, lib, guid, resource_uri }
    })
}

/// Looks up an exported function, typed by the FMI 2.0 header's typedef (fmi-sys).
macro_rules! f {
    ($name:ident, $ty:ty) => {{
        #[allow(unused_unsafe)]
        let sym: libloading::Symbol<$ty> =
            unsafe { unpack().lib.get(concat!(stringify!($name), "\0").as_bytes()) }.expect(stringify!($name));
        sym.expect(stringify!($name))
    }};
}

fn callbacks() -> &'static b::fmi2CallbackFunctions {
    capture();
    static CB: OnceLock<usize> = OnceLock::new();
    let p = *CB.get_or_init(|| Box::leak(Box::new(CallbackFunctions::default())) as *const CallbackFunctions as usize);
    unsafe { &*(p as *const b::fmi2CallbackFunctions) }
}

fn instantiate_with(name: &str, kind: b::fmi2Type, guid: &str, uri: &str) -> b::fmi2Component {
    let inst = f!(fmi2Instantiate, b::fmi2InstantiateTYPE);
    let (n, g, u) = (CString::new(name).unwrap(), CString::new(guid).unwrap(), CString::new(uri).unwrap());
    unsafe { inst(n.as_ptr(), kind, g.as_ptr(), u.as_ptr(), callbacks(), 0, 1) }
}

fn instantiate(name: &str) -> b::fmi2Component {
    let fmu = unpack();
    let c = instantiate_with(name, b::fmi2Type_fmi2CoSimulation, &fmu.guid, &fmu.resource_uri);
    assert!(!c.is_null(), "instantiate {name}: {}", messages(name));
    c
}

fn initialised(name: &str) -> b::fmi2Component {
    let c = instantiate(name);
    unsafe {
        assert_eq!(f!(fmi2SetupExperiment, b::fmi2SetupExperimentTYPE)(c, 0, 0.0, 0.0, 0, 0.0), b::fmi2Status_fmi2OK);
        assert_eq!(f!(fmi2EnterInitializationMode, b::fmi2EnterInitializationModeTYPE)(c), b::fmi2Status_fmi2OK);
        assert_eq!(f!(fmi2ExitInitializationMode, b::fmi2ExitInitializationModeTYPE)(c), b::fmi2Status_fmi2OK);
    }
    c
}

fn free(c: b::fmi2Component) {
    unsafe { f!(fmi2FreeInstance, b::fmi2FreeInstanceTYPE)(c) }
}

fn vr(name: &str) -> u32 {
    qualityrail_fmu::interface().variables.iter().find(|v| v.name == name).unwrap().value_reference
}

fn set(c: b::fmi2Component, vrs: &[u32], values: &[f64]) -> b::fmi2Status {
    unsafe { f!(fmi2SetReal, b::fmi2SetRealTYPE)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
}

fn get(c: b::fmi2Component, vrs: &[u32]) -> (b::fmi2Status, Vec<f64>) {
    let mut out = vec![0.0; vrs.len()];
    let s = unsafe { f!(fmi2GetReal, b::fmi2GetRealTYPE)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
    (s, out)
}

fn step(c: b::fmi2Component, t: f64, h: f64) -> b::fmi2Status {
    unsafe { f!(fmi2DoStep, b::fmi2DoStepTYPE)(c, t, h, 1) }
}

// ---- tests -----------------------------------------------------------------

#[test]
fn null_component_gives_error_everywhere() {
    let mut value = 0.0;
    let vrs = [vr("force")];
    unsafe {
        assert_eq!(f!(fmi2SetupExperiment, b::fmi2SetupExperimentTYPE)(null_mut(), 0, 0.0, 0.0, 0, 0.0), b::fmi2Status_fmi2Error);
        assert_eq!(f!(fmi2EnterInitializationMode, b::fmi2EnterInitializationModeTYPE)(null_mut()), b::fmi2Status_fmi2Error);
        assert_eq!(f!(fmi2GetReal, b::fmi2GetRealTYPE)(null_mut(), vrs.as_ptr(), 1, &mut value), b::fmi2Status_fmi2Error);
        assert_eq!(f!(fmi2DoStep, b::fmi2DoStepTYPE)(null_mut(), 0.0, 0.1, 1), b::fmi2Status_fmi2Error);
        assert_eq!(f!(fmi2Terminate, b::fmi2TerminateTYPE)(null_mut()), b::fmi2Status_fmi2Error);
        assert_eq!(f!(fmi2Reset, b::fmi2ResetTYPE)(null_mut()), b::fmi2Status_fmi2Error);
        f!(fmi2FreeInstance, b::fmi2FreeInstanceTYPE)(null_mut()); // must not crash
    }
}

#[test]
fn bad_instantiation_arguments_return_null_with_a_reason() {
    let fmu = unpack();
    let cs = b::fmi2Type_fmi2CoSimulation;
    let c = instantiate_with("wrong-guid", cs, "{00000000-0000-0000-0000-000000000000}", &fmu.resource_uri);
    assert!(c.is_null());
    assert!(messages("wrong-guid").contains("GUID"), "{}", messages("wrong-guid"));

    let c = instantiate_with("me", b::fmi2Type_fmi2ModelExchange, &fmu.guid, &fmu.resource_uri);
    assert!(c.is_null());
    assert!(messages("me").contains("ModelExchange"), "{}", messages("me"));

    let c = instantiate_with("no-resources", cs, &fmu.guid, "file:///nonexistent/dir");
    assert!(c.is_null());
    assert!(messages("no-resources").contains("parameters.toml"), "{}", messages("no-resources"));

    let c = instantiate_with("empty-guid", cs, "", &fmu.resource_uri);
    assert!(c.is_null());

    let inst = f!(fmi2Instantiate, b::fmi2InstantiateTYPE);
    let g = CString::new(fmu.guid.clone()).unwrap();
    let u = CString::new(fmu.resource_uri.clone()).unwrap();
    let n = CString::new("x").unwrap();
    unsafe {
        assert!(inst(null(), cs, g.as_ptr(), u.as_ptr(), callbacks(), 0, 0).is_null());
        assert!(inst(c"".as_ptr(), cs, g.as_ptr(), u.as_ptr(), callbacks(), 0, 0).is_null());
        assert!(inst(n.as_ptr(), cs, null(), u.as_ptr(), callbacks(), 0, 0).is_null());
        assert!(inst(n.as_ptr(), cs, g.as_ptr(), u.as_ptr(), null(), 0, 0).is_null());
    }
}

#[test]
fn illegal_call_sequences_are_refused_and_logged() {
    let c = instantiate("sequence");
    // doStep before initialisation
    assert_eq!(step(c, 0.0, 0.01), b::fmi2Status_fmi2Error);
    assert!(messages("sequence").contains("fmi2DoStep"), "{}", messages("sequence"));
    free(c);

    let c = instantiate("exit-without-enter");
    assert_eq!(unsafe { f!(fmi2ExitInitializationMode, b::fmi2ExitInitializationModeTYPE)(c) }, b::fmi2Status_fmi2Error);
    assert!(messages("exit-without-enter").contains("fmi2ExitInitializationMode"));
    free(c);

    let c = initialised("enter-twice");
    assert_eq!(unsafe { f!(fmi2EnterInitializationMode, b::fmi2EnterInitializationModeTYPE)(c) }, b::fmi2Status_fmi2Error);
    free(c);
}

#[test]
fn bad_values_and_references_name_the_variable() {
    type Misuse = Box<dyn Fn(b::fmi2Component) -> b::fmi2Status>;
    let cases: Vec<(&str, Misuse, &str)> = vec![
        ("nan", Box::new(|c| set(c, &[vr("slip")], &[f64::NAN])), "slip"),
        ("nan-omega", Box::new(|c| set(c, &[vr("wheel_speed")], &[f64::NAN])), "wheel_speed"),
        ("inf", Box::new(|c| set(c, &[vr("load")], &[f64::INFINITY])), "load"),
        ("range", Box::new(|c| set(c, &[vr("wetness")], &[1.5])), "wetness"),
        ("output", Box::new(|c| set(c, &[vr("force")], &[1.0])), "force"),
        ("fixed", Box::new(|c| set(c, &[vr("dry.x1.at_reference")], &[0.2])), "dry.x1.at_reference"),
        ("unknown-get", Box::new(|c| get(c, &[4242]).0), "4242"),
        ("unknown-set", Box::new(|c| set(c, &[4242], &[1.0])), "4242"),
        ("null-array", Box::new(|c| unsafe { f!(fmi2GetReal, b::fmi2GetRealTYPE)(c, null(), 2, null_mut()) }), "NULL"),
        ("step-zero", Box::new(|c| step(c, 0.0, 0.0)), "0"),
        ("step-point", Box::new(|c| step(c, 5.0, 0.01)), "currentCommunicationPoint"),
    ];
    for (name, misuse, needle) in cases {
        let c = initialised(name);
        assert_eq!(misuse(c), b::fmi2Status_fmi2Error, "{name}");
        let log = messages(name);
        assert!(log.contains(needle), "{name}: log must mention {needle:?}: {log}");
        free(c);
    }
    // The kinematic mode's parameters are checked when set (before initialisation ends).
    let kinematic: [(&str, &str, f64, &str); 4] = [
        ("radius-negative", "rolling_radius", -0.49, "rolling_radius"),
        ("radius-zero", "rolling_radius", 0.0, "must be a finite number > 0"),
        ("sigma-negative", "slip_relaxation_length", -0.1, "slip_relaxation_length"),
        ("source-half", "slip_source", 0.5, "must be 0 (slip input) or 1 (kinematic)"),
    ];
    for (name, var, value, needle) in kinematic {
        let c = instantiate(name);
        assert_eq!(set(c, &[vr(var)], &[value]), b::fmi2Status_fmi2Error, "{name}");
        let log = messages(name);
        assert!(log.contains(needle) && log.contains(var), "{name}: log must mention {needle:?}: {log}");
        free(c);
    }
    // A tunable parameter may be changed during the simulation; an invalid value is refused.
    let c = initialised("tunable");
    assert_eq!(set(c, &[vr("scaling.peak_friction")], &[0.9]), b::fmi2Status_fmi2OK);
    assert_eq!(get(c, &[vr("scaling.peak_friction")]).1, vec![0.9]);
    assert_eq!(set(c, &[vr("scaling.peak_friction")], &[-1.0]), b::fmi2Status_fmi2Error);
    assert!(messages("tunable").contains("scaling.peak_friction"), "{}", messages("tunable"));
    free(c);
    // A set of several values is all or nothing: an input beside a coefficient the model
    // refuses (the scaled peak slip past 1) keeps its old value.
    let c = initialised("all-or-nothing");
    let before = get(c, &[vr("slip"), vr("scaling.peak_slip")]).1;
    assert_eq!(set(c, &[vr("slip"), vr("scaling.peak_slip")], &[-0.123, 10.0]), b::fmi2Status_fmi2Error);
    let log = messages("all-or-nothing");
    assert!(log.contains("scaling.peak_slip") && log.contains("no value of this call was set"), "{log}");
    assert_eq!(get(c, &[vr("slip"), vr("scaling.peak_slip")]).1, before, "read in the error state");
    free(c);
}

#[test]
fn instances_on_several_threads_are_independent() {
    fn run(name: String, wet: f64) -> Vec<f64> {
        let inputs = [vr("slip"), vr("load"), vr("speed"), vr("wetness")];
        let c = initialised(&name);
        let mut forces = Vec::new();
        for k in 0..200 {
            let s = -(k as f64) / 200.0;
            assert_eq!(set(c, &inputs, &[s, 20_000.0 + 50.0 * k as f64, 2.0, wet]), b::fmi2Status_fmi2OK);
            assert_eq!(step(c, k as f64 * 0.01, 0.01), b::fmi2Status_fmi2OK);
            forces.push(get(c, &[vr("force")]).1[0]);
        }
        free(c);
        forces
    }
    let sequential: Vec<Vec<f64>> = (0..6).map(|i| run(format!("seq{i}"), (i % 2) as f64)).collect();
    let threads: Vec<_> = (0..6)
        .map(|i| std::thread::spawn(move || run(format!("thr{i}"), (i % 2) as f64)))
        .collect();
    for (i, t) in threads.into_iter().enumerate() {
        assert_eq!(t.join().unwrap(), sequential[i], "thread {i}");
    }
    assert_ne!(sequential[0], sequential[1], "dry and wet differ");
}

#[test]
fn version_and_platform() {
    let v = unsafe { CStr::from_ptr(f!(fmi2GetVersion, b::fmi2GetVersionTYPE)()) };
    let p = unsafe { CStr::from_ptr(f!(fmi2GetTypesPlatform, b::fmi2GetTypesPlatformTYPE)()) };
    assert_eq!(v.to_str().unwrap(), "2.0");
    assert_eq!(p.to_str().unwrap(), "default");
}
