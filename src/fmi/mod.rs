//! The FMI layer: FMI 2.0 and FMI 3.0 (co-simulation, and Model Exchange for an FMU whose
//! table declares continuous states): C types, the static model description (variable table
//! and the 2.0 and 3.0 modelDescription.xml generated from it), the [`Model`] trait a physics
//! adapter implements, the generic instance state machines, and the exported C
//! entry points of both versions. No physics here.

pub mod abi;
pub mod abi3;
pub mod abi3_me;
pub mod c_types;
pub mod description;
pub mod importer;
pub mod importer3;
pub mod instance;
pub mod intermediate;
pub mod model;

pub use abi::FmuType;
pub use description::{
    Bounds, DefaultExperiment, DisplayUnit, EnumType, ModelDescription, RealType, UnitDefinition,
    Variable,
};
pub use model::{Model, ModelError, ParameterValues, StepControl, Value};
#[cfg(test)]
mod tests;
