//! Benchmarks of the robot-on-platform workloads: the mechanical connection, its exact
//! exterior-derivative grid, and a drive of a passive robot.

#![allow(clippy::unwrap_used)] // a test: an unwrap that fails is a failing test

use criterion::{Criterion, criterion_group, criterion_main};
use locomech::analysis::drive::{DriveOptions, PlatformInputs, drive};
use locomech::connection::LocalConnection;
use locomech::connection::grid::ShapeGrid;
use locomech::figures::curvature_field;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SVector;
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let chain = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    let sys = OnPlatform::wheeled_chain(chain, 1.0, 0.1, 1.0).unwrap();
    c.bench_function("a_ext_eval", |b| {
        b.iter(|| sys.connection(black_box(&SVector::<f64, 2>::new(0.5, -0.3))).unwrap())
    });
    let grid = ShapeGrid::new(-FRAC_PI_2, FRAC_PI_2, 201).unwrap();
    c.bench_function("a_ext_exterior_derivative_grid_201x201", |b| {
        b.iter(|| curvature_field(&sys, black_box(&grid)))
    });
    let inputs = PlatformInputs {
        amplitude: 0.0005,
        omega: 1.0,
        phase: FRAC_PI_2,
        phase_rate: std::f64::consts::PI / 100.0,
    };
    let mut group = c.benchmark_group("drive");
    group.sample_size(20);
    group.bench_function("drive_100s_small_inputs", |b| {
        b.iter(|| drive(&sys, inputs, [-0.6, -0.15], 100.0, &DriveOptions::default()).unwrap())
    });
    group.finish();
}

criterion_group!(platform_benches, benches);
criterion_main!(platform_benches);
