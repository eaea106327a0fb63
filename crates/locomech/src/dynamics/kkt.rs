//! Dense solves of the small KKT systems of the engine.
//!
//! Gaussian elimination with partial pivoting on a fixed-size matrix, fully in registers. For
//! the 5×5 and 7×7 systems of a beanie it is several times faster than nalgebra's general LU
//! (which took a third of a frequency sweep's time); `tests/dynamics.rs` checks it against
//! nalgebra on random systems.

use nalgebra::{SMatrix, SVector};

/// Pivots smaller than this fraction of the largest entry of `A` mean a singular system.
const PIVOT_TOLERANCE: f64 = 1e-13;

/// Solves `A x = b`; `None` when `A` is singular (to working precision).
pub fn solve<const D: usize>(mut a: SMatrix<f64, D, D>, mut b: SVector<f64, D>) -> Option<SVector<f64, D>> {
    let scale = a.amax();
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    for k in 0..D {
        // pivot: the largest entry of column k at or below the diagonal
        let mut p = k;
        let mut best = a[(k, k)].abs();
        for r in k + 1..D {
            let v = a[(r, k)].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if best.is_nan() || best <= PIVOT_TOLERANCE * scale {
            return None;
        }
        if p != k {
            a.swap_rows(p, k);
            b.swap_rows(p, k);
        }
        let inv = 1.0 / a[(k, k)];
        for r in k + 1..D {
            let f = a[(r, k)] * inv;
            if f != 0.0 {
                for c in k + 1..D {
                    a[(r, c)] -= f * a[(k, c)];
                }
                b[r] -= f * b[k];
            }
        }
    }
    for k in (0..D).rev() {
        let mut v = b[k];
        for c in k + 1..D {
            v -= a[(k, c)] * b[c];
        }
        b[k] = v / a[(k, k)];
    }
    b.iter().all(|v| v.is_finite()).then_some(b)
}
