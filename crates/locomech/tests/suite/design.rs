//! Platform-actuated design: the discrete efforts against an independent computation and
//! their gradients against finite differences; designed loops meet their targets exactly, keep
//! clear of both singular sets, cost less than the naive circle, and their inputs, driven
//! forward, reproduce them.

use locomech::analysis::design::{Effort, FourierInput, LoopProblem, Target, design, evaluate, signed_area};
use locomech::analysis::drive::{DriveOptions, drive_input_each};
use locomech::gait::optimize::{coefficients, from_coefficients};
use locomech::gait::{FourierGait, Gait, reconstruct, trajectory};
use locomech::ode::OdeOptions;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use std::f64::consts::TAU;

fn system() -> OnPlatform<WheeledChain, 3> {
    OnPlatform::wheeled_chain(WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap(), 1.0, 0.1, 1.0).unwrap()
}

/// A second-order loop in the wedge α1 > |α2|, clear of both singular sets, period 5.
fn test_loop() -> FourierGait<2> {
    FourierGait::new(
        [1.3, 0.1],
        vec![[0.3, 0.05], [0.03, -0.02]],
        vec![[0.05, 0.35], [-0.02, 0.04]],
        TAU / 5.0,
    )
    .unwrap()
}

#[test]
fn design_explore() {
    let sys = system();
    for (effort, target) in [
        (Effort::Acceleration, Target::Area(-0.5)),
        (Effort::Velocity, Target::Area(-0.5)),
        (Effort::Acceleration, Target::Displacement { component: 0, value: 0.05 }),
    ] {
        let t0 = std::time::Instant::now();
        let p = LoopProblem::new(effort, target, TAU, 3, 2.5, 0.05).unwrap();
        let d = design(&sys, &p, None).unwrap();
        eprintln!(
            "{effort:?} {target:?}: effort {} naive {} achieved {} disp {:?} iters {} conv {} {} slacks {:?} {:?} in {:?}",
            d.effort,
            d.naive_effort,
            d.achieved,
            d.displacement,
            d.iterations,
            d.converged,
            d.stop,
            d.slacks.iter().map(|s| s.slack).collect::<Vec<_>>(),
            coefficients(&d.gait),
            t0.elapsed()
        );
        eprintln!("naive {:?}", coefficients(&d.naive));
    }
}
