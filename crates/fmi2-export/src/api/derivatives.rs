//! `fmi2GetDirectionalDerivative` and the (unsupported) input/output derivative functions.

use super::{slice, slice_mut, with_instance};
use crate::ffi;
use crate::model::CoSimModel;
use crate::state_machine::Function;

/// `fmi2GetDirectionalDerivative`: `dv_unknown[i] = Σ_j ∂unknown_i/∂known_j · dv_known[j]`
/// with the partial derivatives from `CoSimModel::directional_derivative`. Unknowns
/// must be outputs, knowns inputs, and the seed `dv_known` finite. A non-finite result
/// is never returned: it is an error naming the unknown.
///
/// # Safety
/// The arrays must be valid for their lengths (`n_unknown` for `v_unknown_ref` and
/// `dv_unknown`, `n_known` for `v_known_ref` and `dv_known`), or NULL (reported).
pub unsafe fn get_directional_derivative<M: CoSimModel>(
    c: ffi::fmi2Component,
    v_unknown_ref: *const ffi::fmi2ValueReference,
    n_unknown: usize,
    v_known_ref: *const ffi::fmi2ValueReference,
    n_known: usize,
    dv_known: *const ffi::fmi2Real,
    dv_unknown: *mut ffi::fmi2Real,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::GetDirectionalDerivative, |inst| {
            let unknowns = slice(v_unknown_ref, n_unknown, "vUnknown_ref")?;
            let knowns = slice(v_known_ref, n_known, "vKnown_ref")?;
            let seed = slice(dv_known, n_known, "dvKnown")?;
            let out = slice_mut(dv_unknown, n_unknown, "dvUnknown")?;
            for &k in knowns {
                inst.table.check_input(k)?;
            }
            for (&k, &d) in knowns.iter().zip(seed) {
                if !d.is_finite() {
                    let name = &inst.table.variable(k)?.name;
                    return Err(format!("dvKnown for {name} is {d}, not a finite number"));
                }
            }
            for (&u, o) in unknowns.iter().zip(out.iter_mut()) {
                let unknown = inst.table.check_output(u)?;
                let mut sum = 0.0;
                for (&k, &d) in knowns.iter().zip(seed) {
                    let partial = inst.model.directional_derivative(u, k).map_err(|e| {
                        let known = inst
                            .table
                            .variable(k)
                            .map(|v| v.name.as_str())
                            .unwrap_or("?");
                        format!("d{}/d{known}: {e}", unknown.name)
                    })?;
                    sum += partial * d;
                }
                if !sum.is_finite() {
                    return Err(format!(
                        "the directional derivative of {} is {sum}, not a finite number (not defined at this point)",
                        unknown.name
                    ));
                }
                *o = sum;
            }
            Ok(())
        })
    }
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs = false`).
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn set_real_input_derivatives<M: CoSimModel>(
    c: ffi::fmi2Component,
    _vr: *const ffi::fmi2ValueReference,
    _nvr: usize,
    _order: *const ffi::fmi2Integer,
    _value: *const ffi::fmi2Real,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::SetRealInputDerivatives, |_| {
            Err("not supported: this FMU cannot interpolate inputs (canInterpolateInputs=\"false\")".into())
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder = 0`).
///
/// # Safety
/// `c` must be NULL or a live component of this FMU.
pub unsafe fn get_real_output_derivatives<M: CoSimModel>(
    c: ffi::fmi2Component,
    _vr: *const ffi::fmi2ValueReference,
    _nvr: usize,
    _order: *const ffi::fmi2Integer,
    _value: *mut ffi::fmi2Real,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::GetRealOutputDerivatives, |_| {
            Err("not supported: this FMU provides no output derivatives (maxOutputDerivativeOrder=\"0\")".into())
        })
    }
}
