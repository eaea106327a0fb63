//! Benchmarks of the three-link snake workloads: connection evaluation, the 201×201 exact
//! exterior-derivative grid, one gait, and the 1000-gait batch (in process, both cores).
//!
//! `cargo bench -p locomech-bench --bench snake`; `bench/run_all.py` reads divan's table.

#![allow(clippy::unwrap_used)] // a benchmark: an unwrap that fails is a failed run

use divan::{Bencher, black_box};
use locomech::connection::grid::ShapeGrid;
use locomech::connection::{LocalConnection, exterior_derivative};
use locomech::figures::curvature_field;
use locomech::gait::{EllipseGait, reconstruct};
use locomech::ode::OdeOptions;
use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
use nalgebra::SVector;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};

fn main() {
    divan::main();
}

fn snake() -> WheeledChain {
    WheeledChain::three_link(1.0, BodyFrame::Link1).unwrap()
}

#[divan::bench]
fn connection_eval(b: Bencher) {
    let s = snake();
    b.bench(|| s.connection(black_box(&SVector::<f64, 2>::new(0.4, -0.7))).unwrap());
}

#[divan::bench]
fn exterior_derivative_eval(b: Bencher) {
    let s = snake();
    b.bench(|| exterior_derivative(&s, black_box([0.4, -0.7])).unwrap());
}

#[divan::bench(sample_count = 200)]
fn exterior_derivative_grid_201x201(b: Bencher) {
    let s = snake();
    let grid = ShapeGrid::new(-FRAC_PI_2, FRAC_PI_2, 201).unwrap();
    b.bench(|| curvature_field(&s, black_box(&grid)));
}

#[divan::bench]
fn gait_centred_unit_circle_rtol1e_9(b: Bencher) {
    let s = snake();
    let opts = OdeOptions::with_tolerances(1e-9, 1e-12);
    let gait = EllipseGait::new([0.0, 0.0], [1.0, 1.0], FRAC_PI_2, 1.0).unwrap();
    b.bench(|| reconstruct(&s, black_box(&gait), &opts).unwrap());
}

#[divan::bench(sample_count = 20)]
fn gait_batch_1000_rtol1e_9(b: Bencher) {
    let s = snake();
    let opts = OdeOptions::with_tolerances(1e-9, 1e-12);
    let gaits: Vec<EllipseGait> = (0..1000)
        .map(|k| {
            let amp = 0.2 + 0.8 * k as f64 / 999.0;
            let phase = if k % 2 == 0 { FRAC_PI_2 } else { FRAC_PI_3 };
            EllipseGait::new([0.0, 0.0], [amp, amp], phase, 1.0).unwrap()
        })
        .collect();
    b.bench(|| {
        gaits
            .par_iter()
            .map(|g| reconstruct(&s, g, &opts).unwrap().displacement.x)
            .sum::<f64>()
    });
}
