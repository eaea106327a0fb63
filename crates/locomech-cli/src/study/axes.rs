//! The points of a study: axes of values and how they combine (a Cartesian product, a zip, or
//! a seeded random sample). Point `i` is computed from `i` alone, so a shard never enumerates
//! the points of the others, and the order is fixed by the study file.

use super::eval::Value;

/// How an axis's values spread between its end points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spread {
    /// Evenly spaced.
    Linear,
    /// Evenly spaced in the logarithm (geometric).
    Log,
}

/// The values of one axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// These values, in this order.
    List(Vec<Value>),
    /// `count` values from `lo` to `hi` (both included); in a random sample, the interval
    /// itself (`count` is `None`).
    Range {
        /// First end point.
        lo: f64,
        /// Second end point.
        hi: f64,
        /// Linear or logarithmic.
        spread: Spread,
        /// How many values (`None` in a random sample).
        count: Option<usize>,
    },
}

impl Values {
    /// How many values (a random sample's range counts as one).
    pub fn len(&self) -> usize {
        match self {
            Values::List(v) => v.len(),
            Values::Range { count, .. } => count.unwrap_or(1),
        }
    }

    /// Value `k` (`k < len()`): end points are exact, interior values are
    /// `lo + (hi − lo)·k/(n − 1)`, or `exp(ln lo + (ln hi − ln lo)·k/(n − 1))` on a log range
    /// (with the `libm` crate's `exp` and `log`, so that every machine computes the same bits).
    pub fn at(&self, k: usize) -> Value {
        match self {
            Values::List(v) => v.get(k).or(v.last()).cloned().unwrap_or(Value::Num(f64::NAN)),
            Values::Range { lo, hi, spread, count } => {
                let n = count.unwrap_or(1);
                if k == 0 || n < 2 {
                    return Value::Num(*lo);
                }
                if k + 1 >= n {
                    return Value::Num(*hi);
                }
                let f = k as f64 / (n - 1) as f64;
                Value::Num(match spread {
                    Spread::Linear => lo + (hi - lo) * f,
                    Spread::Log => libm::exp(libm::log(*lo) + (libm::log(*hi) - libm::log(*lo)) * f),
                })
            }
        }
    }

    /// The value of a uniform variate `u ∈ [0, 1)`: uniform on a linear range, log-uniform on a
    /// log range, one of a list's values with equal probability.
    pub fn draw(&self, u: f64) -> Value {
        match self {
            Values::List(v) => {
                let k = ((u * v.len() as f64) as usize).min(v.len().saturating_sub(1));
                self.at(k)
            }
            Values::Range { lo, hi, spread, .. } => Value::Num(match spread {
                Spread::Linear => lo + (hi - lo) * u,
                Spread::Log => libm::exp(libm::log(*lo) + (libm::log(*hi) - libm::log(*lo)) * u),
            }),
        }
    }

    /// A short description for `study plan` (`10 values, 0.3 … 2 (log)`).
    pub fn describe(&self) -> String {
        match self {
            Values::List(v) if v.len() <= 4 => {
                let shown: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                format!("{} values [{}]", v.len(), shown.join(", "))
            }
            Values::List(v) => format!("{} values [{}, …, {}]", v.len(), self.at(0), self.at(v.len() - 1)),
            Values::Range { lo, hi, spread, count } => {
                let kind = match spread {
                    Spread::Linear => "",
                    Spread::Log => " (log)",
                };
                let (lo, hi) = (crate::output::num(*lo), crate::output::num(*hi));
                match count {
                    Some(n) => format!("{n} values, {lo} … {hi}{kind}"),
                    None => format!("uniform on [{lo}, {hi}]{kind}"),
                }
            }
        }
    }
}

/// One named axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter it sets.
    pub name: String,
    /// Its values.
    pub values: Values,
}

/// How the axes combine into points.
#[derive(Debug, Clone, PartialEq)]
pub enum Design {
    /// The Cartesian product of groups of axes, in file order, the first group varying slowest
    /// and the last fastest (nested loops); the axes of one group (a `zip` label) advance
    /// together.
    Product {
        /// Axis indices per group.
        groups: Vec<Vec<usize>>,
    },
    /// Every axis advances together (equal lengths).
    Zip,
    /// `count` points drawn at random: axis `j` of point `i` is drawn from SplitMix64 output
    /// `i·(number of axes) + j` of the stream seeded with `seed`.
    Sample {
        /// Number of points.
        count: usize,
        /// Seed.
        seed: u64,
    },
}

impl Design {
    /// The number of points, or `None` if it does not fit a `usize`.
    pub fn points(&self, axes: &[Axis]) -> Option<usize> {
        match self {
            Design::Product { groups } => groups.iter().try_fold(1usize, |n, g| {
                n.checked_mul(g.first().map_or(1, |&a| axes[a].values.len()))
            }),
            Design::Zip => Some(axes.first().map_or(0, |a| a.values.len())),
            Design::Sample { count, .. } => Some(*count),
        }
    }

    /// The axis values of point `i`, in axis order.
    pub fn point(&self, axes: &[Axis], i: usize) -> Vec<Value> {
        let mut out = vec![Value::Num(f64::NAN); axes.len()];
        match self {
            Design::Product { groups } => {
                let mut rest = i;
                for g in groups.iter().rev() {
                    let len = g.first().map_or(1, |&a| axes[a].values.len()).max(1);
                    let k = rest % len;
                    rest /= len;
                    for &a in g {
                        out[a] = axes[a].values.at(k);
                    }
                }
            }
            Design::Zip => {
                for (o, a) in out.iter_mut().zip(axes) {
                    *o = a.values.at(i);
                }
            }
            Design::Sample { seed, .. } => {
                let n = axes.len() as u64;
                for (j, (o, a)) in out.iter_mut().zip(axes).enumerate() {
                    let k = (i as u64).wrapping_mul(n).wrapping_add(j as u64);
                    *o = a.values.draw(unit(splitmix64(*seed, k)));
                }
            }
        }
        out
    }

    /// A short description for `study plan`.
    pub fn describe(&self, axes: &[Axis]) -> String {
        match self {
            Design::Product { groups } => {
                let parts: Vec<String> = groups
                    .iter()
                    .map(|g| {
                        let names: Vec<&str> = g.iter().map(|&a| axes[a].name.as_str()).collect();
                        let len = g.first().map_or(0, |&a| axes[a].values.len());
                        if names.len() == 1 {
                            format!("{} ({len})", names.join(""))
                        } else {
                            format!("zip({}) ({len})", names.join(", "))
                        }
                    })
                    .collect();
                format!("product of {}", parts.join(" × "))
            }
            Design::Zip => format!(
                "zip of {}",
                axes.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", ")
            ),
            Design::Sample { count, seed } => format!("random sample of {count} points (seed {seed})"),
        }
    }
}

/// Output `k` (0-based) of the SplitMix64 generator seeded with `seed` (Steele, Lea and Flood,
/// 2014): the state after `k + 1` increments of the golden-ratio constant, mixed.
pub fn splitmix64(seed: u64, k: u64) -> u64 {
    let mut z = seed.wrapping_add(k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform variate in `[0, 1)` from 64 random bits (their top 53).
pub fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_stream() {
        // the first outputs for seed 0 of the reference C implementation (Vigna, splitmix64.c)
        assert_eq!(splitmix64(0, 0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0, 1), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(splitmix64(0, 2), 0x06C4_5D18_8009_454F);
        assert!(unit(u64::MAX) < 1.0 && unit(0) == 0.0);
    }

    fn axis(name: &str, values: Values) -> Axis {
        Axis {
            name: name.into(),
            values,
        }
    }

    fn nums(v: &[Value]) -> Vec<f64> {
        v.iter()
            .map(|x| match x {
                Value::Num(v) => *v,
                _ => f64::NAN,
            })
            .collect()
    }

    #[test]
    fn products_vary_the_last_axis_fastest_and_zip_groups_together() {
        let axes = vec![
            axis("a", Values::List(vec![Value::Num(1.0), Value::Num(2.0)])),
            axis(
                "b",
                Values::Range {
                    lo: 0.0,
                    hi: 1.0,
                    spread: Spread::Linear,
                    count: Some(3),
                },
            ),
            axis(
                "c",
                Values::List(vec![Value::Num(10.0), Value::Num(20.0), Value::Num(30.0)]),
            ),
        ];
        let d = Design::Product {
            groups: vec![vec![0], vec![1, 2]],
        };
        assert_eq!(d.points(&axes), Some(6));
        let all: Vec<Vec<f64>> = (0..6).map(|i| nums(&d.point(&axes, i))).collect();
        assert_eq!(all[0], [1.0, 0.0, 10.0]);
        assert_eq!(all[1], [1.0, 0.5, 20.0]);
        assert_eq!(all[2], [1.0, 1.0, 30.0]);
        assert_eq!(all[3], [2.0, 0.0, 10.0]);
        let full = Design::Product {
            groups: vec![vec![0], vec![1], vec![2]],
        };
        assert_eq!(full.points(&axes), Some(18));
        assert_eq!(nums(&full.point(&axes, 1)), [1.0, 0.0, 20.0]);
        assert_eq!(nums(&full.point(&axes, 3)), [1.0, 0.5, 10.0]);
        assert_eq!(nums(&full.point(&axes, 17)), [2.0, 1.0, 30.0]);
    }

    #[test]
    fn log_ranges_are_geometric_with_exact_ends() {
        let v = Values::Range {
            lo: 0.1,
            hi: 1000.0,
            spread: Spread::Log,
            count: Some(5),
        };
        let got: Vec<f64> = (0..5).map(|k| nums(&[v.at(k)])[0]).collect();
        assert_eq!(got[0], 0.1);
        assert_eq!(got[4], 1000.0);
        for (g, want) in got.iter().zip([0.1, 1.0, 10.0, 100.0, 1000.0]) {
            assert!((g - want).abs() <= 1e-12 * want, "{g} vs {want}");
        }
    }

    #[test]
    fn samples_are_reproducible_and_in_range() {
        let axes = vec![
            axis(
                "k",
                Values::Range {
                    lo: 0.1,
                    hi: 10.0,
                    spread: Spread::Log,
                    count: None,
                },
            ),
            axis(
                "A",
                Values::Range {
                    lo: -1.0,
                    hi: 1.0,
                    spread: Spread::Linear,
                    count: None,
                },
            ),
        ];
        let d = Design::Sample { count: 1000, seed: 7 };
        let pts: Vec<Vec<f64>> = (0..1000).map(|i| nums(&d.point(&axes, i))).collect();
        assert_eq!(pts[123], nums(&d.point(&axes, 123)));
        assert!(
            pts.iter()
                .all(|p| (0.1..10.0).contains(&p[0]) && (-1.0..1.0).contains(&p[1]))
        );
        // log-uniform: about half below the geometric mean 1; uniform: about half below 0
        let below = pts.iter().filter(|p| p[0] < 1.0).count();
        let neg = pts.iter().filter(|p| p[1] < 0.0).count();
        assert!(
            (420..580).contains(&below) && (420..580).contains(&neg),
            "{below} {neg}"
        );
        let other = Design::Sample { count: 1000, seed: 8 };
        assert_ne!(nums(&other.point(&axes, 0)), pts[0]);
    }
}
