//! A second importer (issue 10 item 5): rust-fmi (the `fmi` crate, the design card's binding)
//! unzips the packaged `fmu/*.fmu` — the portable, stripped library the users get, not the
//! in-process build —, loads their binaries and runs each default experiment: every Real it can
//! read equals the library's bit for bit after every step (co-simulation 2.0 and 3.0, Model
//! Exchange 2.0 and 3.0), and the kinetic run equals `KineticSim` stepped by hand. rust-fmi's
//! schema (`fmi-schema`) parses all four modelDescription.xml files and agrees with the variable
//! tables row by row: names, value references, causality, variability, types, start values,
//! declared types, bounds (3.0 carries them), derivatives, array dimensions and the outputs of the
//! model structure. (FMPy's `validate_fmu` checks the same files against the FMI XSDs in
//! tests/fmpy.)

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::description::{Causality, Kind};
use chargedgas::fmi::importer::Importer;
use chargedgas::fmi::ModelDescription;
use chargedgas::fmus::{kinetic, md, FMU_TYPES};
use chargedgas::kinetic::{KineticParams, KineticSim};
use chargedgas::units::{ReferenceScales, DEFAULT_D0, DEFAULT_M0, DEFAULT_V_REF};
use chargedgas_importer_tests::{fmi3_fmu_for_rust_fmi, packaged_fmu};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi3::import::Fmi3Import;
use fmi::schema::{fmi2 as schema2, fmi3 as schema3};
use fmi::traits::FmiImport;

/// rust-fmi's import of the packaged FMI 3.0 `fmu/<name>`, through the copy whose XML works
/// around what fmi-schema 0.8.0 lacks (src/lib.rs; pinned by
/// `fmi_schema_0_8_refuses_the_packaged_fmi3_descriptions`).
fn import3(name: &str) -> Fmi3Import {
    let tag = std::thread::current()
        .name()
        .unwrap_or("main")
        .replace("::", "-");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(tag);
    std::fs::create_dir_all(&dir).expect("temp dir");
    fmi::import::from_path(fmi3_fmu_for_rust_fmi(name, &dir)).expect("rust-fmi import")
}

/// The MD's monomers in these tests: the default experiment's time grid (t* = 0 → 100) at the
/// default N = 2000 takes ≈ 100 s per run on a 2-core machine, too long for CI four times over.
const MD_N: i32 = 250;

/// The default experiment as rust-fmi reads it from the packaged file: start, stop and the
/// number of steps of `step` each.
struct Experiment {
    start: f64,
    step: f64,
    steps: usize,
}

impl Experiment {
    fn of(start: Option<f64>, stop: Option<f64>, step: Option<f64>) -> Experiment {
        let (start, stop, step) = (
            start.unwrap_or(0.0),
            stop.expect("DefaultExperiment stopTime"),
            step.expect("DefaultExperiment stepSize"),
        );
        let steps = ((stop - start) / step).round() as usize;
        assert!(steps >= 10, "a default experiment of {steps} steps");
        Experiment { start, step, steps }
    }
    /// The communication point before step `k`.
    fn time(&self, k: usize) -> f64 {
        self.start + k as f64 * self.step
    }
}

/// The scalar Reals of a table (what a 2.0 importer can read; the 3.0 arrays are left out).
fn scalar_reals(d: &ModelDescription) -> Vec<u32> {
    (0u32..)
        .zip(d.variables)
        .filter(|(_, v)| v.in_fmi2() && matches!(v.kind, Kind::Real { .. }))
        .map(|(vr, _)| vr)
        .collect()
}

/// The in-process reference: the library's own FMI 2.0 co-simulation entry points, with the
/// Integer parameters `integers` set.
fn library_cs(d: &ModelDescription, exp: &Experiment, integers: &[(u32, i32)]) -> Importer {
    let f = Importer::new(&FMU_TYPES, d.guid).expect("instantiate in process");
    for &(vr, x) in integers {
        assert_eq!(
            f.set_integer(&[vr], &[x]),
            fmi2Status::OK,
            "{}",
            f.last_message()
        );
    }
    assert_eq!(
        f.setup_experiment(exp.start, None),
        fmi2Status::OK,
        "{}",
        f.last_message()
    );
    assert_eq!(f.enter_initialization_mode(), fmi2Status::OK);
    assert_eq!(
        f.exit_initialization_mode(),
        fmi2Status::OK,
        "{}",
        f.last_message()
    );
    f
}

fn library_step(f: &Importer, t: f64, h: f64, vrs: &[u32]) -> Vec<f64> {
    assert_eq!(f.do_step(t, h), fmi2Status::OK, "{}", f.last_message());
    let (s, v) = f.get_real(vrs);
    assert_eq!(s, fmi2Status::OK, "{}", f.last_message());
    v
}

fn assert_bit_equal(what: &str, d: &ModelDescription, vrs: &[u32], got: &[f64], want: &[f64]) {
    for ((&vr, g), w) in vrs.iter().zip(got).zip(want) {
        assert!(
            g.to_bits() == w.to_bits(),
            "{what}: {} = {g:e} through rust-fmi, {w:e} in the library",
            d.variables[vr as usize].name
        );
    }
}

/// FMI 2.0 co-simulation under rust-fmi, step by step against the library, with the Integer
/// parameters `integers` set on both; returns the values after the last step.
fn cs2_default_experiment(file: &str, d: &ModelDescription, integers: &[(u32, i32)]) -> Vec<f64> {
    use fmi::fmi2::instance::{CoSimulation as _, Common as _};
    let import: Fmi2Import = fmi::import::from_path(packaged_fmu(file)).expect("rust-fmi import");
    let md = import.model_description();
    assert_eq!(md.guid, d.guid);
    let e = md.default_experiment.as_ref().expect("DefaultExperiment");
    let exp = Experiment::of(e.start_time, e.stop_time, e.step_size);
    let mut cs = import
        .instantiate_cs("rust-fmi", false, true)
        .expect("fmi2Instantiate");
    for &(vr, x) in integers {
        cs.set_integer(&[vr], &[x]).expect("fmi2SetInteger");
    }
    cs.setup_experiment(None, exp.start, None).expect("setup");
    cs.enter_initialization_mode().expect("enter init");
    cs.exit_initialization_mode().expect("exit init");
    let lib = library_cs(d, &exp, integers);
    let vrs = scalar_reals(d);
    let mut got = vec![f64::NAN; vrs.len()];
    for k in 0..exp.steps {
        cs.do_step(exp.time(k), exp.step, true).expect("fmi2DoStep");
        cs.get_real(&vrs, &mut got).expect("fmi2GetReal");
        let want = library_step(&lib, exp.time(k), exp.step, &vrs);
        assert_bit_equal(&format!("{file} after step {k}"), d, &vrs, &got, &want);
    }
    cs.terminate().expect("fmi2Terminate");
    got
}

/// FMI 3.0 co-simulation under rust-fmi, step by step against the library's 2.0 co-simulation
/// (the same numbers: docs/fmi.md), with the Int32 parameters `integers` set on both.
fn cs3_default_experiment(file: &str, d: &ModelDescription, integers: &[(u32, i32)]) -> Vec<f64> {
    use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
    let import = import3(file);
    let md = import.model_description();
    assert_eq!(md.instantiation_token, d.guid);
    let e = md.default_experiment.as_ref().expect("DefaultExperiment");
    let exp = Experiment::of(e.start_time, e.stop_time, e.step_size);
    let mut cs = import
        .instantiate_cs("rust-fmi", false, true, false, false, &[])
        .expect("fmi3InstantiateCoSimulation");
    for &(vr, x) in integers {
        cs.set_int32(&[vr], &[x]).expect("fmi3SetInt32");
    }
    cs.enter_initialization_mode(None, exp.start, None)
        .expect("enter init");
    cs.exit_initialization_mode().expect("exit init");
    let lib = library_cs(d, &exp, integers);
    let vrs = scalar_reals(d);
    let mut got = vec![f64::NAN; vrs.len()];
    for k in 0..exp.steps {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        cs.do_step(
            exp.time(k),
            exp.step,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .expect("fmi3DoStep");
        assert!(!event && !terminate && !early, "step {k}: flags set");
        assert_eq!(last.to_bits(), (exp.time(k) + exp.step).to_bits());
        cs.get_float64(&vrs, &mut got).expect("fmi3GetFloat64");
        let want = library_step(&lib, exp.time(k), exp.step, &vrs);
        assert_bit_equal(&format!("{file} after step {k}"), d, &vrs, &got, &want);
    }
    cs.terminate().expect("fmi3Terminate");
    got
}

fn reduced(d: &ModelDescription, vrs: &[u32], values: &[f64], name: &str) -> f64 {
    let at = vrs
        .iter()
        .position(|&vr| d.variables[vr as usize].name == name)
        .unwrap_or_else(|| panic!("{name} is no scalar Real"));
    values[at]
}

#[test]
fn kinetic_fmus_run_the_default_experiment_as_the_library_does() {
    let d = &kinetic::DESCRIPTION;
    let end2 = cs2_default_experiment("ChargedGasKinetic.fmu", d, &[]);
    let end3 = cs3_default_experiment("ChargedGasKinetic3.fmu", d, &[]);
    assert_eq!(
        bits(&end2),
        bits(&end3),
        "2.0 and 3.0 after the default experiment"
    );
    // The library by hand, without any FMI layer: KineticSim to the same reduced end time.
    let s = ReferenceScales {
        d0: DEFAULT_D0,
        m0: DEFAULT_M0,
        v_ref: DEFAULT_V_REF,
        coulomb_strength: 1.0,
    };
    let stop = d.default_experiment.stop_time;
    let mut sim = KineticSim::new(&KineticParams::default(), 0.0).expect("library run");
    let steps = (stop / d.default_experiment.step_size).round() as usize;
    for k in 1..=steps {
        sim.advance_to(s.time_from_si(k as f64 * d.default_experiment.step_size))
            .expect("advance");
    }
    let vrs = scalar_reals(d);
    let st = sim.state();
    for (name, want) in [("n_star", st[0]), ("T_star", st[1]), ("dq2_star", st[2])] {
        let got = reduced(d, &vrs, &end2, name);
        assert!(
            (got / want - 1.0).abs() <= 1e-10,
            "{name}: {got:e} through rust-fmi, {want:e} from KineticSim"
        );
    }
    // The run did something: the gas cooled and charged over t* = 1e4.
    assert!(reduced(d, &vrs, &end2, "T_star") < 0.1);
    assert!(reduced(d, &vrs, &end2, "dq2_star") > 0.0);
}

#[test]
fn md_fmus_run_the_default_experiment_as_the_library_does() {
    let d = &md::DESCRIPTION;
    let n = [(md::Var::N as u32, MD_N)];
    let end2 = cs2_default_experiment("ChargedGasMD.fmu", d, &n);
    let end3 = cs3_default_experiment("ChargedGasMD3.fmu", d, &n);
    assert_eq!(
        bits(&end2),
        bits(&end3),
        "2.0 and 3.0 after the default experiment"
    );
    let vrs = scalar_reals(d);
    // The run did something: the gas cooled from T0* = 1/3 (the MD's default start).
    let t = reduced(d, &vrs, &end2, "T_star");
    assert!(t > 0.0 && t < 1.0 / 3.0, "T_star = {t}");
}

/// The MD 3.0 FMU's arrays through rust-fmi: the per-bin aggregate counts (sized by the
/// structural parameter's start value, the `<Dimension>` of the XML) add up to N_agg.
#[test]
fn md3_size_distribution_arrays_read_through_rust_fmi_add_up() {
    use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
    let d = &md::DESCRIPTION;
    let import = import3("ChargedGasMD3.fmu");
    let vr_of = |name: &str| {
        (0u32..)
            .zip(d.variables)
            .find(|(_, v)| v.name == name)
            .unwrap_or_else(|| panic!("no {name}"))
            .0
    };
    let bins = import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find_map(|v| match v {
            schema3::Variable::UInt64(u) if u.name == "size_bins" => u.start.as_ref().map(|s| s[0]),
            _ => None,
        })
        .expect("size_bins with a start value") as usize;
    let mut cs = import
        .instantiate_cs("rust-fmi", false, true, false, false, &[])
        .expect("instantiate");
    cs.set_int32(&[md::Var::N as u32], &[MD_N]).expect("N");
    cs.enter_initialization_mode(None, 0.0, None).expect("init");
    cs.exit_initialization_mode().expect("exit init");
    let (mut a, mut b, mut c, mut last) = (false, false, false, 0.0);
    cs.do_step(0.0, 0.05, true, &mut a, &mut b, &mut c, &mut last)
        .expect("step");
    let mut counts = vec![f64::NAN; bins];
    cs.get_float64(&[vr_of("size_bin_count")], &mut counts)
        .expect("fmi3GetFloat64 of an array");
    let mut n_agg = [0i32];
    cs.get_int32(&[vr_of("N_agg")], &mut n_agg).expect("N_agg");
    assert!(n_agg[0] > 0);
    assert_eq!(
        counts.iter().sum::<f64>(),
        f64::from(n_agg[0]),
        "{counts:?}"
    );
}

/// Explicit Euler from `x` with step `h` through `derivatives_at(t, x, dx)` (an importer's
/// set_time / set_continuous_states / derivatives), each step's derivatives bit-equal to
/// `reference`'s.
fn euler_against(
    label: &str,
    mut x: Vec<f64>,
    reference: &[Vec<f64>],
    h: f64,
    mut derivatives_at: impl FnMut(f64, &[f64], &mut [f64]),
) {
    let mut dx = vec![0.0; x.len()];
    for (k, want) in reference.iter().enumerate() {
        derivatives_at(k as f64 * h, &x, &mut dx);
        assert_eq!(bits(&dx), bits(want), "{label} derivatives at step {k}");
        x = x.iter().zip(&dx).map(|(x, dx)| x + h * dx).collect();
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Model Exchange under rust-fmi (2.0 and 3.0): the start states, nominals and derivatives, and
/// 100 explicit Euler steps driven through set_time/set_continuous_states/get_derivatives, equal
/// the library's Model Exchange bit for bit.
#[test]
fn kinetic_model_exchange_under_rust_fmi_equals_the_library() {
    let d = &kinetic::DESCRIPTION;
    let nx = d.states().len();
    let lib = Importer::model_exchange(&FMU_TYPES, d.guid).expect("in process");
    assert_eq!(
        lib.initialize(None),
        fmi2Status::OK,
        "{}",
        lib.last_message()
    );
    let (s, _) = lib.new_discrete_states();
    assert_eq!(s, fmi2Status::OK);
    assert_eq!(lib.enter_continuous_time_mode(), fmi2Status::OK);
    let x0 = lib.get_continuous_states(nx).1;
    let nominals = lib.get_nominals(nx).1;
    // The reference trajectory: explicit Euler in SI time over 100 steps of 1e-3 s.
    let h = 1e-3;
    let mut reference = Vec::new();
    let mut x = x0.clone();
    for k in 0..100 {
        assert_eq!(lib.set_time(k as f64 * h), fmi2Status::OK);
        assert_eq!(lib.set_continuous_states(&x), fmi2Status::OK);
        let (s, dx) = lib.get_derivatives(nx);
        assert_eq!(s, fmi2Status::OK, "{}", lib.last_message());
        reference.push(dx.clone());
        x = x.iter().zip(&dx).map(|(x, dx)| x + h * dx).collect();
    }

    {
        use fmi::fmi2::instance::{Common as _, ModelExchange as _};
        let import: Fmi2Import =
            fmi::import::from_path(packaged_fmu("ChargedGasKinetic.fmu")).expect("import");
        let mut me = import
            .instantiate_me("rust-fmi", false, true)
            .expect("fmi2Instantiate ME");
        me.setup_experiment(None, 0.0, None).expect("setup");
        me.enter_initialization_mode().expect("init");
        me.exit_initialization_mode().expect("exit init");
        let mut flags = fmi::EventFlags::default();
        me.new_discrete_states(&mut flags).expect("event iteration");
        assert!(!flags.discrete_states_need_update && !flags.terminate_simulation);
        me.enter_continuous_time_mode().expect("continuous time");
        let (mut x, mut nom) = (vec![0.0; nx], vec![0.0; nx]);
        me.get_continuous_states(&mut x).expect("states");
        me.get_nominals_of_continuous_states(&mut nom)
            .expect("nominals");
        assert_eq!(bits(&x), bits(&x0), "2.0 start states");
        assert_eq!(bits(&nom), bits(&nominals), "2.0 nominals");
        euler_against("2.0", x, &reference, h, |t, x, dx| {
            me.set_time(t).expect("set time");
            me.set_continuous_states(x).expect("set states");
            me.get_derivatives(dx).expect("derivatives");
        });
    }
    {
        use fmi::fmi3::{Common as _, Fmi3Model as _, ModelExchange as _};
        let import = import3("ChargedGasKinetic3.fmu");
        let mut me = import
            .instantiate_me("rust-fmi", false, true)
            .expect("fmi3InstantiateModelExchange");
        me.enter_initialization_mode(None, 0.0, None).expect("init");
        me.exit_initialization_mode().expect("exit init");
        let mut flags = fmi::EventFlags::default();
        me.update_discrete_states(&mut flags)
            .expect("event iteration");
        assert!(!flags.discrete_states_need_update && !flags.terminate_simulation);
        me.enter_continuous_time_mode().expect("continuous time");
        let (mut x, mut nom) = (vec![0.0; nx], vec![0.0; nx]);
        me.get_continuous_states(&mut x).expect("states");
        me.get_nominals_of_continuous_states(&mut nom)
            .expect("nominals");
        assert_eq!(bits(&x), bits(&x0), "3.0 start states");
        assert_eq!(bits(&nom), bits(&nominals), "3.0 nominals");
        euler_against("3.0", x, &reference, h, |t, x, dx| {
            me.set_time(t).expect("set time");
            me.set_continuous_states(x).expect("set states");
            me.get_continuous_state_derivatives(dx)
                .expect("derivatives");
        });
    }
}

/// The workaround of [`import3`] is needed: rust-fmi refuses the packaged 3.0 FMUs as they are
/// (fmi-schema 0.8.0: the standard's `<BaseUnit s="1" A="1"/>` for the coulomb is an unknown
/// attribute). When an update fixes that, this test fails: drop the workaround then. (FMPy's
/// `validate_fmu` checks the unchanged XML against the FMI 3.0 XSD: tests/fmpy/test_fmi3.py.)
#[test]
fn fmi_schema_0_8_refuses_the_packaged_fmi3_descriptions() {
    for file in ["ChargedGasKinetic3.fmu", "ChargedGasMD3.fmu"] {
        let refused = fmi::import::from_path::<Fmi3Import>(packaged_fmu(file));
        let Err(error) = refused else {
            panic!("{file}: read by fmi-schema as packaged: drop the workaround of import3")
        };
        let message = format!("{error:?}");
        assert!(
            message.contains("UnknownField") && message.contains("BaseUnit"),
            "{file}: {message}"
        );
    }
}

/// The schema's names of our causality and variability (both enums spell them alike).
fn same_name(ours: impl std::fmt::Debug, theirs: impl std::fmt::Debug) -> bool {
    format!("{ours:?}") == format!("{theirs:?}")
}

/// rust-fmi's schema reads the packaged 2.0 descriptions exactly as the tables define them.
#[test]
fn fmi_schema_parses_the_fmi2_descriptions_as_the_tables_define_them() {
    for (file, d) in [
        ("ChargedGasKinetic.fmu", &kinetic::DESCRIPTION),
        ("ChargedGasMD.fmu", &md::DESCRIPTION),
    ] {
        let import: Fmi2Import = fmi::import::from_path(packaged_fmu(file)).expect("import");
        let md = import.model_description();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, d.model_name);
        assert_eq!(md.guid, d.guid);
        assert_eq!(md.author.as_deref(), Some(d.author));
        assert_eq!(md.license.as_deref(), Some(d.license));
        assert!(md.co_simulation.is_some(), "{file}: CoSimulation");
        assert_eq!(md.model_exchange.is_some(), d.model_exchange, "{file}");
        let e = md.default_experiment.as_ref().expect("DefaultExperiment");
        assert_eq!(e.stop_time, Some(d.default_experiment.stop_time));
        assert_eq!(e.step_size, Some(d.default_experiment.step_size));

        let ours: Vec<(u32, &chargedgas::fmi::description::Variable)> = (0u32..)
            .zip(d.variables)
            .filter(|(_, v)| v.in_fmi2())
            .collect();
        let theirs = &md.model_variables.variables;
        assert_eq!(theirs.len(), ours.len(), "{file}: number of variables");
        // 2.0 indexes ModelVariables from 1; the table indexes by value reference.
        let index_of = |vr: u32| {
            ours.iter()
                .position(|(v, _)| *v == vr)
                .map(|i| i as u32 + 1)
        };
        for ((vr, v), sv) in ours.iter().zip(theirs) {
            let at = format!("{file}: {}", v.name);
            assert_eq!(sv.name, v.name, "{at}");
            assert_eq!(sv.value_reference, *vr, "{at}");
            assert!(same_name(v.causality, &sv.causality), "{at}: causality");
            assert!(
                sv.variability
                    .as_ref()
                    .is_some_and(|x| same_name(v.variability, x)),
                "{at}: variability {:?}",
                sv.variability
            );
            match (&v.kind, &sv.elem) {
                (Kind::Real { start, ty, .. }, schema2::ScalarVariableElement::Real(r)) => {
                    assert_eq!(r.start, *start, "{at}: start");
                    assert_eq!(r.declared_type.as_deref(), Some(ty.name), "{at}");
                    assert_eq!(r.derivative, v.derivative_of.and_then(index_of), "{at}");
                }
                (Kind::Integer { start, .. }, schema2::ScalarVariableElement::Integer(i)) => {
                    assert_eq!(i.start, *start, "{at}: start")
                }
                (Kind::Boolean { .. }, schema2::ScalarVariableElement::Boolean(_)) => {}
                (Kind::Enumeration { .. }, schema2::ScalarVariableElement::Enumeration) => {}
                (k, e) => panic!("{at}: table {k:?}, XML {e:?}"),
            }
        }
        // Every output of the table, and nothing else, is an output of the model structure.
        let outputs: Vec<u32> = md
            .model_structure
            .outputs
            .unknowns
            .iter()
            .map(|u| u.index)
            .collect();
        let want: Vec<u32> = ours
            .iter()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(vr, _)| index_of(*vr).expect("listed"))
            .collect();
        assert_eq!(outputs, want, "{file}: ModelStructure/Outputs");
        let derivatives = md.model_structure.derivatives.unknowns.len();
        assert_eq!(derivatives, d.states().len(), "{file}: Derivatives");
    }
}

/// rust-fmi's schema reads the packaged 3.0 descriptions exactly as the tables define them,
/// with the bounds (3.0's Float64 carries min and max in the schema) that fmi3Set enforces.
#[test]
fn fmi_schema_parses_the_fmi3_descriptions_as_the_tables_define_them() {
    use schema3::AbstractVariableTrait as _;
    for (file, d) in [
        ("ChargedGasKinetic3.fmu", &kinetic::DESCRIPTION),
        ("ChargedGasMD3.fmu", &md::DESCRIPTION),
    ] {
        let import = import3(file);
        let md = import.model_description();
        assert_eq!(md.fmi_version, "3.0");
        assert_eq!(md.instantiation_token, d.guid);
        assert_eq!(md.model_exchange.is_some(), d.model_exchange, "{file}");
        let cs = md.co_simulation.as_ref().expect("CoSimulation");
        assert_eq!(cs.provides_intermediate_update, Some(d.intermediate_update));
        let vars = &md.model_variables.variables;
        // The table's rows and the independent variable `time`, but for the Enumerations:
        // fmi-schema 0.8.0's ModelVariables has no `Enumeration` child and skips them
        // (tests/model_description.rs and FMPy's XSD check cover those rows).
        let enumerations = d
            .variables
            .iter()
            .filter(|v| matches!(v.kind, Kind::Enumeration { .. }))
            .count();
        assert!(enumerations > 0 || file.contains("MD"), "{file}");
        assert_eq!(
            vars.len(),
            d.variables.len() - enumerations + 1,
            "{file}: variables"
        );
        let mut checked = 0;
        for (vr, v) in (0u32..).zip(d.variables) {
            if matches!(v.kind, Kind::Enumeration { .. }) {
                continue;
            }
            let at = format!("{file}: {}", v.name);
            let sv = md
                .model_variables
                .iter_abstract()
                .find(|x| x.value_reference() == vr)
                .unwrap_or_else(|| panic!("{at}: value reference {vr} missing"));
            assert_eq!(sv.name(), v.name, "{at}");
            assert!(same_name(v.causality, sv.causality()), "{at}: causality");
            assert!(
                same_name(v.variability, sv.variability()),
                "{at}: variability"
            );
            let float = vars.iter().find_map(|x| match x {
                schema3::Variable::Float64(f) if f.value_reference == vr => Some(f),
                _ => None,
            });
            match (&v.kind, float) {
                (Kind::Real { start, ty, bounds }, Some(f)) => {
                    assert_eq!(f.declared_type.as_deref(), Some(ty.name), "{at}");
                    assert_eq!(f.start.as_ref().map(|s| s[0]), *start, "{at}: start");
                    assert_eq!(f.min, bounds.min, "{at}: min");
                    assert_eq!(f.max, bounds.max, "{at}: max");
                    let dims: Vec<Option<u32>> =
                        f.dimensions.iter().map(|x| x.as_variable()).collect();
                    assert_eq!(dims, v.dimension.map(Some).into_iter().collect::<Vec<_>>());
                    checked += usize::from(bounds.min.is_some() || bounds.max.is_some());
                }
                (Kind::Real { .. }, None) => panic!("{at}: not a Float64 in the XML"),
                (_, Some(_)) => panic!("{at}: a Float64 in the XML, not in the table"),
                _ => assert_eq!(v.dimension, None, "{at}: an array that is no Float64"),
            }
        }
        assert!(checked >= 10, "{file}: only {checked} bounded Float64");
        let time = vars
            .iter()
            .find_map(|x| match x {
                schema3::Variable::Float64(f) if f.name == "time" => Some(f),
                _ => None,
            })
            .expect("the independent variable time");
        assert!(same_name("Independent", format!("{:?}", time.causality())));
        let outputs: Vec<u32> = md
            .model_structure
            .unknowns
            .iter()
            .filter_map(|u| match u {
                schema3::VariableDependency::Output(o) => Some(o.value_reference),
                _ => None,
            })
            .collect();
        let want: Vec<u32> = (0u32..)
            .zip(d.variables)
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(vr, _)| vr)
            .collect();
        assert_eq!(outputs, want, "{file}: ModelStructure outputs");
    }
}
