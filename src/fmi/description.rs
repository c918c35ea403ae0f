//! The static description of an FMU: its variable table and metadata, and the
//! modelDescription.xml generated from them. Value references are table positions.

use std::fmt::Write as _;

/// FMI variable causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    /// FMI 3.0 only: a UInt64 parameter that sizes array variables ([`Variable::dimension`]),
    /// set in configuration mode only. FMI 2.0 has neither; its description leaves the row out.
    StructuralParameter,
    CalculatedParameter,
    /// A continuous Real the importer sets, also in step mode (held constant over the next
    /// step; start 0 = off).
    Input,
    Output,
    /// A variable that is neither input nor output: here the state derivatives of Model
    /// Exchange (`der(x)`).
    Local,
}

/// FMI variable variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Continuous,
    Discrete,
}

/// The valid range of a parameter: written into the XML as min/max and checked for every value
/// of every fmi2Set call, before the model validates the combination. Both ends are inclusive,
/// as FMI's min and max are: a strict bound (`0 < phi`) is written as a documented smallest
/// accepted value in its [`Range`](crate::params::Range), so the XML shows exactly what the
/// check accepts ([`Bounds::of`] refuses, at compile time, a range with an exclusive finite end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Bounds {
    pub const NONE: Bounds = Bounds {
        min: None,
        max: None,
    };
    pub const fn min(min: f64) -> Bounds {
        Bounds {
            min: Some(min),
            max: None,
        }
    }
    pub const fn between(min: f64, max: f64) -> Bounds {
        Bounds {
            min: Some(min),
            max: Some(max),
        }
    }
    /// The bounds of a [`Range`](crate::params::Range) (an infinite end is no bound). A finite
    /// exclusive end has no FMI form and fails the build:
    ///
    /// ```
    /// use chargedgas::{fmi::Bounds, params::Range};
    /// static CLOSED: Bounds = Bounds::of(Range::closed("x", 1e-3, 1.0));
    /// assert_eq!(CLOSED, Bounds::between(1e-3, 1.0));
    /// ```
    /// ```compile_fail
    /// use chargedgas::{fmi::Bounds, params::Range};
    /// static STRICT: Bounds = Bounds::of(Range::positive("x")); // 0 < x: refused
    /// ```
    pub const fn of(r: crate::params::Range) -> Bounds {
        let min = if r.lo > f64::NEG_INFINITY {
            assert!(
                r.lo_inclusive,
                "an FMI min is inclusive: give the range its smallest accepted value"
            );
            Some(r.lo)
        } else {
            None
        };
        let max = if r.hi < f64::INFINITY {
            assert!(
                r.hi_inclusive,
                "an FMI max is inclusive: give the range its largest accepted value"
            );
            Some(r.hi)
        } else {
            None
        };
        Bounds { min, max }
    }
    /// Whether `x` lies within the bounds (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        let above = self.min.map_or(!x.is_nan(), |m| x >= m);
        let below = self.max.map_or(!x.is_nan(), |m| x <= m);
        above && below
    }
    /// The bounds in words for variable `name` (`0 < phi <= 0.5`); `integer`: the ends as
    /// integers (`2 <= N <= 2000000`).
    pub fn describe(&self, name: &str, integer: bool) -> String {
        let num = |x: f64| {
            if integer {
                format!("{}", x as i64)
            } else {
                crate::params::num(x)
            }
        };
        let lo = self.min.map(|m| format!("{} <= ", num(m)));
        let hi = self.max.map(|m| format!(" <= {}", num(m)));
        format!("{}{name}{}", lo.unwrap_or_default(), hi.unwrap_or_default())
    }
}

/// An enumeration type: its name and its items (name, description); item values are 1, 2, ….
#[derive(Debug)]
pub struct EnumType {
    pub name: &'static str,
    pub items: &'static [(&'static str, &'static str)],
}

/// What a Real means: declared once in the XML's TypeDefinitions under `name`, with its
/// physical quantity and its unit (`"1"` for a dimensionless one; the reduced, starred values are
/// dimensionless types of their own, `ReducedTime` etc., whose description names the scale).
#[derive(Debug, PartialEq)]
pub struct RealType {
    pub name: &'static str,
    pub quantity: &'static str,
    /// The name of a [`UnitDefinition`] of the FMU.
    pub unit: &'static str,
    pub description: &'static str,
}

/// The type of a variable and, for parameters, its start value.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    Real {
        start: Option<f64>,
        ty: &'static RealType,
        bounds: Bounds,
    },
    Integer {
        start: Option<i32>,
        bounds: Bounds,
    },
    Boolean {
        start: Option<bool>,
    },
    Enumeration {
        start: Option<i32>,
        ty: &'static EnumType,
    },
    /// FMI 3.0 `UInt64` (here: the structural parameters that size arrays).
    UInt64 {
        start: Option<u64>,
        bounds: Bounds,
    },
}

impl Kind {
    /// The element a variable of this kind is written as in FMI 2.0 (`version` 2) or 3.0.
    fn element_name(&self, version: u8) -> &'static str {
        match (self, version) {
            (Kind::Real { .. }, 2) => "Real",
            (Kind::Real { .. }, _) => "Float64",
            (Kind::Integer { .. }, 2) => "Integer",
            (Kind::Integer { .. }, _) => "Int32",
            (Kind::Boolean { .. }, _) => "Boolean",
            (Kind::Enumeration { .. }, _) => "Enumeration",
            (Kind::UInt64 { .. }, _) => "UInt64",
        }
    }
}

/// One row of the variable table.
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: Kind,
    /// For a state derivative: the value reference of its continuous state (the XML's
    /// `derivative` attribute, 1-based there). The derivative rows, in table order, define the
    /// continuous states of Model Exchange and their order.
    pub derivative_of: Option<u32>,
    /// For an output or a state derivative: the value references of the inputs and continuous
    /// states it depends on directly (the XML's ModelStructure `dependencies`); `None` claims
    /// a dependence on every known (FMI's default).
    pub dependencies: Option<&'static [u32]>,
    /// For an FMI 3.0 array: the value reference of the UInt64 structural parameter whose value
    /// is its length (one dimension; the XML's `<Dimension valueReference=…/>`). The FMI 2.0
    /// description leaves array rows out (2.0 has no arrays).
    pub dimension: Option<u32>,
}

impl Variable {
    pub const fn real_parameter(
        name: &'static str,
        start: f64,
        ty: &'static RealType,
        bounds: Bounds,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Parameter,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Fixed,
            kind: Kind::Real {
                start: Some(start),
                ty,
                bounds,
            },
        }
    }
    pub const fn integer_parameter(
        name: &'static str,
        start: i32,
        bounds: Bounds,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Parameter,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Fixed,
            kind: Kind::Integer {
                start: Some(start),
                bounds,
            },
        }
    }
    pub const fn boolean_parameter(
        name: &'static str,
        start: bool,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Parameter,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Fixed,
            kind: Kind::Boolean { start: Some(start) },
        }
    }
    pub const fn enum_parameter(
        name: &'static str,
        ty: &'static EnumType,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Parameter,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Fixed,
            kind: Kind::Enumeration {
                start: Some(start),
                ty,
            },
        }
    }
    pub const fn calculated_real(
        name: &'static str,
        ty: &'static RealType,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::CalculatedParameter,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Fixed,
            kind: Kind::Real {
                start: None,
                ty,
                bounds: Bounds::NONE,
            },
        }
    }
    pub const fn real_output(
        name: &'static str,
        ty: &'static RealType,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Output,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Continuous,
            kind: Kind::Real {
                start: None,
                ty,
                bounds: Bounds::NONE,
            },
        }
    }
    pub const fn boolean_output(name: &'static str, description: &'static str) -> Self {
        Self {
            name,
            description,
            causality: Causality::Output,
            derivative_of: None,
            dependencies: None,
            variability: Variability::Discrete,
            kind: Kind::Boolean { start: None },
            dimension: None,
        }
    }
    pub const fn integer_output(name: &'static str, description: &'static str) -> Self {
        Self {
            name,
            description,
            causality: Causality::Output,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Discrete,
            kind: Kind::Integer {
                start: None,
                bounds: Bounds::NONE,
            },
        }
    }
    /// The time derivative of the continuous state with value reference `state` (Model
    /// Exchange; a local, continuous Real computed from the states).
    pub const fn real_derivative(
        name: &'static str,
        ty: &'static RealType,
        state: u32,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Local,
            derivative_of: Some(state),
            dependencies: None,
            dimension: None,
            variability: Variability::Continuous,
            kind: Kind::Real {
                start: None,
                ty,
                bounds: Bounds::NONE,
            },
        }
    }

    /// A continuous Real input with start 0 (off) and the valid range `bounds`.
    pub const fn real_input(
        name: &'static str,
        ty: &'static RealType,
        bounds: Bounds,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::Input,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Continuous,
            kind: Kind::Real {
                start: Some(0.0),
                ty,
                bounds,
            },
        }
    }

    /// A UInt64 structural parameter (FMI 3.0; variability fixed: set in configuration mode
    /// only) with its start value and inclusive range.
    pub const fn structural_parameter(
        name: &'static str,
        start: u64,
        bounds: Bounds,
        description: &'static str,
    ) -> Self {
        Self {
            name,
            description,
            causality: Causality::StructuralParameter,
            derivative_of: None,
            dependencies: None,
            dimension: None,
            variability: Variability::Fixed,
            kind: Kind::UInt64 {
                start: Some(start),
                bounds,
            },
        }
    }

    /// The same row as an FMI 3.0 array whose length is the value of the structural parameter
    /// `size` (a value reference).
    pub const fn sized_by(self, size: u32) -> Self {
        Self {
            dimension: Some(size),
            ..self
        }
    }

    /// The same row with its direct dependencies on inputs and continuous states (value
    /// references; `&[]`: none).
    pub const fn depending_on(self, vrs: &'static [u32]) -> Self {
        Self {
            dependencies: Some(vrs),
            ..self
        }
    }

    pub fn is_parameter(&self) -> bool {
        self.causality == Causality::Parameter
    }

    pub fn is_input(&self) -> bool {
        self.causality == Causality::Input
    }

    pub fn is_structural(&self) -> bool {
        self.causality == Causality::StructuralParameter
    }

    /// A parameter, structural parameter or input: a variable with a value slot the importer
    /// sets.
    pub fn is_settable(&self) -> bool {
        self.is_parameter() || self.is_input() || self.is_structural()
    }

    /// Whether the FMI 2.0 description has this row: not arrays and structural parameters.
    pub fn in_fmi2(&self) -> bool {
        self.dimension.is_none() && !self.is_structural()
    }
    /// The unit of a Real (`None` for the other types).
    pub fn unit(&self) -> Option<&'static str> {
        match self.kind {
            Kind::Real { ty, .. } => Some(ty.unit),
            _ => None,
        }
    }
    pub fn type_name(&self) -> &'static str {
        match self.kind {
            Kind::Real { .. } => "Real",
            Kind::Integer { .. } => "Integer",
            Kind::Boolean { .. } => "Boolean",
            Kind::Enumeration { .. } => "Enumeration",
            Kind::UInt64 { .. } => "UInt64",
        }
    }
}

/// An SI unit: its name as used in the table, its base-unit exponents (kg, m, s, A; all 0 for
/// the dimensionless unit `"1"`) and the display units an importer may take values in.
#[derive(Clone, Copy, Debug)]
pub struct UnitDefinition {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub display_units: &'static [DisplayUnit],
}

/// A display unit of a [`UnitDefinition`]: value in it = `factor` × value in the unit (FMI 2.0
/// `DisplayUnit`, offset 0).
#[derive(Clone, Copy, Debug)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
}

/// The default experiment written into the XML.
#[derive(Clone, Copy, Debug)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    /// Omitted where the model has its own tolerance parameter (the importer's would be
    /// ignored).
    pub tolerance: Option<f64>,
    pub step_size: f64,
}

/// Everything the XML and the C layer need to know about one FMU.
#[derive(Debug)]
pub struct ModelDescription {
    pub model_name: &'static str,
    pub author: &'static str,
    pub copyright: &'static str,
    pub license: &'static str,
    /// Also the file name of the binary inside the .fmu.
    pub model_identifier: &'static str,
    pub guid: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub default_experiment: DefaultExperiment,
    pub units: &'static [UnitDefinition],
    pub enum_types: &'static [&'static EnumType],
    pub variables: &'static [Variable],
    /// Whether the FMU can get, set and serialize its state (declared only where tested).
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    /// Whether the FMU also offers FMI 2.0 Model Exchange (its continuous states are the
    /// variables the table's derivative rows point at; see [`ModelDescription::states`]).
    pub model_exchange: bool,
    /// FMI 3.0: the model reports intermediate updates during a step and ends it early when the
    /// importer asks (providesIntermediateUpdate, mightReturnEarlyFromDoStep and
    /// canReturnEarlyAfterIntermediateUpdate; docs/fmi.md, "FMI 3.0").
    pub intermediate_update: bool,
}

impl ModelDescription {
    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&'static Variable> {
        self.variables.get(vr as usize)
    }

    /// The continuous states of Model Exchange, in order: (state vr, derivative vr) for each
    /// derivative row of the table, in table order.
    pub fn states(&self) -> Vec<(u32, u32)> {
        self.variables
            .iter()
            .enumerate()
            .filter_map(|(vr, v)| v.derivative_of.map(|s| (s, vr as u32)))
            .collect()
    }

    /// The value reference of the variable called `name`.
    pub fn value_reference(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32)
    }

    /// The FMI 2.0 ModelVariables index (1-based) of each row, `None` for the rows 2.0 leaves
    /// out ([`Variable::in_fmi2`]); ModelStructure refers to variables by this index.
    pub fn fmi2_indices(&self) -> Vec<Option<usize>> {
        let mut next = 0;
        self.variables
            .iter()
            .map(|v| {
                v.in_fmi2().then(|| {
                    next += 1;
                    next
                })
            })
            .collect()
    }

    /// modelDescription.xml (FMI 2.0: Co-Simulation, and Model Exchange where declared),
    /// generated from the table; arrays and structural parameters are FMI 3.0 only and left out
    /// (value references are table rows either way).
    pub fn to_xml(&self, generation_tool: &str) -> String {
        let mut x = String::new();
        let e = xml_escape;
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" author="{}" version="{}" copyright="{}" license="{}" generationTool="{}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
            e(self.model_name),
            e(self.guid),
            e(self.description),
            e(self.author),
            e(self.version),
            e(self.copyright),
            e(self.license),
            e(generation_tool)
        );
        if self.model_exchange {
            let _ = writeln!(
                x,
                r#"  <ModelExchange modelIdentifier="{}" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="{}" canSerializeFMUstate="{}" providesDirectionalDerivative="false"/>"#,
                e(self.model_identifier),
                self.can_get_and_set_fmu_state,
                self.can_serialize_fmu_state
            );
        }
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="{}" canSerializeFMUstate="{}" providesDirectionalDerivative="false"/>"#,
            e(self.model_identifier),
            self.can_get_and_set_fmu_state,
            self.can_serialize_fmu_state
        );
        self.write_units(&mut x);
        // Only the types of the rows FMI 2.0 has.
        let real_types: Vec<_> = self
            .real_types()
            .into_iter()
            .filter(|t| {
                self.variables.iter().any(|v| {
                    v.in_fmi2() && matches!(v.kind, Kind::Real { ty, .. } if ty.name == t.name)
                })
            })
            .collect();
        if !real_types.is_empty() || !self.enum_types.is_empty() {
            x.push_str("  <TypeDefinitions>\n");
            for t in &real_types {
                let _ = writeln!(
                    x,
                    r#"    <SimpleType name="{}" description="{}"><Real quantity="{}" unit="{}"/></SimpleType>"#,
                    e(t.name),
                    e(t.description),
                    e(t.quantity),
                    e(t.unit)
                );
            }
            for t in self.enum_types {
                let _ = writeln!(x, r#"    <SimpleType name="{}">"#, e(t.name));
                x.push_str("      <Enumeration>\n");
                for (i, (name, desc)) in t.items.iter().enumerate() {
                    let _ = writeln!(
                        x,
                        r#"        <Item name="{}" value="{}" description="{}"/>"#,
                        e(name),
                        i + 1,
                        e(desc)
                    );
                }
                x.push_str("      </Enumeration>\n    </SimpleType>\n");
            }
            x.push_str("  </TypeDefinitions>\n");
        }
        self.write_log_categories_and_experiment(&mut x);
        x.push_str("  <ModelVariables>\n");
        let index = self.fmi2_indices();
        for (vr, v) in self.variables.iter().enumerate() {
            if !v.in_fmi2() {
                continue;
            }
            let (causality, variability) = causality_variability(v);
            let initial = initial_attribute(v);
            let _ = writeln!(
                x,
                r#"    <ScalarVariable name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}>"#,
                e(v.name),
                e(v.description)
            );
            let body = format!("<{}{}/>", v.kind.element_name(2), type_attributes(v, 2));
            let _ = writeln!(x, "      {body}\n    </ScalarVariable>");
        }
        x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
        for (vr, v) in self.outputs() {
            let Some(i) = index[vr] else { continue };
            let _ = writeln!(
                x,
                r#"      <Unknown index="{i}"{}/>"#,
                dependencies_attribute(v, &index)
            );
        }
        x.push_str("    </Outputs>\n");
        let states = self.states();
        if !states.is_empty() {
            x.push_str("    <Derivatives>\n");
            for (_, der) in states {
                let deps = self
                    .variable(der)
                    .map(|v| dependencies_attribute(v, &index))
                    .unwrap_or_default();
                let i = index[der as usize].unwrap_or_default();
                let _ = writeln!(x, r#"      <Unknown index="{i}"{deps}/>"#);
            }
            x.push_str("    </Derivatives>\n");
        }
        x.push_str("    <InitialUnknowns>\n");
        for (v, i) in self.variables.iter().zip(&index) {
            if let (false, Some(i)) = (v.is_settable(), i) {
                let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
            }
        }
        x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
        x
    }

    /// modelDescription.xml of the FMI 3.0 FMU, generated from the same table as
    /// [`ModelDescription::to_xml`]: the same value references, names, units, bounds and start
    /// values; Real → Float64, Integer → Int32, the instantiation token is the GUID.
    /// Co-simulation (no event mode, no intermediate update, no early return) and, where the
    /// table declares states, Model Exchange beside it: the derivative rows carry `derivative`
    /// (the state's value reference) and are listed as `<ContinuousStateDerivative>`. The
    /// ModelStructure lists the outputs and derivatives with their dependencies (value
    /// references of inputs and continuous states) and the initial unknowns (outputs,
    /// derivatives and calculated parameters).
    pub fn to_xml3(&self, generation_tool: &str) -> String {
        let mut x = String::new();
        let e = xml_escape;
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}" description="{}" author="{}" version="{}" copyright="{}" license="{}" generationTool="{}" variableNamingConvention="flat">"#,
            e(self.model_name),
            e(self.guid),
            e(self.description),
            e(self.author),
            e(self.version),
            e(self.copyright),
            e(self.license),
            e(generation_tool)
        );
        if self.model_exchange {
            let _ = writeln!(
                x,
                r#"  <ModelExchange modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="{}" canSerializeFMUState="{}" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>"#,
                e(self.model_identifier),
                self.can_get_and_set_fmu_state,
                self.can_serialize_fmu_state
            );
        }
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="{}" canSerializeFMUState="{}" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="{iu}" mightReturnEarlyFromDoStep="{iu}" canReturnEarlyAfterIntermediateUpdate="{iu}" hasEventMode="false" providesEvaluateDiscreteStates="false"/>"#,
            e(self.model_identifier),
            self.can_get_and_set_fmu_state,
            self.can_serialize_fmu_state,
            iu = self.intermediate_update
        );
        self.write_units(&mut x);
        let mut real_types = self.real_types();
        if !real_types.iter().any(|t| t.name == TIME_TYPE.name) {
            real_types.push(&TIME_TYPE);
        }
        x.push_str("  <TypeDefinitions>\n");
        for t in &real_types {
            let _ = writeln!(
                x,
                r#"    <Float64Type name="{}" description="{}" quantity="{}" unit="{}"/>"#,
                e(t.name),
                e(t.description),
                e(t.quantity),
                e(t.unit)
            );
        }
        for t in self.enum_types {
            let _ = writeln!(x, r#"    <EnumerationType name="{}">"#, e(t.name));
            for (i, (name, desc)) in t.items.iter().enumerate() {
                let _ = writeln!(
                    x,
                    r#"      <Item name="{}" value="{}" description="{}"/>"#,
                    e(name),
                    i + 1,
                    e(desc)
                );
            }
            x.push_str("    </EnumerationType>\n");
        }
        x.push_str("  </TypeDefinitions>\n");
        self.write_log_categories_and_experiment(&mut x);
        x.push_str("  <ModelVariables>\n");
        let _ = writeln!(
            x,
            r#"    <Float64 name="time" valueReference="{TIME_VALUE_REFERENCE}" description="Simulation time" causality="independent" variability="continuous" declaredType="{}" quantity="{}" unit="{}"/>"#,
            e(TIME_TYPE.name),
            e(TIME_TYPE.quantity),
            e(TIME_TYPE.unit)
        );
        for (vr, v) in self.variables.iter().enumerate() {
            let (causality, variability) = causality_variability(v);
            let initial = initial_attribute(v);
            let head = format!(
                r#"name="{}" valueReference="{vr}" description="{}" causality="{causality}" variability="{variability}"{initial}"#,
                e(v.name),
                e(v.description)
            );
            let name = v.kind.element_name(3);
            let attributes = type_attributes(v, 3);
            let element = match v.dimension {
                None => format!("<{name} {head}{attributes}/>"),
                Some(size) => format!(
                    r#"<{name} {head}{attributes}><Dimension valueReference="{size}"/></{name}>"#
                ),
            };
            let _ = writeln!(x, "    {element}");
        }
        x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
        // 3.0 names the knowns by value reference: the inputs and the continuous states (the
        // table's dependencies are on nothing else).
        let deps = |v: &Variable| match v.dependencies {
            None => String::new(),
            Some(vrs) => {
                let list: Vec<String> = vrs.iter().map(|k| k.to_string()).collect();
                format!(r#" dependencies="{}""#, list.join(" "))
            }
        };
        for (vr, v) in self.outputs() {
            let _ = writeln!(x, r#"    <Output valueReference="{vr}"{}/>"#, deps(v));
        }
        for (_, der) in self.states() {
            let d = self.variable(der).map(deps).unwrap_or_default();
            let _ = writeln!(
                x,
                r#"    <ContinuousStateDerivative valueReference="{der}"{d}/>"#
            );
        }
        for (vr, v) in self.variables.iter().enumerate() {
            if matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            ) || v.derivative_of.is_some()
            {
                let _ = writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#);
            }
        }
        x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
        x
    }

    /// UnitDefinitions (the same element in FMI 2.0 and 3.0).
    fn write_units(&self, x: &mut String) {
        let e = xml_escape;
        x.push_str("  <UnitDefinitions>\n");
        for u in self.units {
            let mut base = String::new();
            for (label, exp) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("A", u.a)] {
                if exp != 0 {
                    let _ = write!(base, r#" {label}="{exp}""#);
                }
            }
            let mut display = String::new();
            for du in u.display_units {
                let _ = write!(
                    display,
                    r#"<DisplayUnit name="{}" factor="{}"/>"#,
                    e(du.name),
                    fmt_real(du.factor)
                );
            }
            let _ = writeln!(
                x,
                r#"    <Unit name="{}"><BaseUnit{base}/>{display}</Unit>"#,
                e(u.name)
            );
        }
        x.push_str("  </UnitDefinitions>\n");
    }

    /// LogCategories and DefaultExperiment (the same elements in FMI 2.0 and 3.0).
    fn write_log_categories_and_experiment(&self, x: &mut String) {
        let e = xml_escape;
        x.push_str(r#"  <LogCategories>"#);
        x.push('\n');
        for (name, desc) in super::instance::LOG_CATEGORIES {
            let _ = writeln!(
                x,
                r#"    <Category name="{}" description="{}"/>"#,
                e(name),
                e(desc)
            );
        }
        x.push_str("  </LogCategories>\n");
        let d = &self.default_experiment;
        let tolerance = d
            .tolerance
            .map(|t| format!(r#" tolerance="{}""#, fmt_real(t)))
            .unwrap_or_default();
        let _ = writeln!(
            x,
            r#"  <DefaultExperiment startTime="{}" stopTime="{}"{tolerance} stepSize="{}"/>"#,
            fmt_real(d.start_time),
            fmt_real(d.stop_time),
            fmt_real(d.step_size)
        );
    }

    /// documentation/index.html, generated from the same table as the XML: the model's own
    /// text `documentation` (an HTML fragment: what the model is, its variants and their
    /// limits; kept out of the description so that the FMU binary does not carry it), then the
    /// parameters (name, meaning, unit, default, valid range, value reference), the calculated
    /// parameters and outputs, the enumeration labels, the Real types and units.
    pub fn to_html(&self, documentation: &str) -> String {
        let e = xml_escape;
        let mut h = String::new();
        let _ = writeln!(
            h,
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title>\
             <style>body{{font-family:sans-serif;max-width:60em;margin:auto}}\
             td,th{{border:1px solid #ccc;padding:2px 6px}}table{{border-collapse:collapse}}\
             </style></head><body><h1>{0}</h1><p>{1}</p>",
            e(self.model_name),
            e(self.description)
        );
        h.push_str(documentation);
        let unit = |v: &Variable| match v.kind {
            Kind::Real { ty, .. } => format!("{} ({})", e(ty.unit), e(ty.quantity)),
            _ => String::new(),
        };
        h.push_str(
            "<h2>Parameters and inputs</h2><p>Valid ranges are inclusive, as FMI's min and max; \
             a value outside is refused by fmi2Set with a message, and some combinations are \
             refused as such (the message names the parameters). Inputs (marked) may also be set \
             in step mode and hold over the next step; their default 0 is off.</p>\
             <table><tr><th>name</th><th>meaning</th><th>unit (quantity)</th><th>default</th>\
             <th>valid</th><th>vr</th></tr>\n",
        );
        for (vr, v) in self.variables.iter().enumerate() {
            if !v.is_settable() {
                continue;
            }
            let meaning = if v.is_input() {
                format!("(input) {}", v.description)
            } else if v.is_structural() {
                format!(
                    "(structural parameter, FMI 3.0 only: set with fmi3SetUInt64 in configuration \
                     mode) {}",
                    v.description
                )
            } else {
                v.description.to_string()
            };
            let (default, valid) = match v.kind {
                Kind::Real { start, bounds, .. } => (
                    start.map(fmt_real).unwrap_or_default(),
                    range_text(bounds, v.name, false),
                ),
                Kind::Integer { start, bounds } => (
                    start.map(|s| s.to_string()).unwrap_or_default(),
                    range_text(bounds, v.name, true),
                ),
                Kind::UInt64 { start, bounds } => (
                    start.map(|s| s.to_string()).unwrap_or_default(),
                    range_text(bounds, v.name, true),
                ),
                Kind::Boolean { start } => (
                    start.map(|s| s.to_string()).unwrap_or_default(),
                    "true, false".to_string(),
                ),
                Kind::Enumeration { start, ty } => (
                    start
                        .map(|s| {
                            let label = ty.items.get((s - 1) as usize).map_or("?", |i| i.0);
                            format!("{s} ({label})")
                        })
                        .unwrap_or_default(),
                    ty.items
                        .iter()
                        .enumerate()
                        .map(|(i, (label, _))| format!("{} = {label}", i + 1))
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
            };
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                 <td>{vr}</td></tr>",
                e(v.name),
                e(&meaning),
                unit(v),
                e(&default),
                e(&valid)
            );
        }
        h.push_str("</table>\n");
        for (title, causality) in [
            ("Calculated parameters", Causality::CalculatedParameter),
            ("Outputs", Causality::Output),
            (
                "State derivatives (Model Exchange; readable in co-simulation too)",
                Causality::Local,
            ),
        ] {
            if !self.variables.iter().any(|v| v.causality == causality) {
                continue;
            }
            let _ = writeln!(
                h,
                "<h2>{title}</h2><table><tr><th>name</th><th>meaning</th>\
                 <th>unit (quantity)</th><th>type</th><th>vr</th></tr>"
            );
            for (vr, v) in self.variables.iter().enumerate() {
                if v.causality == causality {
                    // An array (FMI 3.0 only) shows its length's structural parameter.
                    let ty = match v.dimension.and_then(|d| self.variable(d)) {
                        Some(size) => format!("{}[{}] (FMI 3.0 array)", v.type_name(), size.name),
                        None => v.type_name().to_string(),
                    };
                    let _ = writeln!(
                        h,
                        "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td>\
                         <td>{vr}</td></tr>",
                        e(v.name),
                        e(v.description),
                        unit(v),
                        e(&ty)
                    );
                }
            }
            h.push_str("</table>\n");
        }
        if !self.enum_types.is_empty() {
            h.push_str("<h2>Enumerations</h2>\n");
            for t in self.enum_types {
                let _ = writeln!(
                    h,
                    "<h3>{}</h3><table><tr><th>value</th><th>label</th><th>meaning</th></tr>",
                    e(t.name)
                );
                for (i, (label, desc)) in t.items.iter().enumerate() {
                    let _ = writeln!(
                        h,
                        "<tr><td>{}</td><td><code>{}</code></td><td>{}</td></tr>",
                        i + 1,
                        e(label),
                        e(desc)
                    );
                }
                h.push_str("</table>\n");
            }
        }
        h.push_str(
            "<h2>Types</h2><table><tr><th>declared type</th><th>quantity</th><th>unit</th>\
             <th>meaning</th></tr>\n",
        );
        for t in self.real_types() {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                e(t.name),
                e(t.quantity),
                e(t.unit),
                e(t.description)
            );
        }
        h.push_str(
            "</table>\n<h2>Units</h2><table><tr><th>unit</th><th>SI base units</th>\
             <th>display units</th></tr>\n",
        );
        for u in self.units {
            let base: Vec<String> = [("kg", u.kg), ("m", u.m), ("s", u.s), ("A", u.a)]
                .iter()
                .filter(|(_, x)| *x != 0)
                .map(|(b, x)| format!("{b}^{x}"))
                .collect();
            let display: Vec<String> = u
                .display_units
                .iter()
                .map(|d| {
                    format!(
                        "{0} (1 {1} = {2} {0})",
                        e(d.name),
                        e(u.name),
                        fmt_real(d.factor)
                    )
                })
                .collect();
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                e(u.name),
                if base.is_empty() {
                    "dimensionless".to_string()
                } else {
                    base.join(" ")
                },
                display.join("; ")
            );
        }
        let _ = writeln!(
            h,
            "</table>\n<p>Version {}. {}. License: {}. Author: {}.</p></body></html>",
            e(self.version),
            e(self.copyright),
            e(self.license),
            e(self.author)
        );
        h
    }

    /// The Real types the variables use, each once, in order of first use. Two different types
    /// under one name would make the XML ambiguous: that panics (a test generates every XML).
    pub fn real_types(&self) -> Vec<&'static RealType> {
        let mut types: Vec<&'static RealType> = Vec::new();
        for v in self.variables {
            if let Kind::Real { ty, .. } = v.kind {
                match types.iter().find(|t| t.name == ty.name) {
                    Some(t) => assert!(
                        **t == *ty,
                        "{}: two Real types are named {}",
                        self.model_name,
                        ty.name
                    ),
                    None => types.push(ty),
                }
            }
        }
        types
    }

    fn outputs(&self) -> impl Iterator<Item = (usize, &Variable)> {
        self.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
    }
}

/// ` dependencies="i j"` (FMI 2.0: 1-based indices into ModelVariables, `index`) of a row that
/// declares them; empty otherwise.
fn dependencies_attribute(v: &Variable, index: &[Option<usize>]) -> String {
    match v.dependencies {
        None => String::new(),
        Some(vrs) => {
            let list: Vec<String> = vrs
                .iter()
                .filter_map(|&vr| index.get(vr as usize).copied().flatten())
                .map(|i| i.to_string())
                .collect();
            format!(r#" dependencies="{}""#, list.join(" "))
        }
    }
}

/// The `initial` attribute, the same in FMI 2.0 and 3.0: a parameter is exact, an input has
/// none (its start is required instead), the rest are calculated.
fn initial_attribute(v: &Variable) -> &'static str {
    match v.causality {
        Causality::Parameter | Causality::StructuralParameter => r#" initial="exact""#,
        Causality::Input => "",
        _ => r#" initial="calculated""#,
    }
}

/// The type-specific attributes of a variable's element, each with a leading space: declared
/// type, quantity and unit, bounds, `derivative` (FMI 2.0: the state's 1-based index, 3.0: its
/// value reference; `version` says which), start.
fn type_attributes(v: &Variable, version: u8) -> String {
    let e = xml_escape;
    match v.kind {
        Kind::Real { start, ty, bounds } => {
            let mut a = format!(
                r#" declaredType="{}" quantity="{}" unit="{}""#,
                e(ty.name),
                e(ty.quantity),
                e(ty.unit)
            );
            push_bounds(&mut a, bounds);
            if let Some(state) = v.derivative_of {
                let reference = if version == 2 { state + 1 } else { state };
                let _ = write!(a, r#" derivative="{reference}""#);
            }
            if let Some(s) = start {
                let _ = write!(a, r#" start="{}""#, fmt_real(s));
            }
            a
        }
        Kind::Integer { start, bounds } => integer_attributes(bounds, start),
        Kind::UInt64 { start, bounds } => integer_attributes(bounds, start),
        Kind::Boolean { start } => start.map_or(String::new(), |s| format!(r#" start="{s}""#)),
        Kind::Enumeration { start, ty } => {
            let mut a = format!(r#" declaredType="{}""#, e(ty.name));
            if let Some(s) = start {
                let _ = write!(a, r#" start="{s}""#);
            }
            a
        }
    }
}

/// The XML causality and variability of a row (the same words in FMI 2.0 and 3.0).
fn causality_variability(v: &Variable) -> (&'static str, &'static str) {
    let causality = match v.causality {
        Causality::Parameter => "parameter",
        Causality::StructuralParameter => "structuralParameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    };
    let variability = match v.variability {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Continuous => "continuous",
        Variability::Discrete => "discrete",
    };
    (causality, variability)
}

/// ` min="…" max="…" start="…"` of an integer variable.
fn integer_attributes(b: Bounds, start: Option<impl std::fmt::Display>) -> String {
    let mut a = integer_bounds(b);
    if let Some(s) = start {
        let _ = write!(a, r#" start="{s}""#);
    }
    a
}

/// ` min="…" max="…"` of an integer variable.
fn integer_bounds(b: Bounds) -> String {
    let mut a = String::new();
    if let Some(min) = b.min {
        let _ = write!(a, r#" min="{}""#, min as i64);
    }
    if let Some(max) = b.max {
        let _ = write!(a, r#" max="{}""#, max as i64);
    }
    a
}

fn push_bounds(a: &mut String, b: Bounds) {
    if let Some(min) = b.min {
        let _ = write!(a, r#" min="{}""#, fmt_real(min));
    }
    if let Some(max) = b.max {
        let _ = write!(a, r#" max="{}""#, fmt_real(max));
    }
}

/// A valid range in words with ≤ (`1e-12 ≤ phi ≤ 0.5`; "any finite value" without bounds).
fn range_text(b: Bounds, name: &str, integer: bool) -> String {
    if b == Bounds::NONE {
        return "any finite value".to_string();
    }
    b.describe(name, integer).replace("<=", "\u{2264}")
}

/// The value reference of FMI 3.0's independent variable `time` (3.0 requires one; 2.0 has
/// none). Outside every table (the tables' value references are their row indices), so adding
/// rows never moves it; fmi3GetFloat64 reads the instance time through it.
pub const TIME_VALUE_REFERENCE: u32 = 1_000_000;

/// The declared type of `time` (the tables' SI time type where they have one of that name).
pub static TIME_TYPE: RealType = RealType {
    name: "Time",
    quantity: "Time",
    unit: "s",
    description: "Time (SI)",
};

/// Shortest round-trip representation of a real (Rust's `{:?}` for f64 is round-trip exact).
pub fn fmt_real(x: f64) -> String {
    let s = format!("{x:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}
