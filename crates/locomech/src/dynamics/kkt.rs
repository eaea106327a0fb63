//! Dense solves of the small KKT systems of the engine.
//!
//! Gaussian elimination with partial pivoting on a fixed-size row-major array, fully in
//! registers. For the 5×5 and 7×7 systems of a beanie it is several times faster than
//! nalgebra's general LU (which took a third of a frequency sweep's time); `tests/dynamics.rs`
//! checks it against nalgebra on random systems.
//!
//! The system is equilibrated first: every row, then every column, is scaled by the power of
//! two nearest its largest entry (exact, so no rounding is introduced). The singularity test
//! then compares each pivot with entries of size one, whatever the units of the rows and
//! columns: a KKT matrix whose masses and inertias are all `10⁷` times larger (and whose
//! multipliers are therefore `10⁷` times larger too) is the same system.

// Indexing cannot panic here: fixed-size D×D arrays indexed by loop counters below D.
#![allow(clippy::indexing_slicing)]

/// Pivots below this, in the equilibrated system, mean a singular system.
const PIVOT_TOLERANCE: f64 = 1e-13;

/// The power of two nearest `x > 0` (finite), as an exact scale factor.
#[inline(always)]
fn pow2_near(x: f64) -> f64 {
    // frexp-like: the exponent of x, clamped so that the factor and its inverse stay finite
    let e = x.log2().round().clamp(-1000.0, 1000.0) as i32;
    2f64.powi(e)
}

/// Solves `A x = b` for a row-major `A`; `None` when `A` is singular (to working precision)
/// or not finite.
pub fn solve_rows<const D: usize>(mut a: [[f64; D]; D], mut b: [f64; D]) -> Option<[f64; D]> {
    // row equilibration
    for (row, rhs) in a.iter_mut().zip(b.iter_mut()) {
        let m = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(m > 0.0 && m.is_finite()) {
            return None;
        }
        let inv = 1.0 / pow2_near(m);
        row.iter_mut().for_each(|v| *v *= inv);
        *rhs *= inv;
    }
    // column equilibration: x = diag(col_scale)⁻¹ y
    let mut col_scale = [1.0; D];
    for (c, scale) in col_scale.iter_mut().enumerate() {
        let m = a.iter().fold(0.0f64, |m, row| m.max(row[c].abs()));
        if m.is_nan() || m <= 0.0 {
            return None;
        }
        *scale = pow2_near(m);
        let inv = 1.0 / *scale;
        a.iter_mut().for_each(|row| row[c] *= inv);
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
        if best.is_nan() || best <= PIVOT_TOLERANCE {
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
    for (x, s) in b.iter_mut().zip(col_scale) {
        *x /= s;
    }
    b.iter().all(|v| v.is_finite()).then_some(b)
}

/// Solves `A x = b`; `None` when `A` is singular (to working precision).
pub fn solve<const D: usize>(
    a: nalgebra::SMatrix<f64, D, D>,
    b: nalgebra::SVector<f64, D>,
) -> Option<nalgebra::SVector<f64, D>> {
    let rows: [[f64; D]; D] = std::array::from_fn(|r| std::array::from_fn(|c| a[(r, c)]));
    solve_rows(rows, b.into()).map(nalgebra::SVector::from)
}
