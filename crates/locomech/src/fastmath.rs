//! A fast `sin_cos` for moderate arguments.
//!
//! `libm`'s `sincos` took a third of a gait batch's time. For `|x| < 2²⁰·π/2` this one reduces
//! the argument by Cody–Waite (π/2 split in two parts, the first with 33 significant bits, so
//! `k·(π/2)₁` is exact) and evaluates the classic minimax polynomials of the fdlibm kernels on
//! `[−π/4, π/4]`; larger or non-finite arguments fall back to the standard library. The tests
//! bound its error against `f64::sin_cos` (a couple of ulps).

/// π/2 to 33 bits (exact multiples for |k| < 2²⁰).
const PIO2_1: f64 = 1.570_796_326_734_125_6;
/// π/2 − PIO2_1.
const PIO2_1T: f64 = 6.077_100_506_506_192e-11;
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
const LIMIT: f64 = 1.6e6;

const S1: f64 = -1.666_666_666_666_663_2e-1;
const S2: f64 = 8.333_333_333_322_49e-3;
const S3: f64 = -1.984_126_982_985_795e-4;
const S4: f64 = 2.755_731_370_707_007e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;

const C1: f64 = 4.166_666_666_666_66e-2;
const C2: f64 = -1.388_888_888_887_411e-3;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

#[inline(always)]
fn kernel_sin(r: f64) -> f64 {
    let z = r * r;
    let p = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    r + r * z * (S1 + z * p)
}

#[inline(always)]
fn kernel_cos(r: f64) -> f64 {
    let z = r * r;
    let p = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * p)
}

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= LIMIT {
        return x.sin_cos();
    }
    // round to nearest by the 1.5·2⁵² trick (exact for |x · 2/π| < 2⁵¹; no libm call)
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let k = (x * INV_PIO2 + SHIFTER) - SHIFTER;
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_the_standard_library() {
        let mut seed = 88172645463325252u64;
        let mut worst = 0.0f64;
        for i in 0..2_000_000 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            let x = match i % 3 {
                0 => (u - 0.5) * 8.0,
                1 => (u - 0.5) * 400.0,
                _ => (u - 0.5) * 2e6,
            };
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // absolute error relative to 1 (the functions' scale), in ulps of 1
            let e = ((s - s0).abs().max((c - c0).abs())) / f64::EPSILON;
            worst = worst.max(e);
            assert!(e <= 2.0, "x = {x}: ({s}, {c}) vs ({s0}, {c0})");
        }
        assert!(worst <= 2.0, "{worst}");
    }

    #[test]
    fn special_values() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        for x in [1e-300, -1e-20, 1e-8] {
            let (s, c) = sin_cos(x);
            assert_eq!(s, x);
            assert_eq!(c, 1.0);
        }
    }

    /// Against correctly rounded values from an mpmath oracle (`tests/oracle/trig_oracle.py`),
    /// over small, moderate and huge arguments (past the fallback limit) and the doubles
    /// nearest to multiples of π/2: within 2 ulp of 1 everywhere.
    #[test]
    fn agrees_with_the_high_precision_oracle() {
        let data: serde_json::Value =
            serde_json::from_str(include_str!("../tests/oracle/trig_reference.json")).unwrap();
        let values = data["values"].as_array().unwrap();
        assert!(values.len() > 1000);
        for v in values {
            let x = v["x"].as_f64().unwrap();
            let (s, c) = sin_cos(x);
            let (s0, c0) = (v["sin"].as_f64().unwrap(), v["cos"].as_f64().unwrap());
            let e = (s - s0).abs().max((c - c0).abs()) / f64::EPSILON;
            assert!(e <= 2.0, "x = {x}: ({s}, {c}) vs ({s0}, {c0}): {e} ulp");
        }
    }
}
