//! The FMI 2.0 layer (co-simulation, and Model Exchange for an FMU whose table declares
//! continuous states): C types, the static model description (variable table and generated
//! modelDescription.xml), the [`Model`] trait a physics adapter implements, the generic instance
//! state machines, and the exported C entry points. No physics here.

pub mod abi;
pub mod c_types;
pub mod description;
pub mod importer;
pub mod instance;
pub mod model;

pub use abi::FmuType;
pub use description::{
    Bounds, DefaultExperiment, DisplayUnit, EnumType, ModelDescription, RealType, UnitDefinition,
    Variable,
};
pub use model::{Model, ModelError, ParameterValues, Value};
#[cfg(test)]
mod tests;
