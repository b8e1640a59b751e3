//! Creating, initialising, terminating, resetting and freeing an instance; version
//! queries and `fmi2SetDebugLogging`.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::{panic_message, slice, with_instance};
use crate::checks::VariableTable;
use crate::ffi;
use crate::fmu_state::LayerState;
use crate::instance::Instance;
use crate::logger::{Logger, Status};
use crate::model::{CoSimModel, InstantiateContext};
use crate::resource_uri;
use crate::state_machine::{Function, MachineState};

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn get_types_platform() -> *const c_char {
    ffi::fmi2TypesPlatform.as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn get_version() -> *const c_char {
    ffi::fmi2Version.as_ptr()
}

/// A C string argument that must be present and non-empty.
///
/// # Safety
/// `p` must be NULL or a valid NUL-terminated string.
unsafe fn required_str<'a>(p: ffi::fmi2String) -> Option<&'a CStr> {
    if p.is_null() {
        return None;
    }
    // SAFETY: per the contract.
    let s = unsafe { CStr::from_ptr(p) };
    (!s.is_empty()).then_some(s)
}

/// `fmi2Instantiate`: check and copy the arguments, create the model, return the
/// instance (NULL on any error, logged through `functions->logger` when there is one).
/// `instanceName` must contain a non-white-space character; `fmuGUID` must be non-empty.
///
/// # Safety
/// The string arguments must be NULL or valid C strings; `functions` NULL or valid.
pub unsafe fn instantiate<M: CoSimModel>(
    instance_name: ffi::fmi2String,
    fmu_type: ffi::fmi2Type,
    fmu_guid: ffi::fmi2String,
    fmu_resource_location: ffi::fmi2String,
    functions: *const ffi::fmi2CallbackFunctions,
    _visible: ffi::fmi2Boolean,
    logging_on: ffi::fmi2Boolean,
) -> ffi::fmi2Component {
    if functions.is_null() || !functions.is_aligned() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null and aligned; the master guarantees validity. Copied by value.
    let callbacks = unsafe { std::ptr::read(functions) };
    if callbacks.logger.is_none() {
        return std::ptr::null_mut();
    }
    let logging_on = logging_on != ffi::fmi2False;
    // SAFETY: per the contract.
    let Some(name) = (unsafe { required_str(instance_name) }) else {
        let l = Logger::new(
            callbacks.logger,
            callbacks.componentEnvironment,
            c"?",
            logging_on,
        );
        l.error("fmi2Instantiate: missing instance name (instanceName is NULL or empty)");
        return std::ptr::null_mut();
    };
    let logger = Logger::new(
        callbacks.logger,
        callbacks.componentEnvironment,
        name,
        logging_on,
    );
    // White space as C's isspace: space, \t, \n, \v, \f, \r.
    if name.to_bytes().iter().all(|b| matches!(b, b' ' | b'\t'..=b'\r')) {
        logger.error(
            "fmi2Instantiate: instanceName consists of white space only; it needs a non-white-space character",
        );
        return std::ptr::null_mut();
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded from the caller.
        unsafe {
            create::<M>(
                name,
                fmu_type,
                fmu_guid,
                fmu_resource_location,
                callbacks,
                logger,
            )
        }
    }));
    match result {
        Ok(Ok(component)) => component,
        Ok(Err((logger, message))) => {
            logger.error(&format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        }
        Err(payload) => {
            let l = Logger::new(
                callbacks.logger,
                callbacks.componentEnvironment,
                name,
                logging_on,
            );
            let message = format!(
                "fmi2Instantiate: internal error (panic): {}",
                panic_message(payload.as_ref())
            );
            let _ = catch_unwind(AssertUnwindSafe(|| {
                l.log(Status::Fatal, Status::Fatal.category(), &message)
            }));
            std::ptr::null_mut()
        }
    }
}

/// The checked part of `fmi2Instantiate`, after the logger exists.
///
/// # Safety
/// As [`instantiate`].
unsafe fn create<M: CoSimModel>(
    name: &CStr,
    fmu_type: ffi::fmi2Type,
    fmu_guid: ffi::fmi2String,
    fmu_resource_location: ffi::fmi2String,
    callbacks: ffi::fmi2CallbackFunctions,
    logger: Logger,
) -> Result<ffi::fmi2Component, (Logger, String)> {
    match fmu_type {
        ffi::fmi2CoSimulation => {}
        ffi::fmi2ModelExchange => {
            return Err((
                logger,
                "fmuType is fmi2ModelExchange, but this FMU supports Co-Simulation only".into(),
            ))
        }
        other => {
            return Err((
                logger,
                format!("invalid fmuType {other} (expected fmi2CoSimulation = 1)"),
            ))
        }
    }
    // SAFETY: per the contract.
    let Some(guid) = (unsafe { required_str(fmu_guid) }) else {
        return Err((logger, "missing GUID (fmuGUID is NULL or empty)".into()));
    };
    let guid = guid.to_string_lossy().into_owned();
    let resource_dir = if fmu_resource_location.is_null() {
        logger.log(
            Status::Warning,
            Status::Warning.category(),
            "fmi2Instantiate: fmuResourceLocation is NULL",
        );
        None
    } else {
        // SAFETY: per the contract.
        let location = unsafe { CStr::from_ptr(fmu_resource_location) }.to_bytes();
        match resource_uri::to_path(location) {
            Ok(dir) => Some(dir),
            Err(e) => {
                logger.log(
                    Status::Warning,
                    Status::Warning.category(),
                    &format!(
                        "fmi2Instantiate: ignoring fmuResourceLocation \"{}\": {e}",
                        String::from_utf8_lossy(location)
                    ),
                );
                None
            }
        }
    };
    let table = match VariableTable::for_model(M::interface(), M::set_real_can_fail) {
        Ok(t) => t,
        Err(e) => return Err((logger, format!("invalid model interface: {e}"))),
    };
    let instance_name = name.to_string_lossy().into_owned();
    let ctx = InstantiateContext {
        instance_name: &instance_name,
        guid: &guid,
        resource_dir: resource_dir.as_deref(),
        logger: &logger,
    };
    let model = match M::instantiate(&ctx) {
        Ok(m) => m,
        Err(e) => return Err((logger, e)),
    };
    logger.event(|| {
        format!(
            "fmi2Instantiate: model {} instance {instance_name}, resources {:?}",
            M::interface().model_identifier,
            resource_dir
        )
    });
    Ok(Instance::new(
        model,
        logger,
        table,
        instance_name,
        guid,
        resource_dir,
        callbacks,
    )
    .into_raw())
}

/// `fmi2FreeInstance`. NULL is ignored.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU, not used afterwards.
pub unsafe fn free_instance<M: CoSimModel>(c: ffi::fmi2Component) {
    // SAFETY: per the contract (and no panic may escape, see `with_instance`).
    let Ok(Some(inst)) = catch_unwind(|| unsafe { Instance::<M>::from_raw(c) }) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Err(message) = Function::FreeInstance.check(inst.layer.machine) {
            inst.illegal_call(&message);
            return;
        }
        inst.logger.event(|| "fmi2FreeInstance".to_string());
        // SAFETY: `inst` is not used after this.
        unsafe { Instance::free(inst) };
    }));
}

/// `fmi2SetDebugLogging`: switch log categories on or off (all when `n_categories` is 0).
///
/// # Safety
/// `categories` must point to `n_categories` NULL-or-valid C strings.
pub unsafe fn set_debug_logging<M: CoSimModel>(
    c: ffi::fmi2Component,
    logging_on: ffi::fmi2Boolean,
    n_categories: usize,
    categories: *const ffi::fmi2String,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::SetDebugLogging, |inst| {
            let ptrs = slice(categories, n_categories, "categories")?;
            let mut names = Vec::with_capacity(ptrs.len());
            for (i, &p) in ptrs.iter().enumerate() {
                if p.is_null() {
                    return Err(format!("argument categories[{i}] must not be NULL"));
                }
                let s = CStr::from_ptr(p);
                names.push(
                    s.to_str()
                        .map_err(|_| format!("categories[{i}] is not valid UTF-8"))?,
                );
            }
            inst.logger
                .set_debug_logging(logging_on != ffi::fmi2False, &names)
        })
    }
}

/// `fmi2SetupExperiment`: store start time and (if defined) stop time; the tolerance is ignored.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn setup_experiment<M: CoSimModel>(
    c: ffi::fmi2Component,
    _tolerance_defined: ffi::fmi2Boolean,
    _tolerance: ffi::fmi2Real,
    start_time: ffi::fmi2Real,
    stop_time_defined: ffi::fmi2Boolean,
    stop_time: ffi::fmi2Real,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::SetupExperiment, |inst| {
            if !start_time.is_finite() {
                return Err(format!("startTime {start_time} is not a finite number"));
            }
            let stop = if stop_time_defined != ffi::fmi2False {
                if !stop_time.is_finite() {
                    return Err(format!("stopTime {stop_time} is not a finite number"));
                }
                if stop_time < start_time {
                    return Err(format!(
                        "stopTime {stop_time} is before startTime {start_time}"
                    ));
                }
                Some(stop_time)
            } else {
                None
            };
            inst.layer.start_time = start_time;
            inst.layer.stop_time = stop;
            inst.layer.time = start_time;
            inst.logger.event(|| {
                format!("fmi2SetupExperiment: startTime {start_time}, stopTime {stop:?}")
            });
            Ok(())
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn enter_initialization_mode<M: CoSimModel>(c: ffi::fmi2Component) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::EnterInitializationMode, |inst| {
            inst.enter(MachineState::InitializationMode);
            Ok(())
        })
    }
}

/// `fmi2ExitInitializationMode`: `CoSimModel::exit_initialization_mode(start_time)`,
/// then `stepComplete` at the start time.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn exit_initialization_mode<M: CoSimModel>(c: ffi::fmi2Component) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::ExitInitializationMode, |inst| {
            let start = inst.layer.start_time;
            inst.model.exit_initialization_mode(start)?;
            inst.layer.time = start;
            inst.enter(MachineState::StepComplete);
            Ok(())
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn terminate<M: CoSimModel>(c: ffi::fmi2Component) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::Terminate, |inst| {
            inst.enter(MachineState::Terminated);
            Ok(())
        })
    }
}

/// `fmi2Reset`: back to the state right after `fmi2Instantiate`, with start values.
/// The debug-logging settings are kept.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn reset<M: CoSimModel>(c: ffi::fmi2Component) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::Reset, |inst| {
            inst.model.clone_from(&inst.initial_model);
            let before = inst.layer.machine;
            inst.layer = LayerState {
                machine: before,
                ..LayerState::instantiated()
            };
            inst.enter(MachineState::Instantiated);
            Ok(())
        })
    }
}
