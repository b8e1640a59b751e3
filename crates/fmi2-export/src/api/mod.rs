//! The generic implementations behind the `fmi2*` C entry points that
//! [`export_fmi2!`](crate::export_fmi2) generates: one function per FMI function,
//! taking the C arguments unchanged.
//!
//! Every instance function goes through one guard (`with_instance`): check the component
//! pointer, check the call is legal in the current state, run the body inside
//! `catch_unwind`, and turn an `Err` into a logged message, the `error` state and
//! `fmi2Error` (a panic into `fatal` and `fmi2Fatal`).
//!
//! # Safety
//! All functions here are `unsafe`: they must be called with arguments as the FMI 2.0
//! standard specifies (valid pointers of the stated lengths, or NULL where this
//! layer checks for it), and an instance must not be used by two threads at once.

mod derivatives;
mod lifecycle;
mod state;
mod status;
mod values;

pub use derivatives::{
    get_directional_derivative, get_real_output_derivatives, set_real_input_derivatives,
};
pub use lifecycle::{
    enter_initialization_mode, exit_initialization_mode, free_instance, get_types_platform,
    get_version, instantiate, reset, set_debug_logging, setup_experiment, terminate,
};
pub use state::{
    de_serialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state,
};
pub use status::{
    cancel_step, do_step, get_boolean_status, get_integer_status, get_real_status, get_status,
    get_string_status,
};
pub use values::{
    get_boolean, get_integer, get_real, get_string, set_boolean, set_integer, set_real, set_string,
};

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi;
use crate::instance::Instance;
use crate::model::CoSimModel;
use crate::state_machine::Function;

/// The text of a panic payload.
pub(crate) fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Run `body` on the instance behind `c` as FMI function `function`.
///
/// NULL or foreign `c` → `fmi2Error` (nothing can be logged without an instance).
/// Illegal state → `"fmiX must not be called in state Y"`, `error` state, `fmi2Error`.
/// `Err(msg)` → `"fmiX: msg"`, `error` state, `fmi2Error`. Panic → `fatal`, `fmi2Fatal`.
///
/// # Safety
/// `c` must be NULL or a component returned by `fmi2Instantiate` of this FMU, not
/// used concurrently; raw pointers captured by `body` must satisfy what it assumes.
#[inline]
pub(crate) unsafe fn with_instance<M, F>(
    c: ffi::fmi2Component,
    function: Function,
    body: F,
) -> ffi::fmi2Status
where
    M: CoSimModel,
    F: FnOnce(&mut Instance<M>) -> Result<(), String>,
{
    // SAFETY: forwarded from the caller.
    unsafe { with_instance_status::<M, _>(c, function, |inst| body(inst).map(|()| Answer::Ok)) }
}

/// What a body run by [`with_instance_status`] answers when it does not fail.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Answer {
    /// The call did what was asked: `fmi2OK`.
    Ok,
    /// The call could not answer but the instance is unharmed (e.g. a status kind
    /// this FMU does not provide): the message is logged under `logStatusDiscard`,
    /// the state does not change, `fmi2Discard`.
    Discard(String),
}

/// [`with_instance`] for bodies that may also answer [`Answer::Discard`].
///
/// # Safety
/// As [`with_instance`].
#[inline]
pub(crate) unsafe fn with_instance_status<M, F>(
    c: ffi::fmi2Component,
    function: Function,
    body: F,
) -> ffi::fmi2Status
where
    M: CoSimModel,
    F: FnOnce(&mut Instance<M>) -> Result<Answer, String>,
{
    // SAFETY: forwarded from the caller. (Inside `catch_unwind` like everything else
    // the call runs.)
    let inst = match catch_unwind(|| unsafe { Instance::<M>::from_raw(c) }) {
        Ok(Some(inst)) => inst,
        Ok(None) => return ffi::fmi2Error,
        Err(_) => return ffi::fmi2Fatal,
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        if let Err(message) = function.check(inst.layer.machine) {
            return inst.illegal_call(&message);
        }
        match body(inst) {
            Ok(Answer::Ok) => {
                inst.logger
                    .event(|| format!("{} -> fmi2OK", function.name()));
                ffi::fmi2OK
            }
            Ok(Answer::Discard(message)) => inst.discard(function, &message),
            Err(message) => inst.fail(function, &message),
        }
    }));
    match result {
        Ok(status) => status,
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            // A second panic (e.g. in the master's logger) must not escape either.
            catch_unwind(AssertUnwindSafe(|| inst.panicked(function, &message)))
                .unwrap_or(ffi::fmi2Fatal)
        }
    }
}

/// `n` elements at `p` as a slice; `Err` naming `what` if `p` is NULL (or
/// misaligned) while `n > 0`.
///
/// # Safety
/// If `n > 0` and `p` is non-null, `p` must point to `n` readable elements that
/// live for `'a` and are not written during it.
#[inline]
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    check_pointer(p, n, what)?;
    // SAFETY: checked non-null, aligned and not too long; the rest is the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// Mutable variant of [`slice`].
///
/// # Safety
/// If `n > 0` and `p` is non-null, `p` must point to `n` writable elements that
/// live for `'a` and are not otherwise accessed during it.
#[inline]
pub(crate) unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    what: &str,
) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_pointer(p, n, what)?;
    // SAFETY: as in `slice`.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

#[inline]
fn check_pointer<T>(p: *const T, n: usize, what: &str) -> Result<(), String> {
    if p.is_null() {
        return Err(format!("argument {what} must not be NULL (n = {n})"));
    }
    if !p.is_aligned() {
        return Err(format!("argument {what} is not aligned"));
    }
    if n.checked_mul(std::mem::size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(format!("argument {what}: length {n} is too large"));
    }
    Ok(())
}

/// `Err` naming `what` if the out-pointer `p` is NULL or misaligned.
#[inline]
pub(crate) fn out_pointer<T>(p: *mut T, what: &str) -> Result<(), String> {
    check_pointer(p, 1, what)
}
