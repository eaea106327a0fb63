//! Benchmarks of the three-link snake workloads: connection evaluation, the 201×201 exact
//! exterior-derivative grid, one gait, and the 1000-gait batch (in process, both cores).

#![allow(clippy::unwrap_used)] // a test: an unwrap that fails is a failing test

use criterion::{Criterion, criterion_group, criterion_main};
use locomech::connection::grid::ShapeGrid;
use locomech::connection::{LocalConnection, exterior_derivative};
use locomech::figures::curvature_field;
use locomech::gait::{EllipseGait, reconstruct};
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SVector;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};
use std::hint::black_box;

fn batch_gaits() -> Vec<EllipseGait> {
    (0..1000)
        .map(|k| {
            let b = 0.2 + 0.8 * k as f64 / 999.0;
            let phase = if k % 2 == 0 { FRAC_PI_2 } else { FRAC_PI_3 };
            EllipseGait::new([0.0, 0.0], [b, b], phase, 1.0).unwrap()
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let snake = WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap();
    c.bench_function("connection_eval", |b| {
        b.iter(|| snake.connection(black_box(&SVector::<f64, 2>::new(0.4, -0.7))).unwrap())
    });
    c.bench_function("exterior_derivative_eval", |b| {
        b.iter(|| exterior_derivative(&snake, black_box([0.4, -0.7])).unwrap())
    });
    let grid = ShapeGrid::new(-FRAC_PI_2, FRAC_PI_2, 201).unwrap();
    c.bench_function("exterior_derivative_grid_201x201", |b| {
        b.iter(|| curvature_field(&snake, black_box(&grid)))
    });
    let opts = OdeOptions::with_tolerances(1e-9, 1e-12);
    let gait = EllipseGait::new([0.0, 0.0], [1.0, 1.0], FRAC_PI_2, 1.0).unwrap();
    c.bench_function("gait_centred_unit_circle_rtol1e-9", |b| {
        b.iter(|| reconstruct(&snake, black_box(&gait), &opts).unwrap())
    });
    let gaits = batch_gaits();
    let mut group = c.benchmark_group("batch");
    group.sample_size(20);
    group.bench_function("gait_batch_1000_rtol1e-9", |b| {
        b.iter(|| {
            gaits
                .par_iter()
                .map(|g| reconstruct(&snake, g, &opts).unwrap().displacement.x)
                .sum::<f64>()
        })
    });
    group.finish();
}

criterion_group!(snake_benches, benches);
criterion_main!(snake_benches);
