//! The checked-in modelDescription/*.xml equal what the variable tables generate, and every
//! value reference, type, causality, variability, unit and start value in the XML agrees with the
//! Rust table. The XML's min/max are exactly what fmi2Set accepts; every Real has a quantity and
//! a defined unit; the metadata (default experiment, author, license, documentation) is clean.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::description::{Causality, Kind, Variability};
use chargedgas::fmi::importer::Importer;
use chargedgas::fmi::{ModelDescription, ParameterValues, Value};
use chargedgas::fmus::{kinetic, md, FMU_TYPES, GENERATION_TOOL};
use chargedgas::params::ranges;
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
        // FMI 2.0 has no arrays and no structural parameters: those rows are left out.
        let rows2: Vec<(usize, &chargedgas::fmi::Variable)> = d
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.in_fmi2())
            .collect();
        assert_eq!(vars.len(), rows2.len());
        let mut names = std::collections::HashSet::new();
        for (node, &(vr, var)) in vars.iter().zip(&rows2) {
            assert!(names.insert(var.name), "duplicate name {}", var.name);
            assert_eq!(node.attribute("name"), Some(var.name));
            assert_eq!(
                node.attribute("valueReference"),
                Some(vr.to_string().as_str())
            );
            assert_eq!(d.value_reference(var.name), Some(vr as u32));
            let causality = match var.causality {
                Causality::Parameter => "parameter",
                Causality::StructuralParameter => unreachable!("not in FMI 2.0"),
                Causality::CalculatedParameter => "calculatedParameter",
                Causality::Input => "input",
                Causality::Output => "output",
                Causality::Local => "local",
            };
            assert_eq!(node.attribute("causality"), Some(causality), "{}", var.name);
            // FMI 2.0: an input carries a start value and no `initial`.
            if var.causality == Causality::Input {
                assert_eq!(node.attribute("initial"), None, "{}", var.name);
                assert_eq!(
                    node.first_element_child()
                        .and_then(|t| t.attribute("start")),
                    Some("0"),
                    "{}",
                    var.name
                );
            }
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
                Kind::Real { start, ty: rt, .. } => {
                    assert_eq!(ty.attribute("unit"), Some(rt.unit), "{}", var.name);
                    assert_eq!(ty.attribute("quantity"), Some(rt.quantity), "{}", var.name);
                    assert_eq!(ty.attribute("declaredType"), Some(rt.name), "{}", var.name);
                    assert!(
                        units.contains(&rt.unit),
                        "unit {} of {} undefined",
                        rt.unit,
                        var.name
                    );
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
                Kind::UInt64 { .. } => unreachable!("not in FMI 2.0"),
            }
        }
    }
}

/// A parameter's value reference, name, whether it is an Integer, and its XML min and max.
type XmlBound = (u32, String, bool, Option<f64>, Option<f64>);

/// Every Real and Integer parameter's XML min/max (read from the generated XML, not the table).
fn xml_bounds(d: &ModelDescription) -> Vec<XmlBound> {
    let xml = d.to_xml(GENERATION_TOOL);
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    doc.descendants()
        .filter(|n| {
            n.has_tag_name("ScalarVariable") && n.attribute("causality") == Some("parameter")
        })
        .filter_map(|n| {
            let ty = n.first_element_child()?;
            let integer = match ty.tag_name().name() {
                "Real" => false,
                "Integer" => true,
                _ => return None,
            };
            let bound = |a| {
                ty.attribute(a)
                    .map(|s: &str| s.parse::<f64>().expect("number"))
            };
            Some((
                n.attribute("valueReference")?.parse().ok()?,
                n.attribute("name")?.to_string(),
                integer,
                bound("min"),
                bound("max"),
            ))
        })
        .collect()
}

/// fmi2Set of one value on a fresh instance with every other parameter at its default:
/// `Ok(())` or the message it was refused with.
fn set_one(d: &ModelDescription, vr: u32, integer: bool, x: f64) -> Result<(), String> {
    let f = Importer::new(&FMU_TYPES, d.guid).expect("instantiate");
    let status = if integer {
        f.set_integer(&[vr], &[x as i32])
    } else {
        f.set_real(&[vr], &[x])
    };
    match status {
        fmi2Status::OK => Ok(()),
        _ => Err(f.last_message()),
    }
}

/// The next representable value below / above `x` (integers: the next integer).
fn below(x: f64, integer: bool) -> f64 {
    if integer {
        x - 1.0
    } else {
        f64::from_bits(if x > 0.0 {
            x.to_bits() - 1
        } else if x == 0.0 {
            (-f64::MIN_POSITIVE * f64::EPSILON).to_bits()
        } else {
            x.to_bits() + 1
        })
    }
}
fn above(x: f64, integer: bool) -> f64 {
    if integer {
        x + 1.0
    } else {
        -below(-x, false)
    }
}

#[test]
fn xml_min_and_max_are_exactly_what_fmi2set_accepts() {
    // At the XML's min and max fmi2Set accepts the value (or refuses it only as a combination
    // with another parameter's default, naming that one); one representable value outside
    // (one integer for Integers) it refuses, naming this parameter and its valid range.
    let mut checked = 0;
    for ty in &FMU_TYPES {
        let d = (ty.description)();
        for (vr, name, integer, min, max) in xml_bounds(d) {
            for (end, outside) in [
                (min, min.map(|m| below(m, integer))),
                (max, max.map(|m| above(m, integer))),
            ] {
                let (Some(end), Some(outside)) = (end, outside) else {
                    continue;
                };
                if integer && (outside < f64::from(i32::MIN) || outside > f64::from(i32::MAX)) {
                    continue;
                }
                if let Err(msg) = set_one(d, vr, integer, end) {
                    assert!(
                        msg.contains("(refused:")
                            && !msg.starts_with(&format!("parameter {name} =")),
                        "{}: {name} = {end} (an XML bound) refused: {msg}",
                        d.model_name
                    );
                    eprintln!(
                        "{}: {name} = {end} refused as a combination: {msg}",
                        d.model_name
                    );
                }
                let msg = set_one(d, vr, integer, outside).err().unwrap_or_else(|| {
                    panic!(
                        "{}: {name} = {outside:e} (outside the XML's bounds) accepted",
                        d.model_name
                    )
                });
                assert!(
                    named(&msg) == Some(name.as_str()) && msg.contains("valid:"),
                    "{}: {msg}",
                    d.model_name
                );
                checked += 1;
            }
        }
    }
    // phi, K, E, D, C_dq, eta, T0_star, d0, m0, v_ref: 2 ends each, twice; rtol 2; MD 10 more.
    assert!(checked >= 54, "only {checked} bounds checked");
}

#[test]
fn every_strict_physical_bound_has_a_documented_smallest_value() {
    // FMI's min is inclusive: where physics says 0 < x, the range says smallest accepted value.
    for r in ranges::ALL.iter().chain([
        &ranges::CLUSTER_CUTOFF,
        &ranges::FLOW_CELL,
        &ranges::COULOMB_ACCURACY,
    ]) {
        assert!(r.lo_inclusive, "{} has an exclusive lower end", r.name);
        assert!(
            r.hi_inclusive || r.hi.is_infinite(),
            "{} has an exclusive upper end",
            r.name
        );
        assert!(r.contains(r.lo), "{} refuses its own min {}", r.name, r.lo);
    }
    assert_eq!(ranges::PHI.lo, ranges::PHI_MIN);
    const {
        assert!(
            ranges::PHI.lo > 0.0 && ranges::CLUSTER_CUTOFF.lo > 0.0 && ranges::FLOW_CELL.lo > 0.0
        )
    };
}

#[test]
fn the_coulomb_accuracy_range_is_the_solvers_for_every_valid_phi_and_n() {
    use chargedgas::md::coulomb::estimate::relative_from_absolute;
    let r = ranges::COULOMB_ACCURACY;
    // The densest valid box (phi = 0.5) has the smallest mean spacing: the solvers' floor on the
    // absolute error, 1e-10/a², is largest there; the FMU's min is accepted even there...
    for phi in [ranges::PHI.hi, 0.076, 1e-3] {
        for n in [2usize, 2000, 2_000_000] {
            let l = (n as f64 * std::f64::consts::PI / (6.0 * phi)).cbrt();
            if l <= 2.0 {
                continue;
            }
            for x in [r.lo, r.hi] {
                assert!(
                    relative_from_absolute(x, l, n).is_ok(),
                    "coulomb_accuracy = {x} refused by the solvers at phi = {phi}, N = {n}"
                );
            }
            assert!(relative_from_absolute(above(r.hi, false), l, n).is_err());
        }
    }
    // ...and the old XML min (1e-12, the solvers' absolute floor) is not: it depends on phi.
    let l = (2000.0 * std::f64::consts::PI / (6.0 * 0.076_f64)).cbrt();
    assert!(relative_from_absolute(1e-12, l, 2000).is_err());
    assert_eq!(r.lo, 1e-10);
    let d = &md::DESCRIPTION;
    let vr = d.value_reference("coulomb_accuracy").unwrap();
    assert!(set_one(d, vr, false, 1e-12).is_err());
}

#[test]
fn the_validate_of_each_fmu_type_agrees_with_fmi2set() {
    // FmuType::validate (what tools and tests call) is fmi2Set's check: bounds, then model.
    for ty in &FMU_TYPES {
        let d = (ty.description)();
        let defaults = ParameterValues::defaults(d);
        (ty.validate)(&defaults).expect("defaults are valid");
        for (vr, name, integer, min, _) in xml_bounds(d) {
            let Some(min) = min else { continue };
            let mut p = defaults.clone();
            let x = below(min, integer);
            p.set(
                vr,
                if integer {
                    Value::Integer(x as i32)
                } else {
                    Value::Real(x)
                },
            );
            assert!(
                (ty.validate)(&p).is_err(),
                "{name} = {x} accepted by validate"
            );
        }
    }
}

#[test]
fn every_real_has_a_quantity_and_a_unit_and_every_unit_is_defined() {
    for d in descriptions() {
        let xml = d.to_xml(GENERATION_TOOL);
        let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
        let units: Vec<roxmltree::Node> = doc
            .descendants()
            .filter(|n| n.has_tag_name("Unit"))
            .collect();
        let unit_names: Vec<&str> = units.iter().filter_map(|n| n.attribute("name")).collect();
        let mut used = std::collections::HashSet::new();
        for real in doc.descendants().filter(|n| n.has_tag_name("Real")) {
            let owner = real
                .parent()
                .and_then(|p| p.attribute("name"))
                .unwrap_or("?");
            let unit = real
                .attribute("unit")
                .unwrap_or_else(|| panic!("{}: {owner} has no unit", d.model_name));
            assert!(
                real.attribute("quantity").is_some_and(|q| !q.is_empty()),
                "{}: {owner} has no quantity",
                d.model_name
            );
            assert!(
                unit_names.contains(&unit),
                "{}: unit {unit} of {owner} is not in UnitDefinitions",
                d.model_name
            );
            used.insert(unit);
            if let Some(du) = real.attribute("displayUnit") {
                let defined = units.iter().any(|u| {
                    u.attribute("name") == Some(unit)
                        && u.children().any(|c| c.attribute("name") == Some(du))
                });
                assert!(
                    defined,
                    "{}: displayUnit {du} of {owner} undefined",
                    d.model_name
                );
            }
        }
        // Dimensionless outputs say so; the display units importers are promised exist.
        let unit_of = |name: &str| {
            doc.descendants()
                .find(|n| n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(name))
                .and_then(|n| n.first_element_child())
                .and_then(|t| t.attribute("unit"))
        };
        for name in [
            "B", "phi", "t_star", "n_star", "T_star", "dq2_star", "d_star", "m_star",
        ] {
            assert_eq!(unit_of(name), Some("1"), "{}: {name}", d.model_name);
        }
        for (unit, display) in [("m", "mm"), ("m", "\u{b5}m"), ("s", "ms")] {
            let u = units
                .iter()
                .find(|u| u.attribute("name") == Some(unit))
                .expect(unit);
            let du = u
                .children()
                .find(|c| c.attribute("name") == Some(display))
                .unwrap_or_else(|| panic!("{}: no display unit {display}", d.model_name));
            let factor: f64 = du.attribute("factor").unwrap().parse().unwrap();
            assert_eq!(factor, if display == "\u{b5}m" { 1e6 } else { 1e3 });
        }
        for unit in used {
            assert!(d.units.iter().any(|u| u.name == unit));
        }
    }
    for name in ["D_f", "D_f_error", "Ma", "coulomb_accuracy", "dt_star"] {
        let v = &md::DESCRIPTION.variables[md::DESCRIPTION.value_reference(name).unwrap() as usize];
        assert_eq!(v.unit(), Some("1"), "{name}");
    }
}

#[test]
fn the_reduced_values_have_declared_types_of_their_own() {
    for d in descriptions() {
        let xml = d.to_xml(GENERATION_TOOL);
        let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
        for (name, ty) in [
            ("t_star", "ReducedTime"),
            ("n_star", "ReducedNumberDensity"),
            ("T_star", "ReducedTemperature"),
            ("dq2_star", "ReducedChargeVariance"),
            ("d_star", "ReducedLength"),
            ("m_star", "ReducedMass"),
            ("T0_star", "ReducedTemperature"),
            ("d", "Length"),
            ("T", "Energy"),
        ] {
            let real = doc
                .descendants()
                .find(|n| n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(name))
                .and_then(|n| n.first_element_child())
                .unwrap_or_else(|| panic!("{}: no {name}", d.model_name));
            assert_eq!(real.attribute("declaredType"), Some(ty), "{name}");
            let declared = doc
                .descendants()
                .find(|n| n.has_tag_name("SimpleType") && n.attribute("name") == Some(ty))
                .and_then(|n| n.first_element_child())
                .unwrap_or_else(|| panic!("{}: type {ty} undefined", d.model_name));
            assert_eq!(declared.attribute("unit"), real.attribute("unit"), "{ty}");
            assert_eq!(
                declared.attribute("quantity"),
                real.attribute("quantity"),
                "{ty}"
            );
        }
    }
}

#[test]
fn default_experiment_numbers_are_short_decimals_and_metadata_is_present() {
    for d in descriptions() {
        let xml = d.to_xml(GENERATION_TOOL);
        let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
        let root = doc.root_element();
        for attr in ["author", "copyright", "license", "version", "description"] {
            assert!(
                root.attribute(attr).is_some_and(|a| !a.is_empty()),
                "{}: no {attr}",
                d.model_name
            );
        }
        assert_eq!(root.attribute("license"), Some(env!("CARGO_PKG_LICENSE")));
        let de = doc
            .descendants()
            .find(|n| n.has_tag_name("DefaultExperiment"))
            .expect("DefaultExperiment");
        let mut numbers = Vec::new();
        for attr in ["startTime", "stopTime", "stepSize"] {
            let text = de.attribute(attr).expect(attr);
            let digits = text
                .split(['e', 'E'])
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            let significant = digits.trim_start_matches('0').trim_end_matches('0').len();
            assert!(significant <= 6, "{}: {attr}=\"{text}\"", d.model_name);
            numbers.push(text.parse::<f64>().unwrap());
        }
        let steps = (numbers[1] - numbers[0]) / numbers[2];
        assert!(
            (steps - steps.round()).abs() < 1e-9 && steps >= 1.0,
            "{}: {steps} steps",
            d.model_name
        );
    }
    assert_eq!(kinetic::DESCRIPTION.default_experiment.step_size, 0.0478);
}

/// Text as the HTML generator escapes it.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// The parameter a refusal names first (`… parameter phi = 1e-13 is invalid …` → `phi`).
fn named(msg: &str) -> Option<&str> {
    let rest = &msg[msg.find("parameter ")? + "parameter ".len()..];
    rest.split(" =").next()
}

#[test]
fn the_documentation_lists_every_parameter_with_unit_default_range_and_labels() {
    for d in descriptions() {
        let html = d.to_html(chargedgas::fmus::documentation(d));
        for v in d.variables {
            assert!(
                html.contains(&format!("<td><code>{}</code></td>", v.name)),
                "{}: {} missing",
                d.model_name,
                v.name
            );
            if !v.is_parameter() {
                continue;
            }
            let row = html
                .lines()
                .find(|l| l.starts_with(&format!("<tr><td><code>{}</code></td>", v.name)))
                .unwrap();
            match v.kind {
                Kind::Real { start, ty, bounds } => {
                    assert!(row.contains(ty.unit), "{row}");
                    assert!(row.contains(&chargedgas::fmi::description::fmt_real(start.unwrap())));
                    for b in [bounds.min, bounds.max].into_iter().flatten() {
                        assert!(row.contains(&chargedgas::params::num(b)), "{row}");
                    }
                }
                Kind::Enumeration { ty, .. } => {
                    for (i, (label, desc)) in ty.items.iter().enumerate() {
                        assert!(row.contains(&format!("{} = {label}", i + 1)), "{row}");
                        assert!(html.contains(&escape(desc)), "{desc}");
                    }
                }
                _ => {}
            }
        }
        assert!(html.contains(d.license) && html.contains(d.copyright));
    }
}

#[test]
fn md_m_star_is_the_kinetic_one_monomers_per_aggregate() {
    // Same row (name, type, description) in both tables, and on the MD N/N_agg = d_star^3.
    let row = |d: &ModelDescription| {
        let v = d.variables[d.value_reference("m_star").expect("m_star") as usize];
        (v.name, v.description, v.unit(), v.causality)
    };
    assert_eq!(row(&kinetic::DESCRIPTION), row(&md::DESCRIPTION));
    // Appended after mts_interval (40): every earlier value reference stays where it was.
    assert_eq!(md::DESCRIPTION.value_reference("m_star"), Some(41));
    let d = &md::DESCRIPTION;
    let f = Importer::new(&FMU_TYPES, d.guid).expect("MD");
    let vr = |n: &str| d.value_reference(n).unwrap();
    assert_eq!(f.set_integer(&[vr("N")], &[300]), fmi2Status::OK);
    // Sticky, slow grains: aggregates form within the step.
    assert_eq!(
        f.set_real(&[vr("D"), vr("T0_star")], &[278.0, 1e-2]),
        fmi2Status::OK,
        "{}",
        f.last_message()
    );
    assert_eq!(f.initialize(None), fmi2Status::OK, "{}", f.last_message());
    let (_, m0) = f.get_real(&[vr("m_star")]);
    assert_eq!(m0[0], 1.0);
    assert_eq!(
        f.do_step(0.0, 0.0478),
        fmi2Status::OK,
        "{}",
        f.last_message()
    );
    let (s, r) = f.get_real(&[vr("m_star"), vr("d_star")]);
    assert_eq!(s, fmi2Status::OK);
    let (_, n_agg) = f.get_integer(&[vr("N_agg")]);
    assert_eq!(r[0], 300.0 / f64::from(n_agg[0]));
    assert!((r[0] - r[1].powi(3)).abs() <= 1e-12 * r[0], "{r:?}");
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

/// The `<Unknown index>` values of a ModelStructure list.
fn unknowns(doc: &roxmltree::Document, list: &str) -> Vec<usize> {
    doc.descendants()
        .filter(|n| n.has_tag_name(list))
        .flat_map(|n| n.children().filter(|c| c.has_tag_name("Unknown")))
        .filter_map(|u| u.attribute("index")?.parse().ok())
        .collect()
}

#[test]
fn model_exchange_is_declared_by_the_kinetic_fmu_only_with_its_states_and_derivatives() {
    for d in descriptions() {
        let xml = d.to_xml(GENERATION_TOOL);
        let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
        let root = doc.root_element();
        let me = root.children().find(|n| n.has_tag_name("ModelExchange"));
        assert_eq!(me.is_some(), d.model_exchange, "{}", d.model_name);
        // Both interfaces in one file: ModelExchange comes first (the schema's order).
        let tags: Vec<&str> = root
            .children()
            .filter(|n| n.is_element())
            .map(|n| n.tag_name().name())
            .collect();
        assert_eq!(
            tags.iter().position(|t| *t == "CoSimulation"),
            Some(usize::from(d.model_exchange))
        );
        assert_eq!(root.attribute("numberOfEventIndicators"), Some("0"));
        let derivative_rows: Vec<(usize, usize)> = doc
            .descendants()
            .filter(|n| n.has_tag_name("ScalarVariable"))
            .filter_map(|sv| {
                let state = sv.first_element_child()?.attribute("derivative")?;
                let vr: usize = sv.attribute("valueReference")?.parse().ok()?;
                Some((state.parse().ok()?, vr + 1))
            })
            .collect();
        let derivatives = unknowns(&doc, "Derivatives");
        let initial = unknowns(&doc, "InitialUnknowns");
        assert_eq!(
            derivatives,
            derivative_rows.iter().map(|r| r.1).collect::<Vec<_>>(),
            "{}",
            d.model_name
        );
        for &(state, der) in &derivative_rows {
            assert!(initial.contains(&state) && initial.contains(&der));
        }
        if !d.model_exchange {
            assert!(derivative_rows.is_empty(), "{}", d.model_name);
            continue;
        }
        let me = me.unwrap();
        assert_eq!(me.attribute("modelIdentifier"), Some(d.model_identifier));
        assert_eq!(me.attribute("needsExecutionTool"), Some("false"));
        assert_eq!(
            me.attribute("completedIntegratorStepNotNeeded"),
            Some("true")
        );
        assert_eq!(me.attribute("canGetAndSetFMUstate"), Some("true"));
        assert_eq!(me.attribute("canSerializeFMUstate"), Some("true"));
        // The states are the reduced outputs n_star, T_star, dq2_star, in that order, then the
        // total monomer density (issue 9, appended at vr 42); their derivatives are local and
        // were appended after every earlier row (vr 28-30, 43).
        let names: Vec<(&str, &str)> = derivative_rows
            .iter()
            .map(|&(s, der)| (d.variables[s - 1].name, d.variables[der - 1].name))
            .collect();
        assert_eq!(
            names,
            [
                ("n_star", "der(n_star)"),
                ("T_star", "der(T_star)"),
                ("dq2_star", "der(dq2_star)"),
                ("monomer_density_star", "der(monomer_density_star)")
            ]
        );
        assert_eq!(kinetic::Var::DerNStar as u32, 28);
        assert_eq!(kinetic::Var::Heating as u32, 32);
        assert_eq!(kinetic::Var::DerMonomerDensityStar as u32, 43);
        assert_eq!(kinetic::Var::MStar as u32, 27);
        for &(_, der) in &derivative_rows {
            let v = &d.variables[der - 1];
            assert_eq!(v.causality, Causality::Local);
            assert_eq!(v.variability, Variability::Continuous);
            assert_eq!(v.unit(), Some("1/s"));
        }
    }
}

/// ModelStructure: every declared dependency of an output or a derivative is an input or a
/// continuous state (1-based indices), the kinetic FMU declares them for every row but t_star,
/// each derivative depends on exactly the inputs that enter its equation (docs/coupling.md),
/// and no input is an initial unknown.
#[test]
fn model_structure_lists_the_real_dependencies_on_inputs_and_states() {
    let d = <kinetic::KineticFmu as chargedgas::fmi::Model>::description();
    let xml = d.to_xml(GENERATION_TOOL);
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let states: Vec<u32> = d.states().iter().map(|&(x, _)| x).collect();
    let index_of = |name: &str| d.value_reference(name).unwrap() + 1;
    let section = |tag: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name(tag))
            .unwrap_or_else(|| panic!("no {tag}"))
    };
    let deps_of = |tag: &str, name: &str| -> Option<Vec<u32>> {
        let index = index_of(name).to_string();
        let u = section(tag)
            .children()
            .find(|n| n.attribute("index") == Some(index.as_str()))
            .unwrap_or_else(|| panic!("{name} not in {tag}"));
        u.attribute("dependencies").map(|s| {
            s.split_whitespace()
                .map(|i| i.parse::<u32>().unwrap())
                .collect()
        })
    };
    for tag in ["Outputs", "Derivatives"] {
        for u in section(tag).children().filter(|n| n.is_element()) {
            for i in u
                .attribute("dependencies")
                .unwrap_or("")
                .split_whitespace()
                .map(|i| i.parse::<u32>().unwrap())
            {
                let v = d.variable(i - 1).unwrap();
                assert!(
                    v.causality == Causality::Input || states.contains(&(i - 1)),
                    "{tag}: {} is neither input nor state",
                    v.name
                );
            }
        }
    }
    let inputs = |names: &[&str]| -> Vec<u32> { names.iter().map(|n| index_of(n)).collect() };
    let only_inputs = |deps: Vec<u32>| -> Vec<u32> {
        deps.into_iter()
            .filter(|&i| d.variable(i - 1).unwrap().causality == Causality::Input)
            .collect()
    };
    for (der, expected) in [
        ("der(n_star)", inputs(&["dilution", "monomer_source"])),
        (
            "der(T_star)",
            inputs(&["heating", "dilution", "monomer_source"]),
        ),
        (
            "der(dq2_star)",
            inputs(&["charge_relaxation", "monomer_source"]),
        ),
        (
            "der(monomer_density_star)",
            inputs(&["dilution", "monomer_source"]),
        ),
    ] {
        let deps = deps_of("Derivatives", der).expect(der);
        assert_eq!(only_inputs(deps), expected, "{der}");
    }
    // Outputs are states or functions of them: no direct feedthrough of an input.
    for out in [
        "n",
        "T",
        "B",
        "monomer_mass_density",
        "aggregation_rate",
        "dissipation_rate",
    ] {
        let deps = deps_of("Outputs", out).expect(out);
        assert!(only_inputs(deps.clone()).is_empty(), "{out}: {deps:?}");
        assert!(!deps.is_empty(), "{out}");
    }
    assert_eq!(deps_of("Outputs", "t_star"), None);
    let initial = section("InitialUnknowns");
    for name in ["heating", "charge_relaxation", "dilution", "monomer_source"] {
        let index = index_of(name).to_string();
        assert!(initial
            .children()
            .all(|n| n.attribute("index") != Some(index.as_str())));
    }
}

#[test]
fn md_outputs_depend_directly_on_no_input() {
    // An MD output at a communication point is a function of the state there (or of the
    // interval just finished); an input set there acts only over the next step, so every
    // output declares dependencies="" (an absent attribute would claim all inputs).
    let d = <md::MdFmu as chargedgas::fmi::Model>::description();
    let xml = d.to_xml(GENERATION_TOOL);
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let outputs = doc
        .descendants()
        .find(|n| n.has_tag_name("Outputs"))
        .expect("Outputs");
    let mut count = 0;
    for u in outputs.children().filter(|n| n.is_element()) {
        assert_eq!(
            u.attribute("dependencies"),
            Some(""),
            "output #{:?}",
            u.attribute("index")
        );
        count += 1;
    }
    let inputs = d
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .count();
    assert_eq!(inputs, 4);
    assert!(count >= 28, "{count} outputs");
}

/// FMI 3.0 (docs/fmi.md "FMI 3.0"): the checked-in `<id>3.xml` equals what the table generates.
#[test]
fn checked_in_fmi3_xml_matches_the_tables() {
    for d in descriptions() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("modelDescription")
            .join(format!("{}3.xml", d.model_identifier));
        let checked_in =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            checked_in == d.to_xml3(GENERATION_TOOL),
            "{} drifted from the table: run `cargo run --release --bin package_fmus -- --write-xml`",
            path.display()
        );
    }
}

/// The 3.0 description comes from the same table as the 2.0 one: every row appears with the
/// same value reference, name, causality, variability, unit, bounds and start, under its 3.0
/// type name, a derivative row with `derivative` = its state's value reference; `time` is the
/// one independent variable, outside the table's value references; the ModelStructure lists
/// exactly the outputs and the state derivatives (dependencies: the row's inputs and states, as
/// value references) and the initial unknowns (outputs, derivatives, calculated parameters);
/// the capability flags are those implemented, Model Exchange where the 2.0 FMU has it.
#[test]
fn fmi3_xml_agrees_with_the_table_and_with_the_fmi2_xml() {
    use chargedgas::fmi::description::TIME_VALUE_REFERENCE;
    for d in descriptions() {
        let xml3 = d.to_xml3(GENERATION_TOOL);
        let doc3 = roxmltree::Document::parse(&xml3).expect("well-formed XML");
        let xml2 = d.to_xml(GENERATION_TOOL);
        let doc2 = roxmltree::Document::parse(&xml2).expect("well-formed XML");
        let root = doc3.root_element();
        assert_eq!(root.attribute("fmiVersion"), Some("3.0"));
        assert_eq!(root.attribute("instantiationToken"), Some(d.guid));
        let me = root.children().find(|n| n.has_tag_name("ModelExchange"));
        assert_eq!(me.is_some(), d.model_exchange, "{}", d.model_name);
        if let Some(me) = me {
            // The schema's order: ModelExchange before CoSimulation, one model identifier.
            assert_eq!(
                me.next_sibling_element().map(|n| n.tag_name().name()),
                Some("CoSimulation")
            );
            assert_eq!(me.attribute("modelIdentifier"), Some(d.model_identifier));
            let flag = |name: &str| me.attribute(name).map(|s| s == "true");
            assert_eq!(flag("canGetAndSetFMUState"), Some(true));
            assert_eq!(flag("canSerializeFMUState"), Some(true));
            for off in [
                "needsExecutionTool",
                "canBeInstantiatedOnlyOncePerProcess",
                "needsCompletedIntegratorStep",
                "providesDirectionalDerivatives",
                "providesAdjointDerivatives",
                "providesPerElementDependencies",
                "providesEvaluateDiscreteStates",
            ] {
                assert_eq!(flag(off), Some(false), "{off}");
            }
        }
        let cs = root
            .children()
            .find(|n| n.has_tag_name("CoSimulation"))
            .expect("CoSimulation element");
        assert_eq!(cs.attribute("modelIdentifier"), Some(d.model_identifier));
        let flag = |name: &str| cs.attribute(name).map(|s| s == "true");
        assert_eq!(
            flag("canGetAndSetFMUState"),
            Some(d.can_get_and_set_fmu_state)
        );
        assert_eq!(
            flag("canSerializeFMUState"),
            Some(d.can_serialize_fmu_state)
        );
        // Intermediate update and early return on request come together (the MD FMU).
        for early in [
            "providesIntermediateUpdate",
            "mightReturnEarlyFromDoStep",
            "canReturnEarlyAfterIntermediateUpdate",
        ] {
            assert_eq!(flag(early), Some(d.intermediate_update), "{early}");
        }
        for off in ["hasEventMode", "providesDirectionalDerivatives"] {
            assert_eq!(flag(off), Some(false), "{off}");
        }
        let vars_node = root
            .children()
            .find(|n| n.has_tag_name("ModelVariables"))
            .expect("ModelVariables");
        let vars3: Vec<_> = vars_node.children().filter(|n| n.is_element()).collect();
        let independent: Vec<_> = vars3
            .iter()
            .filter(|n| n.attribute("causality") == Some("independent"))
            .collect();
        assert_eq!(independent.len(), 1);
        assert_eq!(independent[0].attribute("name"), Some("time"));
        assert_eq!(
            independent[0].attribute("valueReference"),
            Some(TIME_VALUE_REFERENCE.to_string().as_str())
        );
        assert!(TIME_VALUE_REFERENCE as usize >= d.variables.len());
        let rows3: Vec<_> = vars3
            .iter()
            .filter(|n| n.attribute("causality") != Some("independent"))
            .collect();
        let rows2: Vec<_> = doc2
            .descendants()
            .filter(|n| n.has_tag_name("ScalarVariable"))
            .collect();
        assert_eq!(rows3.len(), d.variables.len());
        let by_vr2 = |vr: usize| {
            rows2
                .iter()
                .find(|n| n.attribute("valueReference") == Some(vr.to_string().as_str()))
        };
        for (vr, (n3, var)) in rows3.iter().zip(d.variables).enumerate() {
            let type3 = match var.kind {
                Kind::Real { .. } => "Float64",
                Kind::Integer { .. } => "Int32",
                Kind::Boolean { .. } => "Boolean",
                Kind::Enumeration { .. } => "Enumeration",
                Kind::UInt64 { .. } => "UInt64",
            };
            // An array has one <Dimension> naming its UInt64 structural parameter, which has a
            // start > 0 (FMI 3.0, "Array variables and structural parameters").
            let dims: Vec<_> = n3
                .children()
                .filter(|c| c.has_tag_name("Dimension"))
                .collect();
            match var.dimension {
                None => assert!(dims.is_empty(), "{}", var.name),
                Some(size) => {
                    assert_eq!(dims.len(), 1, "{}", var.name);
                    assert_eq!(
                        dims[0].attribute("valueReference"),
                        Some(size.to_string().as_str())
                    );
                    assert_eq!(dims[0].attribute("start"), None);
                    let p = &rows3[size as usize];
                    assert_eq!(p.tag_name().name(), "UInt64", "{}", var.name);
                    assert_eq!(p.attribute("causality"), Some("structuralParameter"));
                    assert_eq!(p.attribute("variability"), Some("fixed"));
                    let start: u64 = p.attribute("start").unwrap().parse().unwrap();
                    assert!(start > 0);
                }
            }
            if var.is_structural() {
                assert_eq!(n3.attribute("initial"), Some("exact"), "{}", var.name);
                let Kind::UInt64 { start, bounds } = var.kind else {
                    panic!("{}: a structural parameter is a UInt64", var.name)
                };
                assert_eq!(
                    n3.attribute("start"),
                    start.map(|s| s.to_string()).as_deref()
                );
                let int = |x: Option<f64>| x.map(|x| (x as u64).to_string());
                assert_eq!(n3.attribute("min"), int(bounds.min).as_deref());
                assert_eq!(n3.attribute("max"), int(bounds.max).as_deref());
            }
            let Some(n2) = by_vr2(vr) else {
                assert!(!var.in_fmi2(), "{} missing in 2.0", var.name);
                continue;
            };
            assert!(var.in_fmi2(), "{} is FMI 3.0 only", var.name);
            let t2 = n2.first_element_child().expect("type element");
            assert_eq!(n3.tag_name().name(), type3, "{}", var.name);
            assert_eq!(n3.attribute("name"), Some(var.name));
            assert_eq!(
                n3.attribute("valueReference"),
                Some(vr.to_string().as_str())
            );
            for a in [
                "name",
                "valueReference",
                "causality",
                "variability",
                "initial",
            ] {
                assert_eq!(n3.attribute(a), n2.attribute(a), "{} {a}", var.name);
            }
            for a in ["declaredType", "quantity", "unit", "min", "max", "start"] {
                assert_eq!(n3.attribute(a), t2.attribute(a), "{} {a}", var.name);
            }
            let derivative = var.derivative_of.map(|x| x.to_string());
            assert_eq!(
                n3.attribute("derivative"),
                derivative.as_deref(),
                "{}",
                var.name
            );
        }
        let structure = root
            .children()
            .find(|n| n.has_tag_name("ModelStructure"))
            .expect("ModelStructure");
        let listed = |tag: &str| -> Vec<u32> {
            structure
                .children()
                .filter(|n| n.has_tag_name(tag))
                .map(|n| n.attribute("valueReference").unwrap().parse().unwrap())
                .collect()
        };
        let outputs: Vec<u32> = (0..d.variables.len() as u32)
            .filter(|&vr| d.variables[vr as usize].causality == Causality::Output)
            .collect();
        assert!(!outputs.is_empty());
        assert_eq!(listed("Output"), outputs, "{}", d.model_name);
        let states = d.states();
        assert_eq!(
            listed("ContinuousStateDerivative"),
            states.iter().map(|s| s.1).collect::<Vec<_>>(),
            "{}",
            d.model_name
        );
        assert_eq!(states.is_empty(), !d.model_exchange, "{}", d.model_name);
        let initial: Vec<u32> = (0..d.variables.len() as u32)
            .filter(|&vr| {
                let v = &d.variables[vr as usize];
                matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                ) || v.derivative_of.is_some()
            })
            .collect();
        assert_eq!(listed("InitialUnknown"), initial, "{}", d.model_name);
        // FMI 3.0 requires the states and their derivatives among the initial unknowns.
        for &(x, der) in &states {
            assert!(initial.contains(&x) && initial.contains(&der));
        }
        for n in structure
            .children()
            .filter(|n| n.has_tag_name("Output") || n.has_tag_name("ContinuousStateDerivative"))
        {
            let vr: usize = n.attribute("valueReference").unwrap().parse().unwrap();
            let var = &d.variables[vr];
            // Every dependency is a known of 3.0: an input or a continuous state.
            let want: Option<Vec<u32>> = var.dependencies.map(|deps| deps.to_vec());
            for k in want.iter().flatten() {
                assert!(
                    d.variables[*k as usize].is_input() || states.iter().any(|s| s.0 == *k),
                    "{}: {} depends on vr {k}",
                    d.model_name,
                    var.name
                );
            }
            let got: Option<Vec<u32>> = n
                .attribute("dependencies")
                .map(|s| s.split_whitespace().map(|x| x.parse().unwrap()).collect());
            assert_eq!(got, want, "{} dependencies of {}", d.model_name, var.name);
        }
        // The inputs of issue 9 are there, as 3.0 inputs with a start and no `initial`.
        let inputs: Vec<_> = rows3
            .iter()
            .filter(|n| n.attribute("causality") == Some("input"))
            .collect();
        assert!(!inputs.is_empty(), "{}", d.model_name);
        for n in inputs {
            assert_eq!(n.attribute("initial"), None);
            assert_eq!(n.attribute("start"), Some("0"));
        }
    }
}
