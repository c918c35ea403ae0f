//! What the generic FMI layer needs from a model: the [`Model`] trait, parameter values, errors.

use super::description::{Kind, ModelDescription};

/// A scalar value of a variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    /// FMI 3.0 UInt64 (the structural parameters).
    UInt64(u64),
}

/// The current values of an FMU's parameters and inputs, indexed by value reference. Entries
/// for the other variables are `None`. Inputs are part of it, so they travel with the FMU state.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterValues {
    values: Vec<Option<Value>>,
}

impl ParameterValues {
    /// The start values of the table.
    pub fn defaults(description: &ModelDescription) -> Self {
        let values = description
            .variables
            .iter()
            .map(|v| {
                if !v.is_settable() {
                    return None;
                }
                match v.kind {
                    Kind::Real { start, .. } => start.map(Value::Real),
                    Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => {
                        start.map(Value::Integer)
                    }
                    Kind::Boolean { start } => start.map(Value::Boolean),
                    Kind::UInt64 { start, .. } => start.map(Value::UInt64),
                }
            })
            .collect();
        Self { values }
    }

    pub fn get(&self, vr: u32) -> Option<Value> {
        self.values.get(vr as usize).copied().flatten()
    }

    /// Replaces the value of an existing parameter or input; false if `vr` is neither.
    pub fn set(&mut self, vr: u32, value: Value) -> bool {
        match self.values.get_mut(vr as usize) {
            Some(slot @ Some(_)) => {
                *slot = Some(value);
                true
            }
            _ => false,
        }
    }

    /// The Real parameter `vr` (NaN if the model asks for a vr that is not a Real parameter,
    /// which a table test rules out).
    pub fn real(&self, vr: impl Into<u32>) -> f64 {
        match self.get(vr.into()) {
            Some(Value::Real(x)) => x,
            _ => f64::NAN,
        }
    }
    /// The Integer or Enumeration parameter `vr` (0 if absent).
    pub fn integer(&self, vr: impl Into<u32>) -> i32 {
        match self.get(vr.into()) {
            Some(Value::Integer(x)) => x,
            _ => 0,
        }
    }
    /// The Boolean parameter `vr` (false if absent).
    pub fn boolean(&self, vr: impl Into<u32>) -> bool {
        matches!(self.get(vr.into()), Some(Value::Boolean(true)))
    }

    /// The UInt64 (structural) parameter `vr` (0 if absent).
    pub fn uint64(&self, vr: impl Into<u32>) -> u64 {
        match self.get(vr.into()) {
            Some(Value::UInt64(x)) => x,
            _ => 0,
        }
    }

    /// Whether both hold the same parameters with the same types (a blob from another table
    /// fails this).
    pub fn same_layout(&self, other: &Self) -> bool {
        self.values.len() == other.values.len()
            && self
                .values
                .iter()
                .zip(&other.values)
                .all(|(a, b)| match (a, b) {
                    (None, None) => true,
                    (Some(a), Some(b)) => std::mem::discriminant(a) == std::mem::discriminant(b),
                    _ => false,
                })
    }

    /// Serialises the values (little-endian, tagged) for the FMU-state blob.
    pub fn write_bytes(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&(self.values.len() as u32).to_le_bytes());
        for v in &self.values {
            match v {
                None => out.push(0),
                Some(Value::Real(x)) => {
                    out.push(1);
                    out.extend_from_slice(&x.to_le_bytes());
                }
                Some(Value::Integer(i)) => {
                    out.push(2);
                    out.extend_from_slice(&i.to_le_bytes());
                }
                Some(Value::Boolean(b)) => {
                    out.push(3);
                    out.push(u8::from(*b));
                }
                Some(Value::UInt64(x)) => {
                    out.push(4);
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
    }

    /// Reads what [`ParameterValues::write_bytes`] wrote; `None` if the bytes are malformed.
    pub fn read_bytes(bytes: &mut &[u8]) -> Option<Self> {
        let n = u32::from_le_bytes(take(bytes, 4)?.try_into().ok()?) as usize;
        let mut values = Vec::with_capacity(n.min(4096));
        for _ in 0..n {
            let tag = take(bytes, 1)?[0];
            values.push(match tag {
                0 => None,
                1 => Some(Value::Real(f64::from_le_bytes(
                    take(bytes, 8)?.try_into().ok()?,
                ))),
                2 => Some(Value::Integer(i32::from_le_bytes(
                    take(bytes, 4)?.try_into().ok()?,
                ))),
                3 => Some(Value::Boolean(take(bytes, 1)?[0] != 0)),
                4 => Some(Value::UInt64(u64::from_le_bytes(
                    take(bytes, 8)?.try_into().ok()?,
                ))),
                _ => return None,
            });
        }
        Some(Self { values })
    }
}

/// Splits the first `n` bytes off `bytes`.
pub fn take<'a>(bytes: &mut &'a [u8], n: usize) -> Option<&'a [u8]> {
    if bytes.len() < n {
        return None;
    }
    let (head, tail) = bytes.split_at(n);
    *bytes = tail;
    Some(head)
}

/// An error of the model, with the message the importer's logger receives.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError(pub String);

impl<E: std::fmt::Display> From<E> for ModelError {
    fn from(e: E) -> Self {
        ModelError(e.to_string())
    }
}

/// What a running [`Model::advance_to`] tells the instance, and what it hears back: progress
/// lines for the log, and (FMI 3.0) intermediate updates that may end the step early
/// (docs/fmi.md, "FMI 3.0", "Intermediate update and early return"). Times are FMU times (s).
pub trait StepControl {
    /// One progress line of a long step (the instance logs it in `logStatusPending`).
    fn progress(&mut self, line: &str);

    /// The model is consistent at FMU time `t` (every internal step up to `t` is complete and
    /// final; `t` inside (start, end] of the step and not below an earlier call's). Returns
    /// `None` to go on, or `Some(t_stop)`, `t` ≤ `t_stop` ≤ the step's end: end the step at
    /// `t_stop` (at `t` itself when `t_stop == t`), as if it had been asked for up to there.
    fn intermediate_update(&mut self, t: f64) -> Option<f64>;
}

/// A physics model seen through the FMU: built from parameter values, stepped in SI time,
/// read through value references. Knows its own variable table.
pub trait Model: Sized + Send + 'static {
    /// The variable table and metadata of this FMU.
    fn description() -> &'static ModelDescription;

    /// Checks a complete set of parameter values (called on every set, before the value is
    /// kept; the message names the variable, the value and the valid range).
    fn validate(params: &ParameterValues) -> Result<(), ModelError>;

    /// Builds the model at FMU time `start_time` (s) from valid parameters (and the inputs'
    /// current values, which are part of `params`).
    fn new(params: &ParameterValues, start_time: f64) -> Result<Self, ModelError>;

    /// Takes new input values (a complete set, already range-checked per value and by
    /// [`Model::validate`]) while the model runs: they hold from the current time until the
    /// next call (piecewise constant over the next step). A refusal (the message names the
    /// input, the value and what is valid) must leave the model as it was. A model without
    /// inputs is never called.
    fn set_inputs(&mut self, _values: &ParameterValues) -> Result<(), ModelError> {
        Ok(())
    }

    /// Refuses a step to FMU time `t_end` for its arguments, before any work: a time the model
    /// cannot represent, a step that would take more work than one call may (the message says
    /// how to proceed). A refusal leaves the instance as it was; only a failure of
    /// [`Model::advance_to`] puts it into the error phase.
    fn check_step(&self, _t_end: f64) -> Result<(), ModelError> {
        Ok(())
    }

    /// Advances the model to FMU time `t_end` (s), `t_end` > the current time, after
    /// [`Model::check_step`] accepted it, and returns the FMU time reached: `t_end`, or the
    /// earlier time at which [`StepControl::intermediate_update`] asked it to stop (only a
    /// model whose description declares `intermediate_update` calls that). A long advance
    /// reports its progress through [`StepControl::progress`] every few seconds.
    fn advance_to(&mut self, t_end: f64, control: &mut dyn StepControl) -> Result<f64, ModelError>;

    /// Checks that the model's own clock agrees with the FMI part of a restored state: start
    /// time and current time (FMU time, s). Called on every state restore before it is used.
    fn check_times(&self, start: f64, time: f64) -> Result<(), ModelError>;

    /// Value of a Real output or calculated parameter (computed on demand).
    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError>;

    /// Values of the FMI 3.0 array output `vr` (a Real row with a
    /// [`dimension`](super::description::Variable::dimension)): fills all of `out`, whose length
    /// is the array's current size (the value of its structural parameter). Computed on demand
    /// like [`Model::get_real`]; every value finite. None by default.
    fn get_real_array(&mut self, vr: u32, _out: &mut [f64]) -> Result<(), ModelError> {
        Err(ModelError(format!(
            "{} has no array output with value reference {vr}",
            Self::description().model_name
        )))
    }

    /// Value of an Integer output (none by default).
    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        Err(ModelError(format!(
            "no Integer output with value reference {vr}"
        )))
    }

    /// Value of a Boolean output (none by default).
    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        Err(ModelError(format!(
            "no Boolean output with value reference {vr}"
        )))
    }

    /// A warning the last successful [`Model::advance_to`] raised, taken once: the instance
    /// logs it (status warning, category logStatusWarning) and the step still returns OK.
    fn take_warning(&mut self) -> Option<String> {
        None
    }

    // ---- Model Exchange (FMI 2.0). The continuous states are the variables the table's
    // derivative rows point at, in table order ([`ModelDescription::states`]); the generic
    // layer checks the call order and the array lengths, the model the values. A model without
    // Model Exchange keeps these defaults (its description does not declare it, so
    // fmi2Instantiate refuses fmi2ModelExchange before any of them can be reached).

    /// The current continuous states.
    fn continuous_states(&mut self) -> Result<Vec<f64>, ModelError> {
        Err(not_model_exchange::<Self>())
    }

    /// Sets the continuous states (one value per state, already counted). A state outside the
    /// model's domain is refused with a message naming it, its value and what is valid, and
    /// the model stays as it was.
    fn set_continuous_states(&mut self, _x: &[f64]) -> Result<(), ModelError> {
        Err(not_model_exchange::<Self>())
    }

    /// Sets the FMU time (s) of Model Exchange; a time the model cannot represent is refused.
    fn set_time(&mut self, _t: f64) -> Result<(), ModelError> {
        Err(not_model_exchange::<Self>())
    }

    /// The time derivatives of the continuous states (per second of FMU time) at the current
    /// states: the model's right-hand side.
    fn derivatives(&mut self) -> Result<Vec<f64>, ModelError> {
        Err(not_model_exchange::<Self>())
    }

    /// Nominal values of the continuous states (> 0), for the importer's absolute tolerances.
    fn nominals(&mut self) -> Result<Vec<f64>, ModelError> {
        Err(not_model_exchange::<Self>())
    }

    /// The model's full dynamic state as a self-contained byte blob (no pointers): FMU states
    /// (get/set and serialized) are made of it.
    fn save(&self) -> Result<Vec<u8>, ModelError>;

    /// Rebuilds a model from `params` and a blob written by [`Model::save`].
    fn restore(params: &ParameterValues, bytes: &[u8]) -> Result<Self, ModelError>;
}

/// The refusal of a Model Exchange call by a model that does not offer it.
fn not_model_exchange<M: Model>() -> ModelError {
    ModelError(format!(
        "{} does not support Model Exchange (co-simulation only)",
        M::description().model_name
    ))
}
