//! The checked-in modelDescription/*.xml equal what the variable tables generate, and every
//! value reference, type, causality, variability, unit and start value in the XML agrees with the
//! Rust table. The XML's min/max agree with each model's own validation.

use chargedgas::fmi::description::{Causality, Kind, Variability};
use chargedgas::fmi::{ModelDescription, ParameterValues, Value};
use chargedgas::fmus::{FMU_TYPES, GENERATION_TOOL};
use std::path::Path;

fn descriptions() -> Vec<&'static ModelDescription> {
    FMU_TYPES.iter().map(|t| (t.description)()).collect()
}

#[test]
fn checked_in_xml_matches_the_tables() {
    for d in descriptions() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("modelDescription")
            .join(format!("{}.xml", d.model_identifier));
        let checked_in =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            checked_in == d.to_xml(GENERATION_TOOL),
            "{} drifted from the table: run `cargo run --release --bin package_fmus -- --write-xml`",
            path.display()
        );
    }
}

#[test]
fn xml_agrees_with_the_table_variable_by_variable() {
    for d in descriptions() {
        let xml = d.to_xml(GENERATION_TOOL);
        let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
        assert_eq!(root.attribute("guid"), Some(d.guid));
        let cs = root
            .children()
            .find(|n| n.has_tag_name("CoSimulation"))
            .expect("CoSimulation element");
        assert_eq!(cs.attribute("modelIdentifier"), Some(d.model_identifier));
        assert_eq!(
            cs.attribute("canGetAndSetFMUstate"),
            Some(d.can_get_and_set_fmu_state.to_string().as_str())
        );
        let units: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("Unit"))
            .filter_map(|n| n.attribute("name"))
            .collect();
        let vars: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("ScalarVariable"))
            .collect();
        assert_eq!(vars.len(), d.variables.len());
        let mut names = std::collections::HashSet::new();
        for (vr, (node, var)) in vars.iter().zip(d.variables).enumerate() {
            assert!(names.insert(var.name), "duplicate name {}", var.name);
            assert_eq!(node.attribute("name"), Some(var.name));
            assert_eq!(
                node.attribute("valueReference"),
                Some(vr.to_string().as_str())
            );
            assert_eq!(d.value_reference(var.name), Some(vr as u32));
            let causality = match var.causality {
                Causality::Parameter => "parameter",
                Causality::CalculatedParameter => "calculatedParameter",
                Causality::Output => "output",
            };
            assert_eq!(node.attribute("causality"), Some(causality), "{}", var.name);
            let variability = match var.variability {
                Variability::Fixed => "fixed",
                Variability::Tunable => "tunable",
                Variability::Continuous => "continuous",
                Variability::Discrete => "discrete",
            };
            assert_eq!(
                node.attribute("variability"),
                Some(variability),
                "{}",
                var.name
            );
            let ty = node.first_element_child().expect("type element");
            assert_eq!(ty.tag_name().name(), var.type_name(), "{}", var.name);
            match var.kind {
                Kind::Real { start, unit, .. } => {
                    assert_eq!(ty.attribute("unit"), (!unit.is_empty()).then_some(unit));
                    if !unit.is_empty() {
                        assert!(
                            units.contains(&unit),
                            "unit {unit} of {} undefined",
                            var.name
                        );
                    }
                    let parsed = ty.attribute("start").map(|s| s.parse::<f64>().unwrap());
                    assert_eq!(parsed, start, "{}", var.name);
                }
                Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => {
                    let parsed = ty.attribute("start").map(|s| s.parse::<i32>().unwrap());
                    assert_eq!(parsed, start, "{}", var.name);
                }
                Kind::Boolean { start } => {
                    let parsed = ty.attribute("start").map(|s| s == "true");
                    assert_eq!(parsed, start, "{}", var.name);
                }
            }
        }
    }
}

#[test]
fn table_bounds_agree_with_model_validation() {
    for ty in &FMU_TYPES {
        let d = (ty.description)();
        let defaults = ParameterValues::defaults(d);
        (ty.validate)(&defaults).expect("defaults are valid");
        for (vr, var) in d.variables.iter().enumerate() {
            let Kind::Real { bounds, .. } = var.kind else {
                continue;
            };
            if !var.is_parameter() {
                continue;
            }
            let with = |x: f64| {
                let mut p = defaults.clone();
                p.set(vr as u32, Value::Real(x));
                (ty.validate)(&p)
            };
            if let Some(min) = bounds.min {
                let below = min - 1e-9 * min.abs().max(1e-3);
                assert!(with(below).is_err(), "{} = {below} accepted", var.name);
            }
            if let Some(max) = bounds.max {
                assert!(with(max).is_ok(), "{} = {max} refused", var.name);
                let above = max + 1e-9 * max.abs().max(1e-3);
                assert!(with(above).is_err(), "{} = {above} accepted", var.name);
            }
        }
    }
}

#[test]
fn every_declared_type_is_defined() {
    for d in descriptions() {
        let xml = d.to_xml(GENERATION_TOOL);
        let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
        let defined: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("SimpleType"))
            .filter_map(|n| n.attribute("name"))
            .collect();
        for n in doc
            .descendants()
            .filter(|n| n.has_attribute("declaredType"))
        {
            let ty = n.attribute("declaredType").unwrap_or_default();
            assert!(
                defined.contains(&ty),
                "{}: declaredType {ty} is not in TypeDefinitions",
                d.model_identifier
            );
        }
    }
}
