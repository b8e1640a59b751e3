//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.x, section 4.2.4): the states
//! of an instance and, for every function, the set of states it may be called in.
//!
//! The masks follow the standard's table (as the Reference FMUs do). Two deliberate
//! extensions: `fmi2FreeInstance` and `fmi2FreeFMUstate` are also accepted in the
//! `fatal` state, so that a master can still release memory.
//!
//! `stepInProgress` and `stepCanceled` are part of the table but never entered:
//! `fmi2DoStep` of this layer is synchronous and never returns `fmi2Pending`.
//! `stepFailed` is entered only when restoring an FMU state taken in it.

use crate::variables::{Causality, Variability};

/// The state of one instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum MachineState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 0,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1,
    /// Initialised; after a successful `fmi2DoStep`.
    StepComplete = 2,
    /// An asynchronous `fmi2DoStep` is running (never entered by this layer).
    StepInProgress = 3,
    /// `fmi2DoStep` returned `fmi2Discard`.
    StepFailed = 4,
    /// `fmi2CancelStep` was called (never entered by this layer).
    StepCanceled = 5,
    /// After `fmi2Terminate`.
    Terminated = 6,
    /// A function returned `fmi2Error`.
    Error = 7,
    /// A function returned `fmi2Fatal` (e.g. the model panicked).
    Fatal = 8,
}

impl MachineState {
    /// Every state, in code order.
    pub const ALL: [MachineState; 9] = [
        MachineState::Instantiated,
        MachineState::InitializationMode,
        MachineState::StepComplete,
        MachineState::StepInProgress,
        MachineState::StepFailed,
        MachineState::StepCanceled,
        MachineState::Terminated,
        MachineState::Error,
        MachineState::Fatal,
    ];

    /// The state's bit in a [`StateMask`].
    pub const fn bit(self) -> u16 {
        1 << self as u8
    }

    /// Name as used in the standard and in log messages (`stepComplete`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "instantiated",
            MachineState::InitializationMode => "initializationMode",
            MachineState::StepComplete => "stepComplete",
            MachineState::StepInProgress => "stepInProgress",
            MachineState::StepFailed => "stepFailed",
            MachineState::StepCanceled => "stepCanceled",
            MachineState::Terminated => "terminated",
            MachineState::Error => "error",
            MachineState::Fatal => "fatal",
        }
    }

    /// The stable one-byte code used in serialised FMU states.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The state with code `code`, if any.
    pub fn from_code(code: u8) -> Option<MachineState> {
        MachineState::ALL.get(usize::from(code)).copied()
    }
}

impl std::fmt::Display for MachineState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of [`MachineState`]s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateMask(u16);

impl StateMask {
    /// No state.
    pub const NONE: StateMask = StateMask(0);

    /// The set of `states`.
    pub const fn of(states: &[MachineState]) -> StateMask {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        StateMask(bits)
    }

    /// Union of two sets.
    pub const fn union(self, other: StateMask) -> StateMask {
        StateMask(self.0 | other.0)
    }

    /// Whether `state` is in the set.
    #[inline]
    pub const fn contains(self, state: MachineState) -> bool {
        self.0 & state.bit() != 0
    }
}

use MachineState as S;

const INSTANTIATED: StateMask = StateMask::of(&[S::Instantiated]);
/// instantiated .. terminated and error, without stepInProgress (free, reset, FMU state).
const ALL_BUT_IN_PROGRESS: StateMask = StateMask::of(&[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);
/// Where values may be read (the standard's `fmi2GetReal` column).
const GETTABLE: StateMask = StateMask::of(&[
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);
const SETTABLE: StateMask =
    StateMask::of(&[S::Instantiated, S::InitializationMode, S::StepComplete]);
const STATUS: StateMask = StateMask::of(&[
    S::StepComplete,
    S::StepInProgress,
    S::StepFailed,
    S::Terminated,
]);
const FATAL: StateMask = StateMask::of(&[S::Fatal]);

/// The instance functions of the FMI 2.0 CS interface (those taking an `fmi2Component`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Function {
    /// `fmi2SetDebugLogging`
    SetDebugLogging,
    /// `fmi2FreeInstance`
    FreeInstance,
    /// `fmi2SetupExperiment`
    SetupExperiment,
    /// `fmi2EnterInitializationMode`
    EnterInitializationMode,
    /// `fmi2ExitInitializationMode`
    ExitInitializationMode,
    /// `fmi2Terminate`
    Terminate,
    /// `fmi2Reset`
    Reset,
    /// `fmi2GetReal`
    GetReal,
    /// `fmi2GetInteger`
    GetInteger,
    /// `fmi2GetBoolean`
    GetBoolean,
    /// `fmi2GetString`
    GetString,
    /// `fmi2SetReal`
    SetReal,
    /// `fmi2SetInteger`
    SetInteger,
    /// `fmi2SetBoolean`
    SetBoolean,
    /// `fmi2SetString`
    SetString,
    /// `fmi2GetFMUstate`
    GetFmuState,
    /// `fmi2SetFMUstate`
    SetFmuState,
    /// `fmi2FreeFMUstate`
    FreeFmuState,
    /// `fmi2SerializedFMUstateSize`
    SerializedFmuStateSize,
    /// `fmi2SerializeFMUstate`
    SerializeFmuState,
    /// `fmi2DeSerializeFMUstate`
    DeSerializeFmuState,
    /// `fmi2GetDirectionalDerivative`
    GetDirectionalDerivative,
    /// `fmi2SetRealInputDerivatives`
    SetRealInputDerivatives,
    /// `fmi2GetRealOutputDerivatives`
    GetRealOutputDerivatives,
    /// `fmi2DoStep`
    DoStep,
    /// `fmi2CancelStep`
    CancelStep,
    /// `fmi2GetStatus`
    GetStatus,
    /// `fmi2GetRealStatus`
    GetRealStatus,
    /// `fmi2GetIntegerStatus`
    GetIntegerStatus,
    /// `fmi2GetBooleanStatus`
    GetBooleanStatus,
    /// `fmi2GetStringStatus`
    GetStringStatus,
}

impl Function {
    /// Every instance function.
    pub const ALL: [Function; 31] = [
        Function::SetDebugLogging,
        Function::FreeInstance,
        Function::SetupExperiment,
        Function::EnterInitializationMode,
        Function::ExitInitializationMode,
        Function::Terminate,
        Function::Reset,
        Function::GetReal,
        Function::GetInteger,
        Function::GetBoolean,
        Function::GetString,
        Function::SetReal,
        Function::SetInteger,
        Function::SetBoolean,
        Function::SetString,
        Function::GetFmuState,
        Function::SetFmuState,
        Function::FreeFmuState,
        Function::SerializedFmuStateSize,
        Function::SerializeFmuState,
        Function::DeSerializeFmuState,
        Function::GetDirectionalDerivative,
        Function::SetRealInputDerivatives,
        Function::GetRealOutputDerivatives,
        Function::DoStep,
        Function::CancelStep,
        Function::GetStatus,
        Function::GetRealStatus,
        Function::GetIntegerStatus,
        Function::GetBooleanStatus,
        Function::GetStringStatus,
    ];

    /// The C name, e.g. `fmi2DoStep`.
    pub const fn name(self) -> &'static str {
        match self {
            Function::SetDebugLogging => "fmi2SetDebugLogging",
            Function::FreeInstance => "fmi2FreeInstance",
            Function::SetupExperiment => "fmi2SetupExperiment",
            Function::EnterInitializationMode => "fmi2EnterInitializationMode",
            Function::ExitInitializationMode => "fmi2ExitInitializationMode",
            Function::Terminate => "fmi2Terminate",
            Function::Reset => "fmi2Reset",
            Function::GetReal => "fmi2GetReal",
            Function::GetInteger => "fmi2GetInteger",
            Function::GetBoolean => "fmi2GetBoolean",
            Function::GetString => "fmi2GetString",
            Function::SetReal => "fmi2SetReal",
            Function::SetInteger => "fmi2SetInteger",
            Function::SetBoolean => "fmi2SetBoolean",
            Function::SetString => "fmi2SetString",
            Function::GetFmuState => "fmi2GetFMUstate",
            Function::SetFmuState => "fmi2SetFMUstate",
            Function::FreeFmuState => "fmi2FreeFMUstate",
            Function::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Function::SerializeFmuState => "fmi2SerializeFMUstate",
            Function::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Function::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Function::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Function::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Function::DoStep => "fmi2DoStep",
            Function::CancelStep => "fmi2CancelStep",
            Function::GetStatus => "fmi2GetStatus",
            Function::GetRealStatus => "fmi2GetRealStatus",
            Function::GetIntegerStatus => "fmi2GetIntegerStatus",
            Function::GetBooleanStatus => "fmi2GetBooleanStatus",
            Function::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the function may be called. Inline, so that a call with a
    /// known function (every entry point's) is a constant mask.
    #[inline]
    pub const fn allowed_states(self) -> StateMask {
        match self {
            Function::SetDebugLogging => StateMask::of(&[
                S::Instantiated,
                S::InitializationMode,
                S::StepComplete,
                S::StepInProgress,
                S::StepFailed,
                S::StepCanceled,
                S::Terminated,
                S::Error,
            ]),
            Function::FreeInstance | Function::FreeFmuState => ALL_BUT_IN_PROGRESS.union(FATAL),
            Function::SetupExperiment | Function::EnterInitializationMode => INSTANTIATED,
            Function::ExitInitializationMode => StateMask::of(&[S::InitializationMode]),
            Function::Terminate => StateMask::of(&[S::StepComplete, S::StepFailed]),
            Function::Reset
            | Function::GetFmuState
            | Function::SetFmuState
            | Function::SerializedFmuStateSize
            | Function::SerializeFmuState
            | Function::DeSerializeFmuState => ALL_BUT_IN_PROGRESS,
            Function::GetReal
            | Function::GetInteger
            | Function::GetBoolean
            | Function::GetString
            | Function::GetDirectionalDerivative => GETTABLE,
            Function::SetReal
            | Function::SetInteger
            | Function::SetBoolean
            | Function::SetString
            | Function::SetRealInputDerivatives => SETTABLE,
            Function::GetRealOutputDerivatives => StateMask::of(&[
                S::StepComplete,
                S::StepFailed,
                S::StepCanceled,
                S::Terminated,
                S::Error,
            ]),
            Function::DoStep => StateMask::of(&[S::StepComplete]),
            Function::CancelStep => StateMask::of(&[S::StepInProgress]),
            Function::GetStatus
            | Function::GetRealStatus
            | Function::GetIntegerStatus
            | Function::GetBooleanStatus
            | Function::GetStringStatus => STATUS,
        }
    }

    /// `Ok` if the function may be called in `state`, else the message
    /// `"fmi2X must not be called in state Y"`.
    #[inline]
    pub fn check(self, state: MachineState) -> Result<(), String> {
        if self.allowed_states().contains(state) {
            Ok(())
        } else {
            Err(self.illegal_in(state))
        }
    }

    /// The message of [`Function::check`] for a call in `state`, out of line.
    #[cold]
    #[inline(never)]
    fn illegal_in(self, state: MachineState) -> String {
        format!(
            "{} must not be called in state {}",
            self.name(),
            state.name()
        )
    }
}

/// The states in which `fmi2SetReal` may set a variable of this causality and
/// variability: inputs in instantiated, initializationMode and stepComplete; fixed
/// parameters in instantiated and initializationMode; tunable parameters also in
/// stepComplete; constants, outputs, calculated parameters and locals never.
pub const fn settable_states(causality: Causality, variability: Variability) -> StateMask {
    match (causality, variability) {
        (_, Variability::Constant) => StateMask::NONE,
        (Causality::Input, _) => SETTABLE,
        (Causality::Parameter, Variability::Tunable) => SETTABLE,
        (Causality::Parameter, _) => StateMask::of(&[S::Instantiated, S::InitializationMode]),
        (Causality::Output | Causality::CalculatedParameter | Causality::Local, _) => {
            StateMask::NONE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn allowed(f: Function) -> Vec<&'static str> {
        MachineState::ALL
            .iter()
            .filter(|s| f.allowed_states().contains(**s))
            .map(|s| s.name())
            .collect()
    }

    #[test]
    fn codes_round_trip() {
        for s in MachineState::ALL {
            assert_eq!(MachineState::from_code(s.code()), Some(s));
        }
        assert_eq!(MachineState::from_code(9), None);
        assert_eq!(MachineState::from_code(255), None);
    }

    #[test]
    fn masks_follow_the_standard_table() {
        assert_eq!(allowed(Function::SetupExperiment), ["instantiated"]);
        assert_eq!(allowed(Function::EnterInitializationMode), ["instantiated"]);
        assert_eq!(
            allowed(Function::ExitInitializationMode),
            ["initializationMode"]
        );
        assert_eq!(allowed(Function::DoStep), ["stepComplete"]);
        assert_eq!(allowed(Function::CancelStep), ["stepInProgress"]);
        assert_eq!(allowed(Function::Terminate), ["stepComplete", "stepFailed"]);
        assert_eq!(
            allowed(Function::SetReal),
            ["instantiated", "initializationMode", "stepComplete"]
        );
        assert_eq!(
            allowed(Function::GetReal),
            [
                "initializationMode",
                "stepComplete",
                "stepFailed",
                "stepCanceled",
                "terminated",
                "error"
            ]
        );
        assert_eq!(
            allowed(Function::GetDirectionalDerivative),
            allowed(Function::GetReal)
        );
        assert_eq!(
            allowed(Function::Reset),
            [
                "instantiated",
                "initializationMode",
                "stepComplete",
                "stepFailed",
                "stepCanceled",
                "terminated",
                "error"
            ]
        );
        assert_eq!(allowed(Function::GetFmuState), allowed(Function::Reset));
        assert_eq!(allowed(Function::SetFmuState), allowed(Function::Reset));
        assert_eq!(
            allowed(Function::GetStatus),
            ["stepComplete", "stepInProgress", "stepFailed", "terminated"]
        );
        assert_eq!(
            allowed(Function::GetBooleanStatus),
            allowed(Function::GetStatus)
        );
        assert!(allowed(Function::FreeInstance).contains(&"fatal"));
        assert!(!allowed(Function::FreeInstance).contains(&"stepInProgress"));
        assert!(allowed(Function::SetDebugLogging).contains(&"error"));
    }

    #[test]
    fn fatal_allows_only_freeing() {
        for f in Function::ALL {
            let ok = f.allowed_states().contains(MachineState::Fatal);
            assert_eq!(
                ok,
                matches!(f, Function::FreeInstance | Function::FreeFmuState),
                "{f:?}"
            );
        }
    }

    #[test]
    fn error_state_allows_diagnosis_and_recovery_only() {
        for f in Function::ALL {
            let ok = f.allowed_states().contains(MachineState::Error);
            let expected = matches!(
                f,
                Function::SetDebugLogging
                    | Function::FreeInstance
                    | Function::Reset
                    | Function::GetReal
                    | Function::GetInteger
                    | Function::GetBoolean
                    | Function::GetString
                    | Function::GetFmuState
                    | Function::SetFmuState
                    | Function::FreeFmuState
                    | Function::SerializedFmuStateSize
                    | Function::SerializeFmuState
                    | Function::DeSerializeFmuState
                    | Function::GetDirectionalDerivative
                    | Function::GetRealOutputDerivatives
            );
            assert_eq!(ok, expected, "{f:?}");
        }
    }

    #[test]
    fn check_message() {
        assert_eq!(
            Function::DoStep
                .check(MachineState::Instantiated)
                .unwrap_err(),
            "fmi2DoStep must not be called in state instantiated"
        );
        assert!(Function::DoStep.check(MachineState::StepComplete).is_ok());
        for f in Function::ALL {
            assert!(f.name().starts_with("fmi2"));
        }
    }

    #[test]
    fn settable_states_per_causality_and_variability() {
        let st = |c, v| {
            let m = settable_states(c, v);
            MachineState::ALL
                .iter()
                .filter(|s| m.contains(**s))
                .map(|s| s.name())
                .collect::<Vec<_>>()
        };
        let three = ["instantiated", "initializationMode", "stepComplete"];
        assert_eq!(st(Causality::Input, Variability::Continuous), three);
        assert_eq!(st(Causality::Parameter, Variability::Tunable), three);
        assert_eq!(
            st(Causality::Parameter, Variability::Fixed),
            ["instantiated", "initializationMode"]
        );
        assert!(st(Causality::Parameter, Variability::Constant).is_empty());
        assert!(st(Causality::Output, Variability::Continuous).is_empty());
        assert!(st(Causality::CalculatedParameter, Variability::Fixed).is_empty());
        assert!(st(Causality::Local, Variability::Continuous).is_empty());
    }
}
