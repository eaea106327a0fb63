//! A figure beyond the paper: why the beanie on a shaken platform moves forward only in the
//! band `[ω_nat, ω_mod]`, how its forward momentum grows there, how stable its undulation is,
//! and how it reverses outside (docs/theory.md).

use super::{Check, Detail, Figure, FigureError, Table, columns_table, number};
use crate::analysis::band::{BandError, Start, Theory};
use crate::analysis::frequency::{Sweep, mean_forward_momentum};
use crate::ode::OdeOptions;
use crate::system::beanie::{BeanieParams, DriveLaw};
#[cfg(feature = "rayon")]
use rayon::prelude::*;

impl From<BandError> for FigureError {
    fn from(e: BandError) -> Self {
        Self::Band(Box::new(e))
    }
}

/// The parameters of Fig. beanieBand.
#[derive(Debug, Clone, PartialEq)]
pub struct BandParams {
    /// The beanie (the paper's second set: `C = 0.5`).
    pub beanie: BeanieParams,
    /// Frequencies scanned for the rate's sign changes.
    pub scan_samples: usize,
    /// The check of the theory against the engine: `(ω range, points, amplitude, periods)`.
    pub check: ((f64, f64), usize, f64, usize),
    /// The maps' frequency axis `(lo, hi, n)`.
    pub map_omega: (f64, f64, usize),
    /// The `(ω, A)` map's amplitude axis `(lo, hi, n)`.
    pub map_amplitude: (f64, f64, usize),
    /// The `(ω, C)` map's body-inertia axis `(lo, hi, n)`, at amplitude 1.
    pub map_inertia: (f64, f64, usize),
    /// The maps' final time `T` (their metric is the paper's: mean `J_LT` over the final
    /// three periods).
    pub map_t_end: f64,
    /// The growth-law runs: frequencies, amplitude 1, final time.
    pub growth: (Vec<f64>, f64),
    /// The reversal runs: `(ω range, points, final time)`, amplitude 1.
    pub reversals: ((f64, f64), usize, f64),
    /// The undulation's momenta (log-spaced `(lo, hi, n)`) at the growth-law frequencies.
    pub floquet_momenta: (f64, f64, usize),
    /// Integrator settings of the runs.
    pub ode: OdeOptions,
}

/// Fig. beanieBand.
#[derive(Debug, Clone)]
pub struct BeanieBand {
    /// The parameters.
    pub params: BandParams,
    /// `ω_nat`, `ω_mod` (closed forms) and the band from the rate.
    pub omega_nat: f64,
    /// `ω_mod`.
    pub omega_mod: f64,
    /// The band where `g > 0`.
    pub band: [f64; 2],
    /// The resonances `(ω, order)`.
    pub resonances: Vec<(f64, u32)>,
    /// `(ω, g, rest rate)` of the scan.
    pub scan: Vec<[f64; 3]>,
    /// `(ω, theory, measured)` early growth per `A²`, started on the response (`None`: on a
    /// resonance).
    pub check: Vec<(f64, Option<[f64; 2]>)>,
    /// The `(ω, A)` map of mean `J_LT`, row-major by amplitude.
    pub map_amplitude: Vec<Option<f64>>,
    /// The `(ω, C)` map of mean `J_LT`, row-major by inertia.
    pub map_inertia: Vec<Option<f64>>,
    /// Growth-law runs: `(ω, c A², fitted exponent, its standard error, J³/(3t), points)`.
    pub growth: Vec<GrowthRun>,
    /// Reversals: `(ω, mean time between J_LT reversals, between heading switches)`.
    pub reversals: Vec<(f64, Option<f64>, Option<f64>)>,
    /// The undulation's spectral radius: `(J, radius per growth frequency)`, and at `−J` for
    /// `J ≤ 1` (beyond, the leading wheel's instability grows by more than `e^{aJT/(C + m a²)}`
    /// per period, past what a shooting residual can resolve).
    pub floquet: Vec<FloquetRow>,
}

/// `(J, the undulation's spectral radius at each growth-law frequency, the same at −J)`.
pub type FloquetRow = (f64, Vec<f64>, Option<Vec<f64>>);

/// One long run of the growth-law panel.
#[derive(Debug, Clone, PartialEq)]
pub struct GrowthRun {
    /// Frequency.
    pub omega: f64,
    /// The averaged law's rate `c A²` (`J³ ≈ 3 c A² t`).
    pub predicted: f64,
    /// The fitted exponent of `J ∝ t^γ` on `[T/10, T]`.
    pub exponent: f64,
    /// Its standard error.
    pub exponent_se: f64,
    /// The measured `J³/(3t)` rate.
    pub rate: f64,
    /// `(t, J_LT)` period means.
    pub points: Vec<[f64; 2]>,
}

/// `n` values from `lo` to `hi`.
fn axis((lo, hi, n): (f64, f64, usize)) -> Vec<f64> {
    crate::ode::linspace(lo, hi, n)
}

/// `f` over `items`, in parallel where rayon is on; results in order.
fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "rayon")]
    return items.par_iter().map(f).collect();
    #[cfg(not(feature = "rayon"))]
    return items.iter().map(f).collect();
}

impl Figure for BeanieBand {
    type Params = BandParams;
    const LABEL: &'static str = "beanieBand";

    fn params(detail: Detail) -> Result<BandParams, FigureError> {
        let full = detail == Detail::Full;
        Ok(BandParams {
            beanie: BeanieParams::new(1.0, 1.0, 0.5, 1.0, 1.0)?,
            scan_samples: if full { 400 } else { 100 },
            check: ((0.3, 2.5), if full { 200 } else { 24 }, 0.01, 20),
            map_omega: (0.5, 2.5, if full { 100 } else { 12 }),
            map_amplitude: (0.05, 2.0, if full { 100 } else { 6 }),
            map_inertia: (0.2, 2.0, if full { 100 } else { 6 }),
            map_t_end: if full { 150.0 } else { 100.0 },
            // the same T at both levels: the averaged law is checked at the T it is stated for
            growth: (vec![1.1, 1.3, 1.6], 1e4),
            reversals: (
                (0.4, 2.5),
                if full { 64 } else { 10 },
                if full { 3000.0 } else { 2000.0 },
            ),
            floquet_momenta: (0.01, 100.0, if full { 41 } else { 9 }),
            ode: OdeOptions::with_tolerances(1e-9, 1e-11),
        })
    }

    fn compute(p: &BandParams) -> Result<Self, FigureError> {
        let law = DriveLaw::RotatedSine;
        let th = Theory::new(&p.beanie, law)?;
        let band = th.band(p.scan_samples)?;
        let scan = band
            .scan
            .iter()
            .map(|&[w, g]| Ok([w, g, th.growth(w).map_or(f64::NAN, |r| r.rest_rate)]))
            .collect::<Result<Vec<_>, FigureError>>()?;
        let ((lo, hi), n, a, periods) = p.check;
        let check_omegas = axis((lo, hi, n));
        let tight = OdeOptions::with_tolerances(1e-11, 1e-13);
        let check = par_map(&check_omegas, |&w| {
            match th.early_growth(w, a, periods, Start::Response, &tight) {
                Ok(e) => Ok((w, Some([e.theory / (a * a), e.rate / (a * a)]))),
                Err(BandError::Resonance { .. }) => Ok((w, None)),
                Err(e) => Err(e),
            }
        })
        .into_iter()
        .collect::<Result<Vec<_>, BandError>>()?;
        let omegas = axis(p.map_omega);
        let metric = |beanie: BeanieParams, amplitude: f64, w: f64| {
            let s = Sweep {
                beanie,
                platform_mass: 1.0,
                amplitude,
                t_end: p.map_t_end,
                initial: (0.0, 0.0),
                ode: OdeOptions::with_tolerances(1e-8, 1e-10),
                velocity_law: false,
            };
            mean_forward_momentum(&s, w).ok().map(|r| r.mean_j_lt)
        };
        let cells_a: Vec<(f64, f64)> = axis(p.map_amplitude)
            .iter()
            .flat_map(|&a| omegas.iter().map(move |&w| (a, w)))
            .collect();
        let map_amplitude = par_map(&cells_a, |&(a, w)| metric(p.beanie, a, w));
        let cells_c: Vec<(f64, f64)> = axis(p.map_inertia)
            .iter()
            .flat_map(|&c| omegas.iter().map(move |&w| (c, w)))
            .collect();
        let map_inertia = par_map(&cells_c, |&(c, w)| {
            let b = BeanieParams { c, ..p.beanie };
            metric(b, 1.0, w)
        });
        let (growth_omegas, t_end) = &p.growth;
        let growth = par_map(growth_omegas, |&w| -> Result<GrowthRun, BandError> {
            let law = th.asymptotic(w)?;
            let run = th.long_run(w, 1.0, *t_end, &p.ode)?;
            Ok(GrowthRun {
                omega: w,
                predicted: law.coefficient,
                exponent: run.exponent,
                exponent_se: run.exponent_se,
                rate: run.rate,
                points: run.points,
            })
        })
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
        let ((lo, hi), n, t_rev) = p.reversals;
        let rev_omegas = axis((lo, hi, n));
        let reversals = par_map(&rev_omegas, |&w| {
            th.reversals(w, 1.0, t_rev, 10, &OdeOptions::with_tolerances(1e-8, 1e-10))
                .map(|r| (w, r.momentum_time, r.heading_time))
        })
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
        let (jlo, jhi, jn) = p.floquet_momenta;
        let momenta: Vec<f64> = crate::ode::linspace(jlo.ln(), jhi.ln(), jn)
            .into_iter()
            .map(f64::exp)
            .collect();
        let floquet = par_map(&momenta, |&j| -> Result<FloquetRow, BandError> {
            let radius = |j: f64| -> Result<Vec<f64>, BandError> {
                growth_omegas
                    .iter()
                    .map(|&w| Ok(th.undulation(w, 1.0, j, &tight)?.orbit.spectral_radius))
                    .collect()
            };
            Ok((j, radius(j)?, if j <= 1.0 { Some(radius(-j)?) } else { None }))
        })
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            params: p.clone(),
            omega_nat: band.omega_nat,
            omega_mod: band.omega_mod,
            band: band.band,
            resonances: band.resonances.iter().map(|r| (r.omega, r.order)).collect(),
            scan,
            check,
            map_amplitude,
            map_inertia,
            growth,
            reversals,
            floquet,
        })
    }

    fn parameters(&self) -> &BandParams {
        &self.params
    }

    fn title(&self) -> String {
        "Beyond the paper: the band of the shaken beanie, its growth law, the stability of its undulation and its reversals"
            .into()
    }

    fn claim(&self) -> String {
        "The paper observes that the mean forward momentum grows only for platform frequencies in [ω_nat, ω_mod] and seeks a proof; the small-amplitude theory derives the band from the rate of J_LT on the forced response".into()
    }

    fn notes(&self) -> String {
        let primary = self.resonances.iter().find(|r| r.1 == 1).map_or(f64::NAN, |r| r.0);
        format!(
            "The rate g(ω) of ⟨dJ_LT/dt⟩ = g A² is positive on [{}, {}]; it has a double pole at the resonance ω_r = {} inside the band. Maps: mean J_LT over the final three periods at T = {} (it grows like T^(1/3) in the band). Growth law dJ/dt ≈ c A²/J², so J ∝ t^(1/3).",
            number(self.band[0]),
            number(self.band[1]),
            number(primary),
            number(self.params.map_t_end)
        )
    }

    fn checks(&self) -> Vec<Check> {
        let inside = |w: f64| self.band[0] < w && w < self.band[1];
        let mut checks = vec![Check::claim(
            "band-is-nat-mod",
            "the theory's band (where g > 0, from its sign changes) is [ω_nat, ω_mod]",
            (self.band[0] / self.omega_nat - 1.0).abs() < 1e-8 && (self.band[1] / self.omega_mod - 1.0).abs() < 1e-8,
            &[
                ("band_lo", self.band[0]),
                ("band_hi", self.band[1]),
                ("omega_nat", self.omega_nat),
                ("omega_mod", self.omega_mod),
            ],
        )];
        // the engine against the theory, away from the resonances
        let far = |w: f64| self.resonances.iter().all(|r| (w - r.0).abs() > 0.03 * r.0);
        let compared: Vec<&[f64; 2]> = self
            .check
            .iter()
            .filter(|c| far(c.0))
            .filter_map(|c| c.1.as_ref())
            .collect();
        let agree = compared.iter().filter(|v| (v[0] > 0.0) == (v[1] > 0.0)).count();
        checks.push(Check::finding(
            "early-growth-sign",
            "at small amplitude the early growth of J_LT in the nonlinear engine has the theory's sign at every frequency away from ω_r, ω_r/2, ω_r/3",
            agree == compared.len() && !compared.is_empty(),
            &[("agree", agree as f64), ("compared", compared.len() as f64)],
        ));
        // the map: at every amplitude, the largest mean momentum is in the band
        let omegas = axis(self.params.map_omega);
        let nw = omegas.len();
        let peak_in_band = |map: &[Option<f64>]| {
            map.chunks(nw)
                .filter(|row| {
                    let best = row
                        .iter()
                        .enumerate()
                        .filter_map(|(i, v)| v.map(|v| (i, v)))
                        .max_by(|a, b| a.1.total_cmp(&b.1));
                    best.is_some_and(|(i, _)| inside(omegas[i]))
                })
                .count()
        };
        let rows_a = self.map_amplitude.len() / nw.max(1);
        let in_a = peak_in_band(&self.map_amplitude);
        checks.push(Check::claim(
            "map-peaks-in-band",
            "at every amplitude of the (ω, A) map the largest mean J_LT lies in [ω_nat, ω_mod]",
            in_a == rows_a && rows_a > 0,
            &[("rows", rows_a as f64), ("peak_in_band", in_a as f64)],
        ));
        // the (ω, C) map: the peak lies under ω_mod(C)
        let inertia = axis(self.params.map_inertia);
        let p = self.params.beanie;
        let under = self
            .map_inertia
            .chunks(nw)
            .zip(&inertia)
            .filter(|(row, c)| {
                let wm = (p.k * (p.b + **c) / (p.b * **c)).sqrt();
                let wn = (p.k / p.b).sqrt();
                row.iter()
                    .enumerate()
                    .filter_map(|(i, v)| v.map(|v| (i, v)))
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .is_some_and(|(i, _)| wn < omegas[i] && omegas[i] < wm)
            })
            .count();
        checks.push(Check::claim(
            "inertia-map-peaks-in-band",
            "at every C of the (ω, C) map the largest mean J_LT lies in [ω_nat, ω_mod(C)]",
            under == inertia.len(),
            &[("rows", inertia.len() as f64), ("peak_in_band", under as f64)],
        ));
        let worst = self
            .growth
            .iter()
            .map(|g| (g.exponent - 1.0 / 3.0).abs())
            .fold(0.0, f64::max);
        checks.push(Check::finding(
            "exponent-one-third",
            "the long runs grow like t^γ with |γ − 1/3| < 0.02, the averaged law's exponent",
            worst < 0.02 && !self.growth.is_empty(),
            &[("max_abs_gamma_minus_third", worst), ("t_end", self.params.growth.1)],
        ));
        let rate_err = self
            .growth
            .iter()
            .map(|g| (g.rate / g.predicted - 1.0).abs())
            .fold(0.0, f64::max);
        checks.push(Check::finding(
            "asymptotic-rate",
            "J³/(3t) of the long runs matches the averaged law's c A² within 2 %",
            rate_err < 0.02,
            &[("max_relative_error", rate_err)],
        ));
        let max_pos = self
            .floquet
            .iter()
            .flat_map(|f| f.1.iter().copied())
            .fold(0.0, f64::max);
        let min_neg = self
            .floquet
            .iter()
            .filter_map(|f| f.2.as_ref())
            .flat_map(|r| r.iter().copied())
            .fold(f64::INFINITY, f64::min);
        checks.push(Check::finding(
            "undulation-stable",
            "the undulation's Floquet multipliers lie inside the unit circle at every J_LT > 0 sampled and outside it at −J_LT (|J_LT| ≤ 1)",
            max_pos < 1.0 && min_neg > 1.0,
            &[("max_radius_positive_J", max_pos), ("min_radius_negative_J", min_neg)],
        ));
        let in_band_reversals = self.reversals.iter().filter(|r| inside(r.0) && r.1.is_some()).count();
        let outside: Vec<_> = self
            .reversals
            .iter()
            .filter(|r| !inside(r.0) && (r.0 - self.band[0]).abs() > 0.05 && (r.0 - self.band[1]).abs() > 0.05)
            .collect();
        let reversing = outside.iter().filter(|r| r.1.is_some()).count();
        checks.push(Check::finding(
            "reversals-outside-band",
            "J_LT reverses in every run outside the band (0.05 away from its edges) and in none inside",
            in_band_reversals == 0 && reversing == outside.len(),
            &[
                ("in_band_with_reversals", in_band_reversals as f64),
                ("outside", outside.len() as f64),
                ("outside_reversing", reversing as f64),
            ],
        ));
        checks
    }

    fn tables(&self) -> Vec<Table> {
        let omegas = axis(self.params.map_omega);
        let map_table = |name: &str, second: &str, ys: Vec<f64>, map: &[Option<f64>]| {
            let mut rows = Vec::with_capacity(map.len());
            for (j, y) in ys.iter().enumerate() {
                for (i, w) in omegas.iter().enumerate() {
                    rows.push(vec![
                        Some(*w),
                        Some(*y),
                        map.get(j * omegas.len() + i).copied().flatten(),
                    ]);
                }
            }
            Table {
                name: name.into(),
                columns: vec!["omega".into(), second.into(), "mean_J_LT".into()],
                rows,
            }
        };
        let mut growth_rows = Vec::new();
        for g in &self.growth {
            for p in &g.points {
                growth_rows.push(vec![
                    Some(g.omega),
                    Some(p[0]),
                    Some(p[1]),
                    Some((3.0 * g.predicted * p[0]).cbrt()),
                ]);
            }
        }
        let mut floquet_rows = Vec::new();
        for (j, pos, neg) in &self.floquet {
            for (k, w) in self.params.growth.0.iter().enumerate() {
                floquet_rows.push(vec![
                    Some(*w),
                    Some(*j),
                    pos.get(k).copied(),
                    neg.as_ref().and_then(|n| n.get(k).copied()),
                ]);
            }
        }
        vec![
            columns_table(
                "beanieBand-rate",
                &[
                    ("omega", self.scan.iter().map(|s| s[0]).collect()),
                    ("g", self.scan.iter().map(|s| s[1]).collect()),
                    ("rest_rate", self.scan.iter().map(|s| s[2]).collect()),
                ],
            ),
            Table {
                name: "beanieBand-check".into(),
                columns: vec!["omega".into(), "theory".into(), "measured".into()],
                rows: self
                    .check
                    .iter()
                    .map(|(w, v)| vec![Some(*w), v.map(|v| v[0]), v.map(|v| v[1])])
                    .collect(),
            },
            map_table(
                "beanieBand-amplitude",
                "A",
                axis(self.params.map_amplitude),
                &self.map_amplitude,
            ),
            map_table(
                "beanieBand-inertia",
                "C",
                axis(self.params.map_inertia),
                &self.map_inertia,
            ),
            Table {
                name: "beanieBand-growth".into(),
                columns: vec!["omega".into(), "t".into(), "J_LT".into(), "predicted".into()],
                rows: growth_rows,
            },
            Table {
                name: "beanieBand-reversals".into(),
                columns: vec!["omega".into(), "momentum_time".into(), "heading_time".into()],
                rows: self.reversals.iter().map(|r| vec![Some(r.0), r.1, r.2]).collect(),
            },
            Table {
                name: "beanieBand-floquet".into(),
                columns: vec![
                    "omega".into(),
                    "J_LT".into(),
                    "radius".into(),
                    "radius_at_minus_J".into(),
                ],
                rows: floquet_rows,
            },
        ]
    }
}
