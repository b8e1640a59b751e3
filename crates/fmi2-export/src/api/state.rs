//! `fmi2GetFMUstate`, `fmi2SetFMUstate`, `fmi2FreeFMUstate` and (de)serialisation.
//! The byte format is described in [`crate::fmu_state`].
//!
//! Ownership: every FMU state belongs to the instance that allocated it (see
//! [`Instance::adopt_state`]); only that instance accepts it, and `fmi2FreeInstance`
//! frees the states the master did not free.

use super::{out_pointer, slice, slice_mut, with_instance};
use crate::ffi;
use crate::fmu_state::{self, FmuState};
use crate::instance::Instance;
use crate::model::CoSimModel;
use crate::state_machine::Function;

/// The state behind `state`, or an `Err` naming the argument. Only states this
/// instance allocated and has not freed are accepted; the pointer is not read
/// otherwise (a freed, foreign or garbage pointer is refused without touching it).
fn checked_state<'a, M: CoSimModel>(
    inst: &Instance<M>,
    state: ffi::fmi2FMUstate,
    what: &str,
) -> Result<&'a mut FmuState<M>, String> {
    if state.is_null() {
        return Err(format!("argument {what} must not be NULL"));
    }
    inst.owned_state(state).ok_or_else(|| {
        format!(
            "argument {what} is not an FMU state of this FMU instance (or was freed)"
        )
    })
}

/// The image of `state`, computed once and cached.
fn image<'a, M: CoSimModel>(inst: &Instance<M>, state: &'a mut FmuState<M>) -> &'a [u8] {
    let FmuState {
        layer,
        model,
        image,
        ..
    } = state;
    image.get_or_insert_with(|| {
        let payload = model.serialize_state();
        fmu_state::serialize(inst.model_identifier(), &inst.guid, layer, &payload)
    })
}

/// `fmi2GetFMUstate`: store the instance's state in a new FMU state, or overwrite
/// `*state` if it already points to one.
///
/// # Safety
/// `state` must be NULL or point to NULL or to a state of this FMU.
pub unsafe fn get_fmu_state<M: CoSimModel>(
    c: ffi::fmi2Component,
    state: *mut ffi::fmi2FMUstate,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::GetFmuState, |inst| {
            out_pointer(state, "FMUstate")?;
            if (*state).is_null() {
                let new = FmuState::new(M::interface(), inst.layer, inst.model.clone());
                *state = inst.adopt_state(new);
            } else {
                let s = checked_state::<M>(inst, *state, "*FMUstate")?;
                s.model.clone_from(&inst.model);
                s.layer = inst.layer;
                s.image = None;
            }
            Ok(())
        })
    }
}

/// `fmi2SetFMUstate`: restore model and layer state (machine state, time, start and
/// stop time) from `state`.
///
/// # Safety
/// `state` must be NULL or a state of this FMU.
pub unsafe fn set_fmu_state<M: CoSimModel>(
    c: ffi::fmi2Component,
    state: ffi::fmi2FMUstate,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::SetFmuState, |inst| {
            let s = checked_state::<M>(inst, state, "FMUstate")?;
            inst.model.clone_from(&s.model);
            inst.layer.time = s.layer.time;
            inst.layer.start_time = s.layer.start_time;
            inst.layer.stop_time = s.layer.stop_time;
            inst.enter(s.layer.machine);
            Ok(())
        })
    }
}

/// `fmi2FreeFMUstate`: free `*state` and set it to NULL. `state` NULL or `*state`
/// NULL is ignored (FMI 2.0 §2.1.8: "If a null pointer is provided, the call is
/// ignored"); a pointer this instance does not own is an error.
///
/// # Safety
/// `state` must be NULL or point to a readable and writable `fmi2FMUstate`.
pub unsafe fn free_fmu_state<M: CoSimModel>(
    c: ffi::fmi2Component,
    state: *mut ffi::fmi2FMUstate,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::FreeFmuState, |inst| {
            if state.is_null() {
                return Ok(());
            }
            out_pointer(state, "FMUstate")?;
            if (*state).is_null() {
                return Ok(());
            }
            checked_state::<M>(inst, *state, "*FMUstate")?;
            inst.free_state(*state);
            *state = std::ptr::null_mut();
            Ok(())
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `state` must be NULL or a state of this FMU; `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: CoSimModel>(
    c: ffi::fmi2Component,
    state: ffi::fmi2FMUstate,
    size: *mut usize,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::SerializedFmuStateSize, |inst| {
            let s = checked_state::<M>(inst, state, "FMUstate")?;
            out_pointer(size, "size")?;
            *size = image(inst, s).len();
            Ok(())
        })
    }
}

/// `fmi2SerializeFMUstate`: `size` must be the value of `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `state` must be NULL or a state of this FMU; `serialized_state` NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: CoSimModel>(
    c: ffi::fmi2Component,
    state: ffi::fmi2FMUstate,
    serialized_state: *mut ffi::fmi2Byte,
    size: usize,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::SerializeFmuState, |inst| {
            let s = checked_state::<M>(inst, state, "FMUstate")?;
            let bytes = image(inst, s);
            if size != bytes.len() {
                return Err(format!(
                    "argument size = {size}, but the state has {} bytes (see fmi2SerializedFMUstateSize)",
                    bytes.len()
                ));
            }
            let out = slice_mut(serialized_state.cast::<u8>(), size, "serializedState")?;
            out.copy_from_slice(bytes);
            Ok(())
        })
    }
}

/// `fmi2DeSerializeFMUstate`: check the image (see [`fmu_state::deserialize`]), let
/// the model read its payload, and store the result in `*state` (a new state, or the
/// one `*state` already points to).
///
/// # Safety
/// `serialized_state` must be NULL or `size` readable bytes; `state` NULL or point to
/// NULL or to a state of this FMU.
pub unsafe fn de_serialize_fmu_state<M: CoSimModel>(
    c: ffi::fmi2Component,
    serialized_state: *const ffi::fmi2Byte,
    size: usize,
    state: *mut ffi::fmi2FMUstate,
) -> ffi::fmi2Status {
    // SAFETY: per the contract.
    unsafe {
        with_instance::<M, _>(c, Function::DeSerializeFmuState, |inst| {
            let bytes = slice(serialized_state.cast::<u8>(), size, "serializedState")?;
            out_pointer(state, "FMUstate")?;
            let decoded = fmu_state::deserialize(bytes, inst.model_identifier(), &inst.guid)?;
            let mut model = inst.initial_model.clone();
            model
                .deserialize_state(decoded.payload)
                .map_err(|e| format!("the model rejected the serialized state: {e}"))?;
            if (*state).is_null() {
                *state = inst.adopt_state(FmuState::new(M::interface(), decoded.layer, model));
            } else {
                let s = checked_state::<M>(inst, *state, "*FMUstate")?;
                s.model = model;
                s.layer = decoded.layer;
                s.image = None;
            }
            Ok(())
        })
    }
}
