//! Per-variable argument checks: value-reference lookup in O(1), settability per
//! causality/variability and state, finiteness and min/max bounds.
//!
//! The table is built once per instance from the model's `&'static ModelInterface`
//! (no process-global state); messages name the variable but not the function,
//! which the caller prefixes.

use std::collections::HashMap;

use crate::state_machine::{settable_states, MachineState, StateMask};
use crate::variables::{Causality, ModelInterface, Variability, VariableSpec};

/// Value reference → the variable's [`Slot`].
#[derive(Debug, Clone)]
enum VrIndex {
    /// Direct table indexed by the value reference ([`Slot::NONE`] where no variable
    /// has it), used when the value references are small enough.
    Dense(Vec<Slot>),
    /// Hash map for sparse value references.
    Sparse(HashMap<u32, Slot>),
}

/// Largest value reference for which the dense table is always used.
const DENSE_LIMIT: u32 = 4096;

/// One variable as every get and set looks it up: its position, and what a value
/// written to it is checked against, so that the usual set (a known variable,
/// settable in the state, a finite value within its bounds) costs one look-up and
/// three comparisons.
#[derive(Debug, Clone, Copy)]
struct Slot {
    /// Smallest value accepted: `min`, and never below the most negative finite
    /// number (so that `value >= lo` also refuses −inf and NaN).
    lo: f64,
    /// Largest value accepted: `max`, and never above the largest finite number.
    hi: f64,
    /// Position in `ModelInterface::variables`; `u32::MAX` for none.
    position: u32,
    /// The states in which the variable may be set.
    states: StateMask,
    /// Whether the model may refuse a value that passed these checks
    /// ([`CoSimModel::set_real_can_fail`](crate::CoSimModel::set_real_can_fail)).
    refusable: bool,
}

impl Slot {
    /// The slot of a value reference no variable has: never settable.
    const NONE: Slot = Slot {
        lo: f64::MIN,
        hi: f64::MAX,
        position: u32::MAX,
        states: StateMask::NONE,
        refusable: true,
    };

    fn of(v: &VariableSpec, position: u32, refusable: bool) -> Slot {
        Slot {
            lo: v.min.unwrap_or(f64::MIN).max(f64::MIN),
            hi: v.max.unwrap_or(f64::MAX).min(f64::MAX),
            position,
            states: settable_states(v.causality, v.variability),
            refusable,
        }
    }

    /// Whether `value` may be written in `state` (false for NaN and ±inf, and for a
    /// value reference no variable has).
    #[inline]
    fn admits(&self, value: f64, state: MachineState) -> bool {
        self.states.contains(state) & (value >= self.lo) & (value <= self.hi)
    }
}

/// The checked view of a model interface that every get/set goes through.
#[derive(Debug, Clone)]
pub struct VariableTable {
    interface: &'static ModelInterface,
    index: VrIndex,
}

/// [`VrIndex::Sparse`]'s look-up, out of line: the dense table is the usual case.
#[inline(never)]
fn sparse_slot(map: &HashMap<u32, Slot>, vr: u32) -> Option<&Slot> {
    map.get(&vr)
}

fn bound(v: Option<f64>, infinite: &str) -> String {
    v.map_or_else(|| infinite.to_string(), |v| format!("{v}"))
}

impl VariableTable {
    /// Build the table; `Err` if the interface is inconsistent (duplicate value
    /// references or names, empty names, `min > max`, NaN bounds). Every variable's
    /// set counts as refusable by the model (see [`VariableTable::for_model`]).
    pub fn new(interface: &'static ModelInterface) -> Result<VariableTable, String> {
        VariableTable::for_model(interface, |_| true)
    }

    /// [`VariableTable::new`], with `refusable(vr)` telling whether the model may
    /// refuse a value for `vr` that passed the table's checks (the model's
    /// [`CoSimModel::set_real_can_fail`](crate::CoSimModel::set_real_can_fail)),
    /// asked once per variable here instead of at every set.
    pub fn for_model(
        interface: &'static ModelInterface,
        refusable: impl Fn(u32) -> bool,
    ) -> Result<VariableTable, String> {
        let vars = &interface.variables;
        if vars.len() >= u32::MAX as usize {
            return Err("too many variables".into());
        }
        let mut by_vr: HashMap<u32, u32> = HashMap::with_capacity(vars.len());
        let mut names: HashMap<&str, u32> = HashMap::with_capacity(vars.len());
        for (i, v) in vars.iter().enumerate() {
            if v.name.is_empty() {
                return Err(format!(
                    "variable with value reference {} has an empty name",
                    v.value_reference
                ));
            }
            if let Some(prev) = by_vr.insert(v.value_reference, i as u32) {
                return Err(format!(
                    "value reference {} is used by both {} and {}",
                    v.value_reference, vars[prev as usize].name, v.name
                ));
            }
            if names.insert(&v.name, i as u32).is_some() {
                return Err(format!("variable name {} is used twice", v.name));
            }
            if v.min.is_some_and(f64::is_nan) || v.max.is_some_and(f64::is_nan) {
                return Err(format!("variable {} has a NaN bound", v.name));
            }
            if let (Some(lo), Some(hi)) = (v.min, v.max) {
                if lo > hi {
                    return Err(format!("variable {} has min {lo} > max {hi}", v.name));
                }
            }
        }
        let slots = by_vr
            .into_iter()
            .map(|(vr, i)| (vr, Slot::of(&vars[i as usize], i, refusable(vr))));
        let max_vr = vars.iter().map(|v| v.value_reference).max().unwrap_or(0);
        let index = if max_vr < DENSE_LIMIT || (max_vr as usize) <= 4 * vars.len() {
            let mut dense = vec![Slot::NONE; max_vr as usize + 1];
            for (vr, slot) in slots {
                dense[vr as usize] = slot;
            }
            VrIndex::Dense(dense)
        } else {
            VrIndex::Sparse(slots.collect())
        };
        Ok(VariableTable { interface, index })
    }

    /// The interface this table checks against.
    pub fn interface(&self) -> &'static ModelInterface {
        self.interface
    }

    /// Position of `vr` in the variable list, if it exists.
    #[inline]
    pub fn position(&self, vr: u32) -> Option<usize> {
        let i = self.slot(vr)?.position;
        (i != u32::MAX).then_some(i as usize)
    }

    /// The slot of `vr` ([`Slot::NONE`] or `None` where no variable has it).
    #[inline(always)]
    fn slot(&self, vr: u32) -> Option<&Slot> {
        match &self.index {
            VrIndex::Dense(table) => table.get(vr as usize),
            VrIndex::Sparse(map) => sparse_slot(map, vr),
        }
    }

    /// The variable with value reference `vr`, or `Err("unknown value reference …")`.
    #[inline]
    pub fn variable(&self, vr: u32) -> Result<&'static VariableSpec, String> {
        match self.position(vr) {
            Some(i) => Ok(&self.interface.variables[i]),
            None => Err(unknown_vr(vr)),
        }
    }

    /// Check that `value` may be written to `vr` in `state`: a known variable, settable
    /// in `state` for its causality and variability, a finite value within its bounds.
    /// `Ok` tells whether the model may still refuse the value (see
    /// [`VariableTable::for_model`]); `Err` names the variable and what is wrong.
    #[inline(always)]
    pub fn check_set(&self, vr: u32, value: f64, state: MachineState) -> Result<bool, String> {
        self.check_in(self.slot(vr), vr, value, state)
    }

    /// [`VariableTable::check_set`] with `vr`'s slot already looked up.
    #[inline(always)]
    fn check_in(
        &self,
        slot: Option<&Slot>,
        vr: u32,
        value: f64,
        state: MachineState,
    ) -> Result<bool, String> {
        match slot {
            Some(slot) if slot.admits(value, state) => Ok(slot.refusable),
            _ => Err(self.set_refusal(vr, value, state)),
        }
    }

    /// [`VariableTable::check_set`] for every pair of `vrs` and `values` (same length),
    /// in order: `Ok` tells whether the model may refuse any of them; `Err` is the
    /// first refusal's message. One loop over the slots, with the dense table's
    /// look-up hoisted out of it.
    #[inline(always)]
    pub fn check_sets(
        &self,
        vrs: &[u32],
        values: &[f64],
        state: MachineState,
    ) -> Result<bool, String> {
        let mut refusable = false;
        match &self.index {
            VrIndex::Dense(table) => {
                for (&vr, &value) in vrs.iter().zip(values) {
                    refusable |= self.check_in(table.get(vr as usize), vr, value, state)?;
                }
            }
            VrIndex::Sparse(_) => {
                for (&vr, &value) in vrs.iter().zip(values) {
                    refusable |= self.check_set(vr, value, state)?;
                }
            }
        }
        Ok(refusable)
    }

    /// Why [`VariableTable::check_set`] refuses `value` for `vr` in `state`.
    #[cold]
    #[inline(never)]
    fn set_refusal(&self, vr: u32, value: f64, state: MachineState) -> String {
        let Some(i) = self.position(vr) else {
            return unknown_vr(vr);
        };
        let v = &self.interface.variables[i];
        if !settable_states(v.causality, v.variability).contains(state) {
            return not_settable(v, state);
        }
        if !value.is_finite() {
            return format!(
                "value {value} for variable {} is not a finite number",
                v.name
            );
        }
        format!(
            "value {value} for variable {} is outside its bounds [{}, {}]",
            v.name,
            bound(v.min, "-inf"),
            bound(v.max, "inf")
        )
    }

    /// Check that `vr` is an output (an unknown of a directional derivative).
    pub fn check_output(&self, vr: u32) -> Result<&'static VariableSpec, String> {
        self.check_causality(vr, Causality::Output, "an output and cannot be an unknown")
    }

    /// Check that `vr` is an input (a known of a directional derivative).
    pub fn check_input(&self, vr: u32) -> Result<&'static VariableSpec, String> {
        self.check_causality(vr, Causality::Input, "an input and cannot be a known")
    }

    /// Check that `vr` has causality `wanted`; `otherwise` completes the message
    /// "variable X (causality c) is not …".
    fn check_causality(
        &self,
        vr: u32,
        wanted: Causality,
        otherwise: &str,
    ) -> Result<&'static VariableSpec, String> {
        let v = self.variable(vr)?;
        if v.causality != wanted {
            return Err(format!(
                "variable {} (causality {}) is not {otherwise}",
                v.name,
                v.causality.as_str()
            ));
        }
        Ok(v)
    }
}

/// The message for a value reference that is not in the interface.
pub fn unknown_vr(vr: u32) -> String {
    format!("unknown value reference {vr}")
}

#[cold]
fn not_settable(v: &VariableSpec, state: MachineState) -> String {
    match (v.causality, v.variability) {
        (Causality::Parameter, Variability::Fixed) => {
            format!(
                "setting fixed parameter {} after initialisation is not allowed (state {state})",
                v.name
            )
        }
        (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => {
            format!("variable {} cannot be set in state {state}", v.name)
        }
        (c, var) => format!(
            "variable {} (causality {}, variability {}) cannot be set",
            v.name,
            c.as_str(),
            var.as_str()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    fn var(
        name: &str,
        vr: u32,
        causality: Causality,
        variability: Variability,
        min: Option<f64>,
        max: Option<f64>,
    ) -> VariableSpec {
        VariableSpec {
            name: name.into(),
            value_reference: vr,
            causality,
            variability,
            initial: None,
            unit: None,
            display_unit: None,
            description: String::new(),
            min,
            max,
        }
    }

    fn interface(vars: Vec<VariableSpec>) -> &'static ModelInterface {
        Box::leak(Box::new(ModelInterface {
            model_identifier: "t".into(),
            description: String::new(),
            variables: vars,
            units: vec![],
            default_start_time: 0.0,
            default_stop_time: 1.0,
            default_step_size: 0.1,
        }))
    }

    fn sample() -> &'static ModelInterface {
        static I: OnceLock<&'static ModelInterface> = OnceLock::new();
        I.get_or_init(|| {
            interface(vec![
                var(
                    "u",
                    0,
                    Causality::Input,
                    Variability::Continuous,
                    Some(-1.0),
                    Some(1.0),
                ),
                var(
                    "k",
                    1,
                    Causality::Parameter,
                    Variability::Fixed,
                    Some(0.0),
                    None,
                ),
                var(
                    "tau",
                    2,
                    Causality::Parameter,
                    Variability::Tunable,
                    None,
                    Some(5.0),
                ),
                var(
                    "y",
                    7,
                    Causality::Output,
                    Variability::Continuous,
                    None,
                    None,
                ),
                var(
                    "c",
                    8,
                    Causality::CalculatedParameter,
                    Variability::Fixed,
                    None,
                    None,
                ),
                var(
                    "l",
                    9,
                    Causality::Local,
                    Variability::Continuous,
                    None,
                    None,
                ),
            ])
        })
    }

    #[test]
    fn lookup_dense_and_sparse() {
        let t = VariableTable::new(sample()).unwrap();
        assert!(matches!(t.index, VrIndex::Dense(_)));
        assert_eq!(t.variable(7).unwrap().name, "y");
        assert_eq!(t.variable(3).unwrap_err(), "unknown value reference 3");
        assert_eq!(t.variable(123).unwrap_err(), "unknown value reference 123");
        assert_eq!(
            t.variable(u32::MAX).unwrap_err(),
            format!("unknown value reference {}", u32::MAX)
        );

        let sparse = interface(vec![
            var(
                "a",
                5,
                Causality::Input,
                Variability::Continuous,
                None,
                None,
            ),
            var(
                "b",
                4_000_000_000,
                Causality::Output,
                Variability::Continuous,
                None,
                None,
            ),
        ]);
        let t = VariableTable::new(sparse).unwrap();
        assert!(matches!(t.index, VrIndex::Sparse(_)));
        assert_eq!(t.variable(4_000_000_000).unwrap().name, "b");
        assert_eq!(t.variable(5).unwrap().name, "a");
        assert!(t.variable(6).is_err());
    }

    #[test]
    fn inconsistent_interfaces_are_rejected() {
        let dup = interface(vec![
            var(
                "a",
                1,
                Causality::Input,
                Variability::Continuous,
                None,
                None,
            ),
            var(
                "b",
                1,
                Causality::Output,
                Variability::Continuous,
                None,
                None,
            ),
        ]);
        assert!(VariableTable::new(dup)
            .unwrap_err()
            .contains("value reference 1"));
        let dup_name = interface(vec![
            var(
                "a",
                1,
                Causality::Input,
                Variability::Continuous,
                None,
                None,
            ),
            var(
                "a",
                2,
                Causality::Output,
                Variability::Continuous,
                None,
                None,
            ),
        ]);
        assert!(VariableTable::new(dup_name).unwrap_err().contains("name a"));
        let bad = interface(vec![var(
            "a",
            1,
            Causality::Input,
            Variability::Continuous,
            Some(2.0),
            Some(1.0),
        )]);
        assert!(VariableTable::new(bad)
            .unwrap_err()
            .contains("min 2 > max 1"));
        let nan = interface(vec![var(
            "a",
            1,
            Causality::Input,
            Variability::Continuous,
            Some(f64::NAN),
            None,
        )]);
        assert!(VariableTable::new(nan).is_err());
    }

    #[test]
    fn set_checks() {
        use MachineState as S;
        let t = VariableTable::new(sample()).unwrap();
        assert!(t.check_set(0, 0.5, S::StepComplete).is_ok());
        assert!(t.check_set(0, 1.0, S::Instantiated).is_ok());
        let e = t.check_set(0, 1.5, S::StepComplete).unwrap_err();
        assert!(e.contains("variable u") && e.contains("[-1, 1]"), "{e}");
        let e = t.check_set(1, -0.1, S::Instantiated).unwrap_err();
        assert!(e.contains("variable k") && e.contains("[0, inf]"), "{e}");
        let e = t.check_set(0, f64::NAN, S::StepComplete).unwrap_err();
        assert!(e.contains("NaN") && e.contains("variable u"), "{e}");
        let e = t.check_set(0, f64::INFINITY, S::StepComplete).unwrap_err();
        assert!(e.contains("inf") && e.contains("variable u"), "{e}");
        assert!(t.check_set(0, f64::NEG_INFINITY, S::StepComplete).is_err());
        assert!(t.check_set(1, 3.0, S::InitializationMode).is_ok());
        let e = t.check_set(1, 3.0, S::StepComplete).unwrap_err();
        assert!(
            e.contains("setting fixed parameter k after initialisation"),
            "{e}"
        );
        assert!(t.check_set(2, 3.0, S::StepComplete).is_ok());
        assert!(t
            .check_set(2, 6.0, S::StepComplete)
            .unwrap_err()
            .contains("[-inf, 5]"));
        for vr in [7, 8, 9] {
            for s in MachineState::ALL {
                let e = t.check_set(vr, 0.0, s).unwrap_err();
                assert!(e.contains("cannot be set"), "{e}");
            }
        }
        assert_eq!(
            t.check_set(42, 0.0, S::StepComplete).unwrap_err(),
            "unknown value reference 42"
        );
    }

    /// What `check_set` must answer, written out plainly from the standard's rules:
    /// `Ok` or the start of the message, the first rule broken in the order unknown,
    /// not settable, not finite, out of bounds.
    fn admitted(v: &VariableSpec, value: f64, state: MachineState) -> Result<(), String> {
        if !settable_states(v.causality, v.variability).contains(state) {
            return Err(not_settable(v, state));
        }
        if !value.is_finite() {
            return Err(format!(
                "value {value} for variable {} is not a finite number",
                v.name
            ));
        }
        if v.min.is_some_and(|lo| value < lo) || v.max.is_some_and(|hi| value > hi) {
            return Err(format!(
                "value {value} for variable {} is outside its bounds",
                v.name
            ));
        }
        Ok(())
    }

    #[test]
    fn the_set_check_agrees_with_the_plain_rule_at_every_edge() {
        let inf = f64::INFINITY;
        let bounds = [
            (None, None),
            (Some(-1.0), Some(1.0)),
            (Some(-inf), Some(inf)),
            (Some(inf), None),
            (None, Some(-inf)),
            (Some(-0.0), Some(0.0)),
            (Some(f64::MAX), None),
            (None, Some(-f64::MAX)),
            (Some(5e-324), Some(5e-324)),
        ];
        let roles = [
            (Causality::Input, Variability::Continuous),
            (Causality::Parameter, Variability::Fixed),
            (Causality::Parameter, Variability::Tunable),
            (Causality::Output, Variability::Continuous),
            (Causality::Local, Variability::Continuous),
            (Causality::Parameter, Variability::Constant),
        ];
        let values = [
            f64::NAN,
            inf,
            -inf,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            0.0,
            -0.0,
            1.0,
            -1.0,
            1.0 + f64::EPSILON,
            -1.0 - f64::EPSILON,
            7.0,
        ];
        // Dense (small value references) and sparse (one huge one) tables alike.
        for base in [0, 3_000_000_000u32] {
            let mut vars = Vec::new();
            for (i, (lo, hi)) in bounds.iter().enumerate() {
                for (j, (c, v)) in roles.iter().enumerate() {
                    let vr = base + 2 * (i * roles.len() + j) as u32;
                    // "x<vr>y": no name is a part of another.
                    vars.push(var(&format!("x{vr}y"), vr, *c, *v, *lo, *hi));
                }
            }
            let interface = interface(vars);
            let t = VariableTable::for_model(interface, |vr| vr % 4 == 0).unwrap();
            assert_eq!(matches!(t.index, VrIndex::Sparse(_)), base > 0);
            for v in &interface.variables {
                let vr = v.value_reference;
                for &value in &values {
                    for state in MachineState::ALL {
                        let got = t.check_set(vr, value, state);
                        let context = format!("{} = {value} in {state}", v.name);
                        match (got, admitted(v, value, state)) {
                            (Ok(refusable), Ok(())) => assert_eq!(refusable, vr % 4 == 0),
                            (Err(e), Err(start)) => {
                                assert!(e.starts_with(&start), "{context}: {e}")
                            }
                            (got, want) => panic!("{context}: {got:?}, expected {want:?}"),
                        }
                    }
                }
                // The odd value references between them belong to no variable.
                assert!(t.position(vr + 1).is_none());
                let e = t
                    .check_set(vr + 1, 0.0, MachineState::Instantiated)
                    .unwrap_err();
                assert_eq!(e, format!("unknown value reference {}", vr + 1));
            }
            // A whole request (every run of up to three variables): the first refusal in
            // order, else whether any value is refusable.
            let vrs: Vec<u32> = interface
                .variables
                .iter()
                .map(|v| v.value_reference)
                .collect();
            let mut admitted_requests = 0;
            for window in (1..=3).flat_map(|n| vrs.windows(n)) {
                for state in MachineState::ALL {
                    for &value in &values {
                        let values = vec![value; window.len()];
                        let one_by_one = window.iter().try_fold(false, |any, &vr| {
                            Ok::<bool, String>(any | t.check_set(vr, value, state)?)
                        });
                        admitted_requests += usize::from(one_by_one.is_ok());
                        assert_eq!(t.check_sets(window, &values, state), one_by_one);
                    }
                }
            }
            assert!(admitted_requests > 100, "{admitted_requests}");
            let e = t.check_sets(
                &[vrs[1], vrs[0] + 1],
                &[0.0, 0.0],
                MachineState::Instantiated,
            );
            assert_eq!(e, Err(format!("unknown value reference {}", vrs[0] + 1)));
        }
    }

    #[test]
    fn derivative_roles() {
        let t = VariableTable::new(sample()).unwrap();
        assert!(t.check_output(7).is_ok());
        assert!(t.check_output(0).unwrap_err().contains("not an output"));
        assert!(t.check_input(0).is_ok());
        assert!(t.check_input(1).unwrap_err().contains("not an input"));
        assert!(t
            .check_input(77)
            .unwrap_err()
            .contains("unknown value reference 77"));
    }
}
