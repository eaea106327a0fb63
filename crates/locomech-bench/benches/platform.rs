//! Benchmarks of the robot-on-platform workloads: the mechanical connection, its exact
//! exterior-derivative grid, and a drive of a passive robot.
//!
//! `cargo bench -p locomech-bench --bench platform`.

#![allow(clippy::unwrap_used)] // a benchmark: an unwrap that fails is a failed run

use divan::{Bencher, black_box};
use locomech::analysis::drive::{DriveOptions, PlatformInputs, drive};
use locomech::connection::LocalConnection;
use locomech::connection::grid::ShapeGrid;
use locomech::figures::curvature_field;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SVector;
use std::f64::consts::FRAC_PI_2;

fn main() {
    divan::main();
}

fn system() -> OnPlatform<WheeledChain, 3> {
    let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    OnPlatform::wheeled_chain(chain, 1.0, 0.1, 1.0).unwrap()
}

#[divan::bench]
fn a_ext_eval(b: Bencher) {
    let sys = system();
    b.bench(|| sys.connection(black_box(&SVector::<f64, 2>::new(0.5, -0.3))).unwrap());
}

#[divan::bench(sample_count = 100)]
fn a_ext_exterior_derivative_grid_201x201(b: Bencher) {
    let sys = system();
    let grid = ShapeGrid::new(-FRAC_PI_2, FRAC_PI_2, 201).unwrap();
    b.bench(|| curvature_field(&sys, black_box(&grid)));
}

#[divan::bench(sample_count = 20)]
fn drive_100s_small_inputs(b: Bencher) {
    let sys = system();
    let inputs = PlatformInputs {
        amplitude: 0.0005,
        omega: 1.0,
        phase: FRAC_PI_2,
        phase_rate: std::f64::consts::PI / 100.0,
    };
    b.bench(|| drive(&sys, inputs, [-0.6, -0.15], 100.0, &DriveOptions::default()).unwrap());
}
