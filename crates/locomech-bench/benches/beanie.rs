//! Benchmarks of the beanie on an actuated platform: one frequency of the sweep and the
//! 100-frequency sweep of `bench/compare_beanie_sweep.py` (ω over 0.3:2.0, A = 1, T = 300,
//! DOP853 rtol 1e-8, atol 1e-10).
//!
//! `cargo bench -p locomech-bench --bench beanie`.

#![allow(clippy::unwrap_used)] // a benchmark: an unwrap that fails is a failed run

use divan::{Bencher, black_box};
use locomech::analysis::frequency::{Sweep, frequencies, mean_forward_momentum, sweep};
use locomech::ode::OdeOptions;
use locomech::system::beanie::BeanieParams;

fn main() {
    divan::main();
}

fn request() -> Sweep {
    Sweep {
        beanie: BeanieParams::default(),
        platform_mass: 1.0,
        amplitude: 1.0,
        t_end: 300.0,
        initial: (0.0, 0.0),
        ode: OdeOptions {
            rtol: 1e-8,
            atol: 1e-10,
            ..OdeOptions::default()
        },
        velocity_law: false,
    }
}

/// One in-band frequency (ω = 1.2), single thread.
#[divan::bench(sample_count = 20)]
fn one_frequency_t300(b: Bencher) {
    let s = request();
    b.bench(|| mean_forward_momentum(&s, black_box(1.2)).unwrap());
}

/// The 100-frequency sweep on the rayon pool.
#[divan::bench(sample_count = 10)]
fn sweep_100_frequencies_t300(b: Bencher) {
    let s = request();
    let omegas = frequencies(0.3, 2.0, 100).unwrap();
    b.bench(|| sweep(&s, black_box(&omegas), &|_| ()));
}
