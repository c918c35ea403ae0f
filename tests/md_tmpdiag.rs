use chargedgas::md::{MdParams, Simulation};
#[test]
fn diag() {
    let mut sim = Simulation::new(&MdParams {
        n_particles: 5000,
        phi: 0.076,
        coulomb_strength: 0.0,
        seed: 2024,
        threads: 1,
        ..Default::default()
    })
    .unwrap();
    sim.run_steps(100);
}
