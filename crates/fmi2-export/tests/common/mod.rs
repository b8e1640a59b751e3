//! A tiny toy model for the integration tests, a log capture, and helpers that
//! drive the exported `fmi2*` functions.
//!
//! Toy: two inputs u1, u2; fixed parameter k; tunable time constant tau; state
//! output x with dx/dt = (k·(u1 + u2) − x)/tau (solved exactly per step); direct
//! output y = k·u1; calculated parameter k2 = 2k; local step counter.
//! Failure triggers: set u1 = 42 → set_real Err; k = 7 at exit of initialisation
//! → Err; u2 = 13 → do_step Err; u2 = 99 → do_step panics.

#![allow(dead_code)]

use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::path::Path;
use std::sync::{Mutex, Once, OnceLock};

use fmi2_export::ffi::{self, fmi2Component, fmi2Status};
use fmi2_export::{
    Causality, CoSimModel, Initial, InstantiateContext, ModelInterface, Status, UnitSpec,
    Variability, VariableSpec,
};

pub const U1: u32 = 0;
pub const U2: u32 = 1;
pub const K: u32 = 2;
pub const TAU: u32 = 3;
pub const X: u32 = 4;
pub const Y: u32 = 5;
pub const K2: u32 = 6;
pub const STEPS: u32 = 7;

pub const TOY_GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

#[derive(Debug, Clone, PartialEq)]
pub struct Toy {
    pub u1: f64,
    pub u2: f64,
    pub k: f64,
    pub tau: f64,
    pub x: f64,
    pub k2: f64,
    pub steps: f64,
}

fn var(
    name: &str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    min: Option<f64>,
    max: Option<f64>,
) -> VariableSpec {
    VariableSpec {
        name: name.into(),
        value_reference: vr,
        causality,
        variability,
        initial,
        unit: None,
        display_unit: None,
        description: format!("toy variable {name}"),
        min,
        max,
    }
}

impl CoSimModel for Toy {
    fn interface() -> &'static ModelInterface {
        static I: OnceLock<ModelInterface> = OnceLock::new();
        I.get_or_init(|| ModelInterface {
            model_identifier: "Toy".into(),
            description: "first-order lag toy".into(),
            variables: vec![
                var(
                    "u1",
                    U1,
                    Causality::Input,
                    Variability::Continuous,
                    None,
                    Some(-100.0),
                    Some(100.0),
                ),
                var(
                    "u2",
                    U2,
                    Causality::Input,
                    Variability::Continuous,
                    None,
                    None,
                    None,
                ),
                var(
                    "k",
                    K,
                    Causality::Parameter,
                    Variability::Fixed,
                    Some(Initial::Exact),
                    Some(0.0),
                    Some(10.0),
                ),
                var(
                    "tau",
                    TAU,
                    Causality::Parameter,
                    Variability::Tunable,
                    Some(Initial::Exact),
                    Some(1e-3),
                    Some(100.0),
                ),
                var(
                    "x",
                    X,
                    Causality::Output,
                    Variability::Continuous,
                    Some(Initial::Exact),
                    None,
                    None,
                ),
                var(
                    "y",
                    Y,
                    Causality::Output,
                    Variability::Continuous,
                    Some(Initial::Calculated),
                    None,
                    None,
                ),
                var(
                    "k2",
                    K2,
                    Causality::CalculatedParameter,
                    Variability::Fixed,
                    Some(Initial::Calculated),
                    None,
                    None,
                ),
                var(
                    "steps",
                    STEPS,
                    Causality::Local,
                    Variability::Discrete,
                    Some(Initial::Exact),
                    None,
                    None,
                ),
            ],
            units: vec![UnitSpec {
                name: "1".into(),
                kg: 0,
                m: 0,
                s: 0,
                display_units: vec![],
            }],
            default_start_time: 0.0,
            default_stop_time: 10.0,
            default_step_size: 0.01,
        })
    }

    fn instantiate(ctx: &InstantiateContext<'_>) -> Result<Self, String> {
        if ctx.guid != TOY_GUID {
            return Err(format!("wrong GUID {} (expected {TOY_GUID})", ctx.guid));
        }
        let mut k = 2.0;
        if let Some(dir) = ctx.resource_dir {
            let file = dir.join("start.txt");
            match std::fs::read_to_string(&file) {
                Ok(text) => {
                    k = text
                        .trim()
                        .parse()
                        .map_err(|e| format!("{}: {e}", file.display()))?;
                    ctx.logger.log(
                        Status::Ok,
                        "logEvents",
                        &format!("read k = {k} from {}", file.display()),
                    );
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(format!("{}: {e}", file.display())),
            }
        }
        Ok(Toy {
            u1: 0.0,
            u2: 0.0,
            k,
            tau: 1.0,
            x: 0.0,
            k2: f64::NAN,
            steps: 0.0,
        })
    }

    fn get_real(&self, vr: u32) -> f64 {
        match vr {
            U1 => self.u1,
            U2 => self.u2,
            K => self.k,
            TAU => self.tau,
            X => self.x,
            Y => self.k * self.u1,
            K2 => self.k2,
            STEPS => self.steps,
            _ => unreachable!("the layer checks value references"),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        match vr {
            U1 if value == 42.0 => return Err("100% wrong: 42 is reserved (%s %d)".into()),
            U1 => self.u1 = value,
            U2 => self.u2 = value,
            K => self.k = value,
            TAU => self.tau = value,
            _ => unreachable!("the layer checks settability"),
        }
        Ok(())
    }

    fn set_real_can_fail(vr: u32) -> bool {
        // Only u1 can be refused (42): a set of the others needs no copy of the model.
        vr == U1
    }

    fn exit_initialization_mode(&mut self, _start_time: f64) -> Result<(), String> {
        if self.k == 7.0 {
            return Err("k = 7 is not allowed".into());
        }
        self.k2 = 2.0 * self.k;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        if self.u2 == 13.0 {
            return Err("u2 = 13 makes the toy fail".into());
        }
        if self.u2 == 99.0 {
            panic!("toy panics on u2 = 99");
        }
        let target = self.k * (self.u1 + self.u2);
        self.x = target + (self.x - target) * (-h / self.tau).exp();
        self.steps += 1.0;
        Ok(())
    }

    fn directional_derivative(&self, unknown_vr: u32, known_vr: u32) -> Result<f64, String> {
        Ok(match (unknown_vr, known_vr) {
            (Y, U1) => self.k,
            _ => 0.0,
        })
    }

    fn serialize_state(&self) -> Vec<u8> {
        [
            self.u1, self.u2, self.k, self.tau, self.x, self.k2, self.steps,
        ]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect()
    }

    fn deserialize_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        if bytes.len() != 7 * 8 {
            return Err(format!("expected 56 bytes, got {}", bytes.len()));
        }
        let v: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        *self = Toy {
            u1: v[0],
            u2: v[1],
            k: v[2],
            tau: v[3],
            x: v[4],
            k2: v[5],
            steps: v[6],
        };
        Ok(())
    }
}

// ---------------------------------------------------------------------------
// Log capture: the master's logger is fmi-sys's C variadic logger (it formats
// with vsnprintf and hands the result to the `log` crate with the instance name
// as target), so messages go through a real C printf-style call.

/// One captured message: level and text.
pub type Line = (log::Level, String);

fn captured() -> &'static Mutex<HashMap<String, Vec<Line>>> {
    static C: OnceLock<Mutex<HashMap<String, Vec<Line>>>> = OnceLock::new();
    C.get_or_init(Default::default)
}

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        let mut map = captured().lock().unwrap_or_else(|e| e.into_inner());
        map.entry(record.target().to_string())
            .or_default()
            .push((record.level(), record.args().to_string()));
    }
    fn flush(&self) {}
}

/// Install the capture (idempotent).
pub fn init_capture() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        log::set_logger(&Capture).expect("no other logger");
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// The messages logged so far by instance `name`.
pub fn logs(name: &str) -> Vec<Line> {
    captured()
        .lock()
        .unwrap()
        .get(name)
        .cloned()
        .unwrap_or_default()
}

/// Whether instance `name` logged a message containing `needle`.
pub fn logged(name: &str, needle: &str) -> bool {
    logs(name).iter().any(|(_, m)| m.contains(needle))
}

/// Panic with the log of `name` unless it contains `needle`.
#[track_caller]
pub fn assert_logged(name: &str, needle: &str) {
    assert!(
        logged(name, needle),
        "{name}: no log line contains {needle:?}; log: {:#?}",
        logs(name)
    );
}

/// Forget what `name` logged.
pub fn clear_logs(name: &str) {
    captured().lock().unwrap().remove(name);
}

/// Callbacks with fmi-sys's C logger.
pub fn callbacks() -> ffi::fmi2CallbackFunctions {
    init_capture();
    ffi::fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

/// A file URI for `dir` (percent-encoding everything but unreserved characters and `/`).
pub fn file_uri(dir: &Path) -> String {
    let mut s = String::from("file://");
    for &b in dir.to_str().unwrap().as_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

/// The exported functions of one test binary, so that the helpers below can be
/// shared between binaries that each call `export_fmi2!`.
#[derive(Clone, Copy)]
pub struct Api {
    pub instantiate: unsafe extern "C" fn(
        ffi::fmi2String,
        ffi::fmi2Type,
        ffi::fmi2String,
        ffi::fmi2String,
        *const ffi::fmi2CallbackFunctions,
        ffi::fmi2Boolean,
        ffi::fmi2Boolean,
    ) -> fmi2Component,
    pub free_instance: unsafe extern "C" fn(fmi2Component),
    pub setup_experiment: unsafe extern "C" fn(
        fmi2Component,
        ffi::fmi2Boolean,
        f64,
        f64,
        ffi::fmi2Boolean,
        f64,
    ) -> fmi2Status,
    pub enter_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub exit_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub set_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
    pub get_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
    pub do_step: unsafe extern "C" fn(fmi2Component, f64, f64, ffi::fmi2Boolean) -> fmi2Status,
}

/// An instance of the toy, freed on drop.
pub struct Fmu {
    pub c: fmi2Component,
    pub name: String,
    pub api: Api,
}

impl Fmu {
    /// Instantiate with `resource_location` (or NULL).
    pub fn with_resources(api: Api, name: &str, resource_location: Option<&str>) -> Fmu {
        clear_logs(name);
        let cb = callbacks();
        let n = CString::new(name).unwrap();
        let g = CString::new(TOY_GUID).unwrap();
        let r = resource_location.map(|r| CString::new(r).unwrap());
        let c = unsafe {
            (api.instantiate)(
                n.as_ptr(),
                ffi::fmi2CoSimulation,
                g.as_ptr(),
                r.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &cb,
                ffi::fmi2False,
                ffi::fmi2False,
            )
        };
        assert!(!c.is_null(), "instantiate {name} failed: {:#?}", logs(name));
        Fmu {
            c,
            name: name.to_string(),
            api,
        }
    }

    /// Instantiate without resources.
    pub fn new(api: Api, name: &str) -> Fmu {
        Fmu::with_resources(api, name, None)
    }

    pub fn set(&self, pairs: &[(u32, f64)]) -> fmi2Status {
        let vr: Vec<u32> = pairs.iter().map(|p| p.0).collect();
        let v: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        unsafe { (self.api.set_real)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }

    pub fn get(&self, vr: &[u32]) -> Result<Vec<f64>, fmi2Status> {
        let mut v = vec![f64::NAN; vr.len()];
        let s = unsafe { (self.api.get_real)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) };
        if s == ffi::fmi2OK {
            Ok(v)
        } else {
            Err(s)
        }
    }

    pub fn get1(&self, vr: u32) -> f64 {
        self.get(&[vr])
            .unwrap_or_else(|s| panic!("get {vr} failed with {s}: {:#?}", logs(&self.name)))[0]
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        unsafe {
            (self.api.setup_experiment)(
                self.c,
                ffi::fmi2False,
                0.0,
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> fmi2Status {
        unsafe { (self.api.enter_initialization_mode)(self.c) }
    }

    pub fn exit_init(&self) -> fmi2Status {
        unsafe { (self.api.exit_initialization_mode)(self.c) }
    }

    /// Setup at `start`, enter and exit initialisation mode, all expected to succeed.
    pub fn initialize(&self, start: f64, stop: Option<f64>) {
        assert_eq!(self.setup(start, stop), ffi::fmi2OK);
        assert_eq!(self.enter_init(), ffi::fmi2OK);
        assert_eq!(self.exit_init(), ffi::fmi2OK, "{:#?}", logs(&self.name));
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (self.api.do_step)(self.c, t, h, ffi::fmi2True) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (self.api.free_instance)(self.c) };
    }
}

/// `Api` of the functions exported in the current test binary.
#[macro_export]
macro_rules! toy_api {
    () => {
        common::Api {
            instantiate: fmi2Instantiate,
            free_instance: fmi2FreeInstance,
            setup_experiment: fmi2SetupExperiment,
            enter_initialization_mode: fmi2EnterInitializationMode,
            exit_initialization_mode: fmi2ExitInitializationMode,
            set_real: fmi2SetReal,
            get_real: fmi2GetReal,
            do_step: fmi2DoStep,
        }
    };
}

/// `s` as a Rust string (for returned C strings).
pub fn c_str(p: *const std::os::raw::c_char) -> String {
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
}
