//! The FMUs this library serves: one adapter per FMU (its variable table and its
//! [`Model`](crate::fmi::Model) implementation), and the exported `fmi2Instantiate` and
//! `fmi3InstantiateCoSimulation` that pick one by GUID (= FMI 3.0 instantiation token).

pub mod common;
pub mod kinetic;
pub mod md;

use crate::fmi::FmuType;

/// Written into every modelDescription.xml (no timestamp, so the file is reproducible).
pub const GENERATION_TOOL: &str = concat!("chargedgas ", env!("CARGO_PKG_VERSION"));

/// Every FMU of this library. The packager writes one .fmu per entry.
pub static FMU_TYPES: [FmuType; 2] = [
    FmuType::of::<kinetic::KineticFmu>(),
    FmuType::of::<md::MdFmu>(),
];

/// The text of documentation/index.html of the FMU described by `d` (the packager's; the FMU
/// binary does not need it): the kinetic or the MD model's, by GUID; empty for another FMU.
pub fn documentation(d: &crate::fmi::ModelDescription) -> &'static str {
    match d.guid {
        g if g == kinetic::DESCRIPTION.guid => kinetic::DOCUMENTATION,
        g if g == md::DESCRIPTION.guid => md::DOCUMENTATION,
        _ => "",
    }
}

crate::export_fmi2_instantiate!(&FMU_TYPES);
crate::export_fmi3_instantiate!(&FMU_TYPES);

/// Defines a value-reference enum and the matching variable table in one go, so that the
/// enum's discriminant is the row index (= value reference) by construction.
#[macro_export]
macro_rules! variable_table {
    ($(#[$meta:meta])* $vis:vis enum $enum:ident; static $table:ident; { $($id:ident => $def:expr),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(u32)]
        $vis enum $enum { $($id),* }

        impl $enum {
            pub const ALL: &'static [$enum] = &[$($enum::$id),*];
            pub fn from_vr(vr: u32) -> Option<Self> {
                Self::ALL.get(vr as usize).copied()
            }
        }

        impl From<$enum> for u32 {
            fn from(v: $enum) -> u32 {
                v as u32
            }
        }

        $vis static $table: [$crate::fmi::Variable; $enum::ALL.len()] = [$($def),*];
    };
}
