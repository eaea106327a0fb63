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

/// The power of two nearest `x > 0` (finite), as an exact scale factor: `2^round(log₂ x)`,
/// clamped to `2^±1000` so that the factor and its inverse stay finite. Read off the bits of
/// `x` (its exponent, plus one when the mantissa is at least √2), without `log₂` or `powi`.
#[inline(always)]
pub fn pow2_near(x: f64) -> f64 {
    // the mantissa bits of √2 = 1.6A09E667F3BCC9…₁₆: a mantissa at or above them rounds up
    const SQRT2_MANTISSA: u64 = 0x6_A09E_667F_3BCD;
    const MANTISSA: u64 = (1 << 52) - 1;
    let bits = x.to_bits();
    let biased = (bits >> 52) & 0x7ff;
    let e = if biased == 0 {
        // subnormal: rare, so the slow path
        x.log2().round().clamp(-1000.0, 1000.0) as i64
    } else {
        let up = i64::from(bits & MANTISSA >= SQRT2_MANTISSA);
        (biased as i64 - 1023 + up).clamp(-1000, 1000)
    };
    f64::from_bits(((e + 1023) as u64) << 52)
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

/// Solves a 3 × 3 system `A x = b` by the adjugate (Cramer's rule): a handful of products
/// instead of an elimination, for the smallest systems of the engine. `None` when `A` is
/// singular to working precision — `|det A|` below `10⁻¹³` times the product of its row norms,
/// a test that does not depend on the units of the rows — or not finite. Matrices whose
/// entries are so large or small that these products leave the range of `f64` are first
/// equilibrated like [`solve_rows`] (rows, then columns, by exact powers of two).
pub fn solve3(a: &nalgebra::SMatrix<f64, 3, 3>, b: &nalgebra::SVector<f64, 3>) -> Option<nalgebra::SVector<f64, 3>> {
    /// The product of the squared row norms stays within these bounds: det and adjugate
    /// then neither overflow nor lose their digits to underflow.
    const RANGE: std::ops::RangeInclusive<f64> = 1e-200..=1e200;
    let rows = |a: &nalgebra::SMatrix<f64, 3, 3>| {
        (0..3).fold(1.0, |acc, r| {
            acc * (a[(r, 0)] * a[(r, 0)] + a[(r, 1)] * a[(r, 1)] + a[(r, 2)] * a[(r, 2)])
        })
    };
    let cramer = |a: &nalgebra::SMatrix<f64, 3, 3>, b: &nalgebra::SVector<f64, 3>, rows: f64| {
        let adj = crate::connection::pfaffian::adjugate3(a);
        let det = a[(0, 0)] * adj[(0, 0)] + a[(0, 1)] * adj[(1, 0)] + a[(0, 2)] * adj[(2, 0)];
        (det * det >= PIVOT_TOLERANCE * PIVOT_TOLERANCE * rows).then(|| adj * b * (1.0 / det))
    };
    let r = rows(a);
    if RANGE.contains(&r) {
        return cramer(a, b, r).filter(|x| x.iter().all(|v| v.is_finite()));
    }
    // rows, then columns (x = diag(scale)⁻¹ y), to entries of size one
    let mut a = *a;
    let mut b = *b;
    for r in 0..3 {
        let m = a[(r, 0)].abs().max(a[(r, 1)].abs()).max(a[(r, 2)].abs());
        if !(m > 0.0 && m.is_finite()) {
            return None;
        }
        let inv = 1.0 / pow2_near(m);
        for c in 0..3 {
            a[(r, c)] *= inv;
        }
        b[r] *= inv;
    }
    let mut scale = [1.0; 3];
    for (c, s) in scale.iter_mut().enumerate() {
        let m = a[(0, c)].abs().max(a[(1, c)].abs()).max(a[(2, c)].abs());
        if m.is_nan() || m <= 0.0 {
            return None;
        }
        *s = pow2_near(m);
        let inv = 1.0 / *s;
        for r in 0..3 {
            a[(r, c)] *= inv;
        }
    }
    let y = cramer(&a, &b, rows(&a))?;
    let x = nalgebra::SVector::<f64, 3>::from_fn(|r, _| y[r] / scale[r]);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Solves `A x = b`; `None` when `A` is singular (to working precision).
pub fn solve<const D: usize>(
    a: nalgebra::SMatrix<f64, D, D>,
    b: nalgebra::SVector<f64, D>,
) -> Option<nalgebra::SVector<f64, D>> {
    let rows: [[f64; D]; D] = std::array::from_fn(|r| std::array::from_fn(|c| a[(r, c)]));
    solve_rows(rows, b.into()).map(nalgebra::SVector::from)
}
