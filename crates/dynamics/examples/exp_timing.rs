//! Times one control step (10 substeps) of each integrator on a damped 6-joint chain.
#[path = "../tests/common/mod.rs"]
mod common;
use aaria_dynamics::*;

fn main() {
    let model = common::chain_with(6, 13, |_, j| {
        j.kind = JointKind::Revolute;
        j.damping = 0.5;
    });
    let mut data = Data::new(&model);
    let only = std::env::args().nth(2);
    for integrator in [Integrator::Rk4, Integrator::Exponential, Integrator::SemiImplicitEuler] {
        if only.as_deref().is_some_and(|o| o != integrator.name()) {
            continue;
        }
        let mut s = State::zeros(&model);
        let opts =
            StepOptions { dt: 1e-3, substeps: std::env::args().nth(1).map_or(10, |a| a.parse().unwrap()), integrator };
        let t = std::time::Instant::now();
        for _ in 0..2000 {
            step(&model, &mut data, &mut s, &[0.1; 6], &NoDrive, &opts).unwrap();
        }
        println!("{integrator:?}: {:.1} us per control step", t.elapsed().as_secs_f64() / 2000.0 * 1e6);
    }
}
