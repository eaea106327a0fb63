//! `beanie simulate|sweep --robot FILE` for mechanical systems other than the paper's beanie:
//! the general Lagrange–d'Alembert engine, coordinates named after the file's bodies.

use super::{SweepSettings, run_sweep};
use crate::common::{self, Format, Ui, print_csv, print_json};
use crate::output::{fmt, num};
use crate::robot::{General, MACHINE_COORDINATES, with_machine};
use anyhow::{Context, Result, bail};
use locomech::analysis::frequency::{MechanicalSweep, mechanical_forward_momentum};
use locomech::ode::OdeOptions;
use locomech::system::beanie::{DriveLaw, Request};
use locomech::system::mechanical::{Mechanical, simulate as simulate_mechanical};
use nalgebra::SVector;
use serde_json::json;
use std::process::ExitCode;

/// The state size of the engine.
const S: usize = 2 * MACHINE_COORDINATES;

/// A simulation request from the command line.
pub struct Run<'a> {
    /// The platform law, amplitude and frequency (`None`: free platform or fixed ground).
    pub drive: Option<(DriveLaw, f64, f64)>,
    /// `--initial NAME=VALUE` entries.
    pub initial: &'a [String],
    /// Final time.
    pub t_end: f64,
    /// Output times.
    pub times: Vec<f64>,
    /// Relative tolerance.
    pub rtol: f64,
    /// Output format.
    pub format: Format,
}

/// The initial configuration and velocities from `--initial` entries named after the
/// coordinates (`body.x`, `body.theta`, `rotor.phi`, `xp`, … and `body.xd`, … for velocities).
fn initial_state<const K: usize>(
    m: &Mechanical<MACHINE_COORDINATES, K>,
    raw: &[String],
) -> Result<(SVector<f64, MACHINE_COORDINATES>, SVector<f64, MACHINE_COORDINATES>)> {
    let names = m.coordinate_names();
    let mut known: Vec<String> = names.clone();
    known.extend(names.iter().map(|n| format!("{n}d")));
    let refs: Vec<&str> = known.iter().map(String::as_str).collect();
    let p =
        common::params(raw, &refs).map_err(|e| anyhow::anyhow!("{}", e.to_string().replace("--param", "--initial")))?;
    let mut q = SVector::zeros();
    let mut qd = SVector::zeros();
    for (name, &i) in names.iter().zip(&m.coordinate_indices()) {
        q[i] = p.get(name).copied().unwrap_or(0.0);
        qd[i] = p.get(&format!("{name}d")).copied().unwrap_or(0.0);
    }
    Ok((q, qd))
}

/// `beanie simulate --robot FILE` for a general mechanical system.
pub fn simulate(g: &General, run: &Run<'_>, ui: &Ui) -> Result<ExitCode> {
    with_machine!(&g.machine, m, K, DF, DD => simulate_one::<K, DF, DD>(m, g, run, ui))
}

fn simulate_one<const K: usize, const DF: usize, const DD: usize>(
    m: &Mechanical<MACHINE_COORDINATES, K>,
    g: &General,
    run: &Run<'_>,
    ui: &Ui,
) -> Result<ExitCode> {
    let (q0, qd0) = initial_state(m, run.initial)?;
    let drive = match run.drive {
        Some((law, amplitude, omega)) => {
            if m.platform_mass().is_none() {
                bail!(
                    "{}: the system stands on fixed ground (no [platform]), so --platform can only be passive",
                    g.file()
                );
            }
            Some(m.drive(law, amplitude, omega, g.spec.leader())?)
        }
        None => None,
    };
    let req = Request {
        q0,
        q_dot0: qd0,
        t_end: run.t_end,
        times: run.times.clone(),
        ode: OdeOptions::with_tolerances(run.rtol, run.rtol * 1e-2),
    };
    if drive.is_none()
        && q0.iter().chain(qd0.iter()).all(|v| *v == 0.0)
        && m.joints().iter().all(|j| j.rest_angle == 0.0)
    {
        ui.info("note: the system starts at rest with its springs at their rest angles and nothing drives it, so nothing moves; give --initial (see the coordinate names in --format json) or a driven --platform");
    }
    let bar = ui.time_progress(run.t_end, "the simulation");
    let sim = simulate_mechanical::<MACHINE_COORDINATES, K, DF, DD, S>(m, drive.as_ref(), &req, &mut |t| bar.at(t));
    bar.finish();
    let sim = sim.with_context(|| g.file())?;
    let names = m.coordinate_names();
    let idx = m.coordinate_indices();
    let n = MACHINE_COORDINATES;
    let state = |s: &[f64]| -> Vec<f64> { idx.iter().map(|&i| s[i]).chain(idx.iter().map(|&i| s[n + i])).collect() };
    let edges: Vec<(usize, String)> = m
        .momentum_edges()
        .iter()
        .map(|&k| (k + 1, m.bodies()[m.knife_edges()[k].body].name.clone()))
        .collect();
    match run.format {
        Format::Json => {
            let samples: Vec<_> = sim
                .samples
                .iter()
                .map(|s| json!({"t": s.t, "state": state(&s.state), "momenta": s.momenta, "energy": s.energy}))
                .collect();
            let mut velocity_names: Vec<String> = names.iter().map(|c| format!("{c}d")).collect();
            let mut all = names.clone();
            all.append(&mut velocity_names);
            print_json(&json!({
                "system": g.spec.name,
                "file": g.file(),
                "coordinates": all,
                "momenta_of": edges.iter().map(|(k, b)| json!({"knife_edge": k, "body": b})).collect::<Vec<_>>(),
                "samples": samples,
                "platform": drive.map(|d| json!({"law": d.law(), "leader": g.spec.bodies[g.spec.leader()].name})),
                "rhs_evals": sim.stats.rhs_evals,
            }))?
        }
        Format::Csv => {
            let mut header: Vec<String> = vec!["t".into()];
            header.extend(names.iter().cloned());
            header.extend(names.iter().map(|c| format!("{c}d")));
            for (k, _) in &edges {
                header.extend(["J_LT", "J_RW", "J_X", "J_Y"].map(|j| format!("{j}_{k}")));
            }
            header.push("energy".into());
            let rows: Vec<Vec<String>> = sim
                .samples
                .iter()
                .map(|s| {
                    std::iter::once(s.t)
                        .chain(state(&s.state))
                        .chain(s.momenta.iter().flat_map(|j| [j.j_lt, j.j_rw, j.j_x, j.j_y]))
                        .chain([s.energy])
                        .map(num)
                        .collect()
                })
                .collect();
            let header: Vec<&str> = header.iter().map(String::as_str).collect();
            print_csv(&header, &rows)?;
        }
        Format::Table => {
            let shown = names.len().min(4);
            let mut head: Vec<String> = vec![format!("{:>10}", "t")];
            head.extend(names[..shown].iter().map(|c| format!("{c:>12}")));
            if let Some((k, _)) = edges.first() {
                head.push(format!("{:>12}", format!("J_LT_{k}")));
            }
            head.push(format!("{:>12}", "energy"));
            outln!("{}", head.join(" "));
            for s in &sim.samples {
                let st = state(&s.state);
                let mut row: Vec<String> = vec![format!("{:>10}", fmt(s.t))];
                row.extend(st[..shown].iter().map(|v| format!("{:>12}", fmt(*v))));
                if let Some(j) = s.momenta.first() {
                    row.push(format!("{:>12}", fmt(j.j_lt)));
                }
                row.push(format!("{:>12}", fmt(s.energy)));
                outln!("{}", row.join(" "));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `beanie sweep --robot FILE` for a general mechanical system on a platform: the mean forward
/// momentum of the leader's first knife edge.
pub fn sweep(
    g: &General,
    initial: &[String],
    velocity_law: bool,
    ode: OdeOptions,
    set: &SweepSettings<'_>,
    ui: &Ui,
) -> Result<ExitCode> {
    with_machine!(&g.machine, m, K, DF, DD => sweep_one::<K, DF, DD>(m, g, initial, velocity_law, ode, set, ui))
}

fn sweep_one<const K: usize, const DF: usize, const DD: usize>(
    m: &Mechanical<MACHINE_COORDINATES, K>,
    g: &General,
    initial: &[String],
    velocity_law: bool,
    ode: OdeOptions,
    set: &SweepSettings<'_>,
    ui: &Ui,
) -> Result<ExitCode> {
    if m.platform_mass().is_none() {
        bail!(
            "{}: the system stands on fixed ground (no [platform]); a sweep drives a platform",
            g.file()
        );
    }
    let (q0, qd0) = initial_state(m, initial)?;
    if qd0.iter().any(|v| *v != 0.0) {
        bail!("invalid --initial: a sweep starts at rest relative to the platform; give positions only");
    }
    let leader = g.spec.leader();
    let s = MechanicalSweep {
        system: m,
        leader,
        q0,
        amplitude: set.amplitude,
        t_end: set.t_end,
        ode,
        velocity_law,
    };
    let (lo, hi, n) = set.range;
    let identity = format!(
        "locomech beanie sweep v1 robot={:?} A={} T={} initial={:?} velocity_law={velocity_law} rtol={} frequencies={lo}:{hi}:{n}",
        g.spec,
        set.amplitude,
        set.t_end,
        q0.as_slice(),
        set.rtol
    );
    run_sweep(
        &|w| mechanical_forward_momentum::<MACHINE_COORDINATES, K, DF, DD, S>(&s, w),
        &identity,
        None,
        set,
        ui,
    )
}
