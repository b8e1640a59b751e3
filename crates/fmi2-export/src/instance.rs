//! One FMU instance: the model, its start-value copy for `fmi2Reset`, the layer state,
//! the logger and the variable table. The `fmi2Component` handed to the master is a
//! pointer to a boxed [`Instance`].

use std::any::TypeId;
use std::collections::HashSet;
use std::ffi::c_void;
use std::path::PathBuf;

use crate::checks::VariableTable;
use crate::ffi;
use crate::fmu_state::{FmuState, LayerState};
use crate::logger::{Logger, Status};
use crate::model::CoSimModel;
use crate::state_machine::{Function, MachineState};

const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"fmi2inst");

/// A byte whose address is this library's own: an instance made by another loaded
/// copy of the layer (another FMU's binary) carries another address.
static THIS_BINARY: u8 = 0;

/// Who made an instance: this binary, for model type `M`. Checked on every call
/// without calling `M::interface()` (a look-up per call on the hot path).
#[repr(C)]
#[derive(Clone, Copy)]
struct Maker {
    /// `&THIS_BINARY` of the binary that made the instance.
    binary: *const u8,
    /// The model type.
    model: TypeId,
}

impl Maker {
    #[inline]
    fn of<M: 'static>() -> Maker {
        Maker {
            binary: &THIS_BINARY,
            model: TypeId::of::<M>(),
        }
    }
}

/// An FMU instance of model `M`.
#[repr(C)]
pub struct Instance<M: CoSimModel> {
    /// [`INSTANCE_MAGIC`] while alive.
    magic: u64,
    /// This binary and `M`, checked together with `magic`.
    maker: Maker,
    /// The model as it evolves.
    pub model: M,
    /// The model right after `CoSimModel::instantiate` (start values), for `fmi2Reset`.
    pub initial_model: M,
    /// State machine state, time, start and stop time.
    pub layer: LayerState,
    /// This instance's logger.
    pub logger: Logger,
    /// Checked view of `M::interface()`.
    pub table: VariableTable,
    /// `instanceName` as given (lossily UTF-8).
    pub instance_name: String,
    /// `fmuGUID` as given (lossily UTF-8).
    pub guid: String,
    /// Decoded `fmuResourceLocation`.
    pub resource_dir: Option<PathBuf>,
    /// The callbacks given to `fmi2Instantiate`, copied.
    pub callbacks: ffi::fmi2CallbackFunctions,
    /// Addresses of the FMU states this instance allocated (`fmi2GetFMUstate`,
    /// `fmi2DeSerializeFMUstate`) and not yet freed. A state pointer is used only if
    /// it is in this set (so a freed or foreign pointer is never read), and
    /// `fmi2FreeInstance` frees what the master did not.
    states: HashSet<usize>,
}

impl<M: CoSimModel> Instance<M> {
    /// A new instance in state `instantiated`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: M,
        logger: Logger,
        table: VariableTable,
        instance_name: String,
        guid: String,
        resource_dir: Option<PathBuf>,
        callbacks: ffi::fmi2CallbackFunctions,
    ) -> Instance<M> {
        Instance {
            magic: INSTANCE_MAGIC,
            maker: Maker::of::<M>(),
            initial_model: model.clone(),
            model,
            layer: LayerState::instantiated(),
            logger,
            table,
            instance_name,
            guid,
            resource_dir,
            callbacks,
            states: HashSet::new(),
        }
    }

    /// Move to the heap and return the `fmi2Component`.
    pub fn into_raw(self) -> ffi::fmi2Component {
        Box::into_raw(Box::new(self)).cast::<c_void>()
    }

    /// The instance behind `c`, if it is a live instance of `M`.
    ///
    /// # Safety
    /// `c` must be null or a pointer to at least 8 readable bytes, 16 if they hold
    /// [`INSTANCE_MAGIC`] and 32 if the next 8 hold this binary's address; if the check
    /// passes it must be a live pointer returned by [`Instance::into_raw`] that no
    /// other thread uses at the same time (the FMI standard requires this).
    #[inline]
    pub unsafe fn from_raw<'a>(c: ffi::fmi2Component) -> Option<&'a mut Instance<M>> {
        let inst = c.cast::<Instance<M>>();
        if inst.is_null() || !inst.is_aligned() {
            return None;
        }
        // SAFETY: per the contract, each field is read only once the fields before it
        // have matched (repr(C): magic, then the binary, then the model type), so an
        // instance of another binary (another layout, perhaps) is never read past its
        // first 16 bytes, which hold plain integers in every version of this layer.
        let ours = unsafe {
            std::ptr::addr_of!((*inst).magic).read() == INSTANCE_MAGIC
                && std::ptr::addr_of!((*inst).maker.binary).read() == &raw const THIS_BINARY
                && std::ptr::addr_of!((*inst).maker.model).read() == TypeId::of::<M>()
        };
        if !ours {
            return None;
        }
        // SAFETY: magic, binary and model type match: a live instance of `M`.
        Some(unsafe { &mut *inst })
    }

    /// Free an instance made by [`Instance::into_raw`], with every FMU state it
    /// still owns.
    ///
    /// # Safety
    /// `inst` must come from [`Instance::from_raw`] and not be used afterwards.
    pub unsafe fn free(inst: &mut Instance<M>) {
        for address in std::mem::take(&mut inst.states) {
            // SAFETY: every address in the set came from `FmuState::into_raw` and has
            // not been freed (freeing removes it from the set).
            unsafe { FmuState::<M>::free_raw(address as *mut c_void) };
        }
        inst.magic = 0;
        // SAFETY: allocated by `into_raw` as a Box.
        drop(unsafe { Box::from_raw(inst as *mut Instance<M>) });
    }

    /// Hand a new FMU state to the master: move it to the heap, remember that this
    /// instance owns it, return the `fmi2FMUstate`.
    pub fn adopt_state(&mut self, state: FmuState<M>) -> ffi::fmi2FMUstate {
        let ptr = state.into_raw();
        self.states.insert(ptr as usize);
        ptr
    }

    /// The state behind `ptr` if this instance allocated it and has not freed it.
    // Safe to call with any pointer: it is dereferenced only when it is one of this
    // instance's live states (the set `states`), which clippy's lint cannot see.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn owned_state<'a>(&self, ptr: ffi::fmi2FMUstate) -> Option<&'a mut FmuState<M>> {
        if ptr.is_null() || !self.states.contains(&(ptr as usize)) {
            return None;
        }
        // SAFETY: the address is one of this instance's live states (see `states`);
        // `from_raw` re-checks magic and interface.
        unsafe { FmuState::<M>::from_raw(ptr, M::interface()) }
    }

    /// Free a state this instance owns (see [`Instance::owned_state`]); `false` if it
    /// does not own `ptr`.
    // Safe to call with any pointer, as `owned_state`: freed only when it is a live state
    // of this instance.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn free_state(&mut self, ptr: ffi::fmi2FMUstate) -> bool {
        if !self.states.remove(&(ptr as usize)) {
            return false;
        }
        // SAFETY: the address was a live state of this instance, now removed from the set.
        unsafe { FmuState::<M>::free_raw(ptr) };
        true
    }

    /// Number of FMU states this instance owns.
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// The model identifier of `M`.
    pub fn model_identifier(&self) -> &'static str {
        &self.table.interface().model_identifier
    }

    /// Enter `state`, logging the change when `logEvents` is on.
    pub fn enter(&mut self, state: MachineState) {
        let before = self.layer.machine;
        self.layer.machine = state;
        if before != state {
            self.logger.event(|| format!("state {before} -> {state}"));
        }
    }

    /// Log `"<function>: <message>"` as an error, enter the `error` state (unless
    /// `fatal`) and return `fmi2Error`.
    #[cold]
    pub fn fail(&mut self, function: Function, message: &str) -> ffi::fmi2Status {
        self.logger
            .error(&format!("{}: {message}", function.name()));
        self.enter_error();
        ffi::fmi2Error
    }

    /// Log `"<function>: <message>"` under `logStatusDiscard` and return `fmi2Discard`;
    /// the state does not change (the call could not answer, the instance is unharmed).
    #[cold]
    pub fn discard(&mut self, function: Function, message: &str) -> ffi::fmi2Status {
        self.logger.log(
            Status::Discard,
            Status::Discard.category(),
            &format!("{}: {message}", function.name()),
        );
        ffi::fmi2Discard
    }

    /// Log an illegal call sequence (the message from [`Function::check`]), enter
    /// the `error` state (unless `fatal`) and return `fmi2Error`.
    #[cold]
    pub fn illegal_call(&mut self, message: &str) -> ffi::fmi2Status {
        self.logger.error(message);
        self.enter_error();
        ffi::fmi2Error
    }

    /// Log a panic of the model (or the layer) in `function`, enter `fatal`, return `fmi2Fatal`.
    #[cold]
    pub fn panicked(&mut self, function: Function, message: &str) -> ffi::fmi2Status {
        self.logger.log(
            Status::Fatal,
            Status::Fatal.category(),
            &format!(
                "{}: internal error (panic): {message}; the instance cannot be used any more",
                function.name()
            ),
        );
        self.enter(MachineState::Fatal);
        ffi::fmi2Fatal
    }

    fn enter_error(&mut self) {
        if self.layer.machine != MachineState::Fatal {
            self.enter(MachineState::Error);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::empty::Empty;
    use crate::CoSimModel;

    fn empty_instance() -> ffi::fmi2Component {
        let callbacks = ffi::fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        Instance::new(
            Empty::default(),
            Logger::new(None, std::ptr::null_mut(), c"i", false),
            VariableTable::new(Empty::interface()).unwrap(),
            "i".into(),
            crate::empty::GUID.into(),
            None,
            callbacks,
        )
        .into_raw()
    }

    #[test]
    fn an_instance_is_found_only_by_its_own_model_type_and_binary() {
        let c = empty_instance();
        unsafe {
            assert!(Instance::<Empty>::from_raw(std::ptr::null_mut()).is_none());
            let inst = Instance::<Empty>::from_raw(c).expect("its own instance");
            // Made for another model type of this binary, or by another binary.
            inst.maker.model = TypeId::of::<u32>();
            assert!(Instance::<Empty>::from_raw(c).is_none());
            (*c.cast::<Instance<Empty>>()).maker = Maker {
                binary: std::ptr::null(),
                ..Maker::of::<Empty>()
            };
            assert!(Instance::<Empty>::from_raw(c).is_none());
            (*c.cast::<Instance<Empty>>()).maker = Maker::of::<Empty>();
            let inst = Instance::<Empty>::from_raw(c).expect("its own instance again");
            Instance::free(inst);
        }
    }
}
