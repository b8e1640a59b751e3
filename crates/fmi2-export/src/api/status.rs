//! `fmi2DoStep`, `fmi2CancelStep` and the `fmi2Get*Status` queries.
//!
//! `fmi2DoStep` is synchronous and never returns `fmi2Pending` or `fmi2Discard`, so
//! of the status queries only `fmi2GetRealStatus(fmi2LastSuccessfulTime)` and
//! `fmi2GetBooleanStatus(fmi2Terminated)` have an answer. Every other status kind
//! (also an invalid one) returns `fmi2Discard` with a `logStatusDiscard` message and
//! leaves the instance as it was (FMI 2.0 §4.2.3: the information is not available);
//! only a NULL `value` pointer is an error.

use super::{out_pointer, with_instance, with_instance_status, Answer};
use crate::ffi;
use crate::model::CoSimModel;
use crate::state_machine::Function;

/// Relative tolerance for `currentCommunicationPoint` against the FMU's time and
/// for the end of a step against the stop time: `1e-9 · max(1, |t|)`.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// `fmi2DoStep`: `h` must be positive and finite, `current` equal to the FMU's time
/// (within 1e-9 · max(1, |t|)), `current + h` finite and not beyond a defined stop
/// time; then
/// `CoSimModel::do_step(current, h)` and the FMU's time becomes `current + h`.
///
/// Taking the master's `current` (rather than accumulating `time += h`, which
/// differs only within the tolerance) keeps the FMU's clock from drifting away
/// from the master's over millions of steps, as the Reference FMUs do.
/// `noSetFMUStatePriorToCurrentPoint` is ignored.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn do_step<M: CoSimModel>(
    c: ffi::fmi2Component,
    current: ffi::fmi2Real,
    h: ffi::fmi2Real,
    _no_set_fmu_state_prior: ffi::fmi2Boolean,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::DoStep, |inst| {
            let t = inst.layer.time;
            // > 0 and finite (NaN fails both), as two comparisons.
            if !(h > 0.0 && h <= f64::MAX) {
                return Err(format!(
                    "communicationStepSize must be > 0 and finite but is {h}"
                ));
            }
            let offset = (current - t).abs();
            if offset.is_nan() || offset > time_tolerance(t) {
                return Err(format!(
                    "currentCommunicationPoint is {current:.17} but the FMU is at time {t:.17}"
                ));
            }
            // Within the tolerance: continue on the master's clock.
            let t = current;
            if !(t + h).is_finite() {
                return Err(format!(
                    "a step of {h} from {t} ends at {}, not a finite time",
                    t + h
                ));
            }
            if let Some(stop) = inst.layer.stop_time {
                if t + h > stop + time_tolerance(stop) {
                    return Err(format!(
                        "a step of {h} from {t} ends at {} after the stop time {stop}",
                        t + h
                    ));
                }
            }
            inst.model
                .do_step(t, h)
                .map_err(|e| format!("step from t = {t} with h = {h} failed: {e}"))?;
            inst.layer.time = t + h;
            inst.logger
                .event(|| format!("fmi2DoStep: t = {t}, h = {h}"));
            Ok(())
        })
    }
}

/// `fmi2CancelStep`: never legal (it needs `stepInProgress`, which is never entered).
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn cancel_step<M: CoSimModel>(c: ffi::fmi2Component) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::CancelStep, |_| {
            Err("not supported: fmi2DoStep is synchronous and never returns fmi2Pending".into())
        })
    }
}

/// The C name of a status kind.
fn kind_name(kind: ffi::fmi2StatusKind) -> String {
    match kind {
        ffi::fmi2DoStepStatus => "fmi2DoStepStatus".into(),
        ffi::fmi2PendingStatus => "fmi2PendingStatus".into(),
        ffi::fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime".into(),
        ffi::fmi2Terminated => "fmi2Terminated".into(),
        other => format!("invalid status kind {other}"),
    }
}

/// The `fmi2Discard` answer for a status kind without an answer here.
#[cold]
fn unsupported(kind: ffi::fmi2StatusKind) -> Answer {
    Answer::Discard(format!(
        "{} is not supported here (fmi2DoStep is synchronous and never returns fmi2Pending or fmi2Discard)",
        kind_name(kind)
    ))
}

/// `fmi2GetStatus`: no kind is supported (no asynchronous steps): `fmi2Discard`.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn get_status<M: CoSimModel>(
    c: ffi::fmi2Component,
    kind: ffi::fmi2StatusKind,
    value: *mut ffi::fmi2Status,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance_status::<M, _>(c, Function::GetStatus, |_| {
            out_pointer(value, "value")?;
            Ok(unsupported(kind))
        })
    }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the FMU's current time (s); other
/// kinds `fmi2Discard`.
///
/// # Safety
/// `value` must be NULL or writable.
pub unsafe fn get_real_status<M: CoSimModel>(
    c: ffi::fmi2Component,
    kind: ffi::fmi2StatusKind,
    value: *mut ffi::fmi2Real,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance_status::<M, _>(c, Function::GetRealStatus, |inst| {
            out_pointer(value, "value")?;
            if kind != ffi::fmi2LastSuccessfulTime {
                return Ok(unsupported(kind));
            }
            *value = inst.layer.time;
            Ok(Answer::Ok)
        })
    }
}

/// `fmi2GetIntegerStatus`: no integer status kind exists: `fmi2Discard`.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn get_integer_status<M: CoSimModel>(
    c: ffi::fmi2Component,
    kind: ffi::fmi2StatusKind,
    value: *mut ffi::fmi2Integer,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance_status::<M, _>(c, Function::GetIntegerStatus, |_| {
            out_pointer(value, "value")?;
            Ok(unsupported(kind))
        })
    }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is always `fmi2False` (the model never
/// asks to end the simulation); other kinds `fmi2Discard`.
///
/// # Safety
/// `value` must be NULL or writable.
pub unsafe fn get_boolean_status<M: CoSimModel>(
    c: ffi::fmi2Component,
    kind: ffi::fmi2StatusKind,
    value: *mut ffi::fmi2Boolean,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance_status::<M, _>(c, Function::GetBooleanStatus, |_| {
            out_pointer(value, "value")?;
            if kind != ffi::fmi2Terminated {
                return Ok(unsupported(kind));
            }
            *value = ffi::fmi2False;
            Ok(Answer::Ok)
        })
    }
}

/// `fmi2GetStringStatus`: `fmi2PendingStatus` needs asynchronous steps: `fmi2Discard`.
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn get_string_status<M: CoSimModel>(
    c: ffi::fmi2Component,
    kind: ffi::fmi2StatusKind,
    value: *mut ffi::fmi2String,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance_status::<M, _>(c, Function::GetStringStatus, |_| {
            out_pointer(value, "value")?;
            Ok(unsupported(kind))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerance_is_relative_above_one() {
        assert_eq!(time_tolerance(0.0), 1e-9);
        assert_eq!(time_tolerance(-0.5), 1e-9);
        assert!((time_tolerance(1000.0) - 1e-6).abs() < 1e-20);
    }

    #[test]
    fn kind_names() {
        assert_eq!(kind_name(ffi::fmi2Terminated), "fmi2Terminated");
        assert_eq!(kind_name(17), "invalid status kind 17");
    }
}
