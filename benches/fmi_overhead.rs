//! Cost of the FMI layer itself: fmi2DoStep and fmi2GetReal on a model whose step does no work,
//! so the numbers are the state machine, checks, panic barrier and dispatch only.
//!
//! `cargo bench --bench fmi_overhead`

use chargedgas::fmi::abi::{
    fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2FreeInstance,
    fmi2GetReal, fmi2SetupExperiment, instantiate, FmuType,
};
use chargedgas::fmi::c_types::{fmi2CallbackFunctions, fmi2Status, FMI2_CO_SIMULATION};
use chargedgas::fmi::{
    Bounds, DefaultExperiment, Model, ModelDescription, ModelError, ParameterValues, RealType,
    StepControl, Variable,
};
use std::hint::black_box;
use std::time::Instant;

struct Idle {
    t: f64,
}

static NUMBER: RealType = RealType {
    name: "Number",
    quantity: "Number",
    unit: "1",
    description: "a number",
};

static TIME: RealType = RealType {
    name: "Time",
    quantity: "Time",
    unit: "s",
    description: "time",
};

static VARIABLES: [Variable; 2] = [
    Variable::real_parameter("p", 1.0, &NUMBER, Bounds::NONE, "unused"),
    Variable::real_output("t", &TIME, "time"),
];

static DESCRIPTION: ModelDescription = ModelDescription {
    model_name: "Idle",
    author: "",
    copyright: "",
    license: "",
    model_identifier: "Idle",
    guid: "{bench-idle}",
    description: "does nothing",
    version: "1",
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.0,
        tolerance: Some(1e-6),
        step_size: 0.1,
    },
    units: &[],
    enum_types: &[],
    variables: &VARIABLES,
    can_get_and_set_fmu_state: false,
    can_serialize_fmu_state: false,
    model_exchange: false,
    intermediate_update: false,
};

impl Model for Idle {
    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }
    fn validate(_: &ParameterValues) -> Result<(), ModelError> {
        Ok(())
    }
    fn new(_: &ParameterValues, t0: f64) -> Result<Self, ModelError> {
        Ok(Idle { t: t0 })
    }
    fn advance_to(&mut self, t_end: f64, _: &mut dyn StepControl) -> Result<f64, ModelError> {
        self.t = black_box(t_end);
        Ok(t_end)
    }
    fn check_times(&self, _: f64, _: f64) -> Result<(), ModelError> {
        Ok(())
    }
    fn get_real(&mut self, _: u32) -> Result<f64, ModelError> {
        Ok(self.t)
    }
    fn save(&self) -> Result<Vec<u8>, ModelError> {
        Ok(Vec::new())
    }
    fn restore(_: &ParameterValues, _: &[u8]) -> Result<Self, ModelError> {
        Ok(Idle { t: 0.0 })
    }
}

static TYPES: [FmuType; 1] = [FmuType::of::<Idle>()];

fn main() {
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let n = 5_000_000u32;
    unsafe {
        let c = instantiate(
            &TYPES,
            c"bench".as_ptr(),
            FMI2_CO_SIMULATION,
            c"{bench-idle}".as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        fmi2EnterInitializationMode(c);
        fmi2ExitInitializationMode(c);
        let h = 1e-3;
        let mut t = 0.0;
        let start = Instant::now();
        for _ in 0..n {
            let s = fmi2DoStep(c, t, h, 0);
            debug_assert_eq!(s, fmi2Status::OK);
            t += h;
        }
        let step_ns = start.elapsed().as_secs_f64() * 1e9 / f64::from(n);
        let vr = [1u32; 6];
        let mut out = [0.0; 6];
        let start = Instant::now();
        for _ in 0..n {
            fmi2GetReal(c, vr.as_ptr(), 6, out.as_mut_ptr());
            black_box(&out);
        }
        let get_ns = start.elapsed().as_secs_f64() * 1e9 / f64::from(n);
        fmi2FreeInstance(c);
        println!("| call (FMI layer only, model does no work) | ns per call |");
        println!("|---|---|");
        println!("| fmi2DoStep | {step_ns:.1} |");
        println!("| fmi2GetReal, 6 values | {get_ns:.1} |");
    }
}
