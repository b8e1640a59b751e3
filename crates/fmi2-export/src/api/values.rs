//! `fmi2Get*` / `fmi2Set*`. All variables of this layer are `Real`: the Integer,
//! Boolean and String functions accept only empty requests.

use super::{slice, slice_mut, with_instance};
use crate::checks::unknown_vr;
use crate::variables::VariableSpec;
use crate::ffi;
use crate::model::CoSimModel;
use crate::state_machine::Function;

/// `fmi2GetReal`. An unknown value reference is an error naming it, with nothing
/// written; a non-finite value (NaN, ±inf) is never returned with `fmi2OK`: it is an
/// error naming the variable (the values before it have been written).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn get_real<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *mut ffi::fmi2Real,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::GetReal, |inst| {
            let vrs = slice(vr, nvr, "vr")?;
            let out = slice_mut(value, nvr, "value")?;
            // Every value reference first (a loop of look-ups only), then the values.
            if let Some(&r) = vrs.iter().find(|&&r| inst.table.position(r).is_none()) {
                return Err(unknown_vr(r));
            }
            for (&r, v) in vrs.iter().zip(out.iter_mut()) {
                let value = inst.model.get_real(r);
                if !value.is_finite() {
                    return Err(non_finite(inst.table.variable(r)?, value));
                }
                *v = value;
            }
            Ok(())
        })
    }
}

/// `fmi2SetReal`, all or nothing: every value is checked first (known value
/// reference, settable in this state for its causality and variability, finite,
/// within min/max); only if all pass are they passed to the model, in order. If the
/// model refuses one (`CoSimModel::set_real` → `Err`), the model is restored to what
/// it was before the call. Any failure sets no value, puts the instance in the
/// `error` state and returns `fmi2Error` with a message naming the variable.
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn set_real<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *const ffi::fmi2Real,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::SetReal, |inst| {
            let vrs = slice(vr, nvr, "vr")?;
            let values = slice(value, nvr, "value")?;
            let state = inst.layer.machine;
            let can_fail = inst.table.check_sets(vrs, values, state)?;
            // A single value needs no copy: a refused `set_real` changes nothing.
            let backup = (can_fail && nvr > 1).then(|| inst.model.clone());
            for (&r, &v) in vrs.iter().zip(values) {
                if let Err(e) = inst.model.set_real(r, v) {
                    if let Some(backup) = backup {
                        inst.model = backup;
                    }
                    let name = &inst.table.variable(r)?.name;
                    return Err(format!("variable {name}: {e} (no value of this call was set)"));
                }
            }
            Ok(())
        })
    }
}

/// The message for a non-finite value of `var`.
#[cold]
fn non_finite(var: &VariableSpec, value: f64) -> String {
    format!(
        "variable {} has the non-finite value {value} (not defined at the current inputs and parameters); it is not returned",
        var.name
    )
}

/// The common body of the non-Real getters and setters: nothing to do for an empty
/// request, else the first value reference is unknown.
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
unsafe fn no_such_variables<M: CoSimModel, T>(
    c: ffi::fmi2Component,
    function: Function,
    type_name: &'static str,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *const T,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, function, |_| {
            let vrs = slice(vr, nvr, "vr")?;
            slice(value, nvr, "value")?;
            match vrs.first() {
                None => Ok(()),
                Some(&r) => Err(format!(
                    "{} (this FMU has no {type_name} variables)",
                    unknown_vr(r)
                )),
            }
        })
    }
}

/// `fmi2GetInteger` (no Integer variables: only `nvr = 0` succeeds).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn get_integer<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *mut ffi::fmi2Integer,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        no_such_variables::<M, _>(
            c,
            Function::GetInteger,
            "Integer",
            vr,
            nvr,
            value.cast_const(),
        )
    }
}

/// `fmi2GetBoolean` (no Boolean variables: only `nvr = 0` succeeds).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn get_boolean<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *mut ffi::fmi2Boolean,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        no_such_variables::<M, _>(
            c,
            Function::GetBoolean,
            "Boolean",
            vr,
            nvr,
            value.cast_const(),
        )
    }
}

/// `fmi2GetString` (no String variables: only `nvr = 0` succeeds).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn get_string<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *mut ffi::fmi2String,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        no_such_variables::<M, _>(
            c,
            Function::GetString,
            "String",
            vr,
            nvr,
            value.cast_const(),
        )
    }
}

/// `fmi2SetInteger` (no Integer variables: only `nvr = 0` succeeds).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn set_integer<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *const ffi::fmi2Integer,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe { no_such_variables::<M, _>(c, Function::SetInteger, "Integer", vr, nvr, value) }
}

/// `fmi2SetBoolean` (no Boolean variables: only `nvr = 0` succeeds).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn set_boolean<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *const ffi::fmi2Boolean,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe { no_such_variables::<M, _>(c, Function::SetBoolean, "Boolean", vr, nvr, value) }
}

/// `fmi2SetString` (no String variables: only `nvr = 0` succeeds).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL, which is reported).
pub unsafe fn set_string<M: CoSimModel>(
    c: ffi::fmi2Component,
    vr: *const ffi::fmi2ValueReference,
    nvr: usize,
    value: *const ffi::fmi2String,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe { no_such_variables::<M, _>(c, Function::SetString, "String", vr, nvr, value) }
}
