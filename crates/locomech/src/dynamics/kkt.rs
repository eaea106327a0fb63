//! Dense solves of the small KKT systems of the engine.
//!
//! Gaussian elimination with partial pivoting on a fixed-size row-major array, fully in
//! registers. For the 5×5 and 7×7 systems of a beanie it is several times faster than
//! nalgebra's general LU (which took a third of a frequency sweep's time); `tests/dynamics.rs`
//! checks it against nalgebra on random systems.

use nalgebra::{SMatrix, SVector};

/// Pivots smaller than this fraction of the largest entry of `A` mean a singular system.
const PIVOT_TOLERANCE: f64 = 1e-13;

/// Solves `A x = b` for a row-major `A`; `None` when `A` is singular (to working precision).
pub fn solve_rows<const D: usize>(mut a: [[f64; D]; D], mut b: [f64; D]) -> Option<[f64; D]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    for k in 0..D {
        let mut p = k;
        let mut best = a[k][k].abs();
        for (r, row) in a.iter().enumerate().skip(k + 1) {
            let v = row[k].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if best.is_nan() || best <= PIVOT_TOLERANCE * scale {
            return None;
        }
        if p != k {
            a.swap(p, k);
            b.swap(p, k);
        }
        let pivot_row = a[k];
        let inv = 1.0 / pivot_row[k];
        for r in k + 1..D {
            let f = a[r][k] * inv;
            if f != 0.0 {
                let row = &mut a[r];
                for c in k + 1..D {
                    row[c] -= f * pivot_row[c];
                }
                b[r] -= f * b[k];
            }
        }
    }
    for k in (0..D).rev() {
        let mut v = b[k];
        for c in k + 1..D {
            v -= a[k][c] * b[c];
        }
        b[k] = v / a[k][k];
    }
    b.iter().all(|v| v.is_finite()).then_some(b)
}

/// Solves `A x = b`; `None` when `A` is singular (to working precision).
pub fn solve<const D: usize>(a: SMatrix<f64, D, D>, b: SVector<f64, D>) -> Option<SVector<f64, D>> {
    let rows: [[f64; D]; D] = std::array::from_fn(|r| std::array::from_fn(|c| a[(r, c)]));
    solve_rows(rows, b.into()).map(SVector::from)
}
