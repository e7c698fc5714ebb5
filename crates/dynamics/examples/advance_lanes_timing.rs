//! Min-of-rounds timing of one `Aaria-v0` control step (exponential, 4 × 2.5 ms, damped joints)
//! for four 6-joint robots: `advance_lanes` against four scalar `advance` calls, alternated in
//! rounds so that this noisy machine's drift hits both alike
//! (`cargo run --release -p aaria-dynamics --example advance_lanes_timing`).

use aaria_dynamics::{
    Data, Integrator, LaneData, LaneRobot, Model, NoDrive, State, StepOptions, advance, advance_lanes,
};
use std::time::Instant;

#[path = "../tests/common/mod.rs"]
mod common;

fn main() {
    let models: Vec<Model> = (0..4).map(|l| common::chain_with(6, 40 + l, |_, j| j.damping = 2.0)).collect();
    let opts = StepOptions { dt: 2.5e-3, substeps: 4, integrator: Integrator::Exponential };
    let effort = vec![0.5; 6];
    let mut datas: Vec<Data> = models.iter().map(Data::new).collect();
    let mut states: Vec<State> = models.iter().map(State::zeros).collect();
    let mut lanes = LaneData::<4>::for_chains(6);
    let calls = 2000;
    let (mut best_lanes, mut best_scalar) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..10 {
        let start = Instant::now();
        for _ in 0..calls {
            let mut robots: Vec<Option<LaneRobot<'_>>> = models
                .iter()
                .zip(datas.iter_mut())
                .zip(states.iter_mut())
                .map(|((model, data), state)| Some(LaneRobot { model, data, state, effort: &effort, drive: &NoDrive }))
                .collect();
            let _ = advance_lanes(&mut lanes, &mut robots, &opts).unwrap();
        }
        best_lanes = best_lanes.min(start.elapsed().as_secs_f64() / calls as f64 / 4.0);
        let start = Instant::now();
        for _ in 0..calls {
            for ((model, data), state) in models.iter().zip(datas.iter_mut()).zip(states.iter_mut()) {
                advance(model, data, state, &effort, &NoDrive, &opts).unwrap();
            }
        }
        best_scalar = best_scalar.min(start.elapsed().as_secs_f64() / calls as f64 / 4.0);
    }
    println!(
        "per robot and control step: lanes {:.2} µs, scalar {:.2} µs ({:.2}x)",
        best_lanes * 1e6,
        best_scalar * 1e6,
        best_scalar / best_lanes
    );
}
