//! `locomech platform …`: the three-link robot on a movable platform.

use crate::common::{self, Format, Numbers, Ui, exactly, print_csv, print_json};
use crate::output::{Spill, fmt, num};
use crate::robot::platform_from_file;
use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use locomech::analysis::drive::{DriveOptions, DriveSample, PlatformInputs, drive_each};
use locomech::analysis::drive::{MAX_SAMPLES, MAX_T_END};
use locomech::analysis::harmonic::harmonic_balance;
use locomech::connection::rotated::Rotated;
use locomech::connection::{LocalConnection, joint_pairs};
use locomech::gait::{EllipseGait, FourierGait, Gait, push_each};
use locomech::model::AnyPlatform;
use locomech::ode::OdeOptions;
use locomech::system::platform::INVERTIBILITY_TOLERANCE;
use locomech::system::platform::OnPlatform;
use locomech::system::wheeled_chain::WheeledChain;
use locomech::with_platform;
use nalgebra::SMatrix;
use serde_json::json;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

mod design;

/// Arguments of `locomech platform`.
#[derive(Args)]
pub struct PlatformArgs {
    #[command(subcommand)]
    command: PlatformCommand,
}

/// The robot and platform: a robot file, or the paper's robot with its parameters.
#[derive(Args, Debug, Clone)]
pub struct SystemArgs {
    /// A robot file (TOML, kind = "on-platform"; see docs/robot-files.md) instead of the paper's
    /// three-link robot on its platform.
    #[arg(long, value_name = "FILE.toml")]
    robot: Option<PathBuf>,
    /// Parameters R (link length, or R1,R2,R3), Ml (link mass), Mp (platform mass), J (link
    /// inertia); defaults R = 1, Ml = 1, Mp = 1, J = 0.1.
    #[arg(
        long = "param",
        value_name = "NAME=VALUE",
        allow_hyphen_values = true,
        conflicts_with = "robot"
    )]
    params: Vec<String>,
}

impl SystemArgs {
    /// The robot on its platform.
    fn system(&self) -> Result<AnyPlatform> {
        if let Some(path) = &self.robot {
            return platform_from_file(path);
        }
        Ok(AnyPlatform::J2(self.paper_system()?))
    }

    /// The paper's robot on its platform, for the commands that need two joints.
    fn two_joints(&self, command: &str, why: &str) -> Result<OnPlatform<WheeledChain, 3>> {
        match self.system()? {
            AnyPlatform::J2(sys) => Ok(sys),
            other => bail!(
                "platform {command} needs a two-joint robot ({why}); {} has {} joints",
                self.robot
                    .as_deref()
                    .map_or("the robot".into(), |p| p.display().to_string()),
                other.joints()
            ),
        }
    }

    fn paper_system(&self) -> Result<OnPlatform<WheeledChain, 3>> {
        system(&common::params(&self.params, &PARAM_NAMES)?)
    }
}

/// The names of the robot and platform parameters.
pub const PARAM_NAMES: [&str; 7] = ["R", "R1", "R2", "R3", "Ml", "Mp", "J"];

/// The robot on its platform from named parameters ([`PARAM_NAMES`], others ignored;
/// defaults R = 1, Ml = 1, Mp = 1, J = 0.1).
pub fn system(p: &std::collections::BTreeMap<String, f64>) -> Result<OnPlatform<WheeledChain, 3>> {
    let chain = crate::snake::chain(p, crate::snake::Frame::Link1)?;
    let get = |k: &str, d: f64| p.get(k).copied().unwrap_or(d);
    Ok(OnPlatform::wheeled_chain(
        chain,
        get("Ml", 1.0),
        get("J", 0.1),
        get("Mp", 1.0),
    )?)
}

#[derive(Subcommand)]
enum PlatformCommand {
    /// The mechanical connection A_ext ((u̇_p, v̇_p) = −A_ext ḃ), its exterior derivative and determinant.
    Connection {
        /// The shape: one joint angle per joint (α1,α2 for the paper's robot).
        #[arg(long, value_name = "A1,A2,…", allow_hyphen_values = true, value_parser = common::list)]
        shape: Numbers,
        /// A fixed robot heading θ (radians): report Rot(θ) A_ext and its exterior derivative.
        #[arg(long, value_name = "THETA", allow_hyphen_values = true, value_parser = common::finite)]
        heading: Option<f64>,
        #[command(flatten)]
        system: SystemArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// The body-frame platform velocities a gait requires (α1 = c1 + B1 cos t, α_k = c_k + B_k cos(t − φ_k)).
    Inputs {
        /// Amplitudes B1,B2,… (one per joint).
        #[arg(long, value_name = "B1,B2,…", allow_hyphen_values = true, value_parser = common::list)]
        amplitude: Numbers,
        /// Phase lags φ2,… of joints 2, … behind joint 1.
        #[arg(long, value_name = "PHI,…", allow_hyphen_values = true, value_parser = common::list)]
        phase: Numbers,
        /// Centre c1,c2,… [default: 0 for every joint].
        #[arg(long, value_name = "C1,C2,…", allow_hyphen_values = true, value_parser = common::list)]
        center: Option<Numbers>,
        /// Samples over one period.
        #[arg(long, value_name = "N", default_value = "100", allow_hyphen_values = true, value_parser = common::count)]
        samples: usize,
        #[command(flatten)]
        system: SystemArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Drive a passive robot with u̇_p = E sin ωt, v̇_p = E sin(ωt − φ(t)), φ(t) = PHI + R t.
    Drive {
        /// Initial shape α1,α2 (at rest).
        #[arg(long = "shape0", value_name = "A1,A2", allow_hyphen_values = true, value_parser = common::list)]
        shape0: Numbers,
        /// Input amplitude E.
        #[arg(long, value_name = "E", allow_hyphen_values = true, value_parser = common::finite)]
        amplitude: f64,
        /// Input angular frequency ω.
        #[arg(long, value_name = "W", allow_hyphen_values = true, value_parser = common::finite)]
        frequency: f64,
        /// Initial relative phase φ0.
        #[arg(long, value_name = "PHI", allow_hyphen_values = true, value_parser = common::finite)]
        phase: f64,
        /// Phase drift rate (radians per unit time).
        #[arg(
            long = "phase-rate",
            value_name = "R",
            allow_hyphen_values = true,
            default_value = "0",
            value_parser = common::finite
        )]
        phase_rate: f64,
        /// Final time.
        #[arg(long = "t-end", value_name = "T", allow_hyphen_values = true, value_parser = common::finite)]
        t_end: f64,
        /// Sampling interval of the output series.
        #[arg(long, value_name = "DT", default_value = "0.05", allow_hyphen_values = true, value_parser = common::finite)]
        dt: f64,
        #[command(flatten)]
        system: SystemArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Platform inputs designed for a passive robot: the input a wanted gait requires
    /// (--gait), the least-effort input around a loop of given signed area (--area) or net
    /// displacement (--displacement x=V), clear of the singular sets of A_int and A_ext; or the
    /// beanie's most efficient platform amplitude and frequency (--beanie).
    Design(Box<design::DesignArgs>),
    /// Harmonic balance of the heading along a gait: θ ≈ Θ cos(ωt − ψ) + C ≈ a1 α1 + a2 α2 + C.
    HarmonicBalance {
        /// Amplitudes B1,B2.
        #[arg(long, value_name = "B1,B2", allow_hyphen_values = true, value_parser = common::list)]
        amplitude: Numbers,
        /// Phase lag φ.
        #[arg(long, value_name = "PHI", allow_hyphen_values = true, value_parser = common::finite)]
        phase: f64,
        /// Centre c1,c2.
        #[arg(long, value_name = "C1,C2", allow_hyphen_values = true, default_value = "0,0", value_parser = common::list)]
        center: Numbers,
        #[command(flatten)]
        system: SystemArgs,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// `det` of a 2×2 matrix without overflow in the products when the determinant itself is
/// representable (entries near 10¹⁵⁵ and beyond).
fn det2(m: &SMatrix<f64, 2, 2>) -> f64 {
    let s = m.amax();
    if s == 0.0 || !s.is_finite() {
        return m.determinant();
    }
    let u = m / s;
    (u.determinant() * s) * s
}

fn rows(m: &SMatrix<f64, 2, 2>) -> [[f64; 2]; 2] {
    [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]]
}

/// Checks a drive's frequency, final time and sampling interval (`flag` prefixes their names
/// in messages: `--` on the command line).
pub fn check_drive(inputs: &PlatformInputs, t_end: f64, dt: f64, flag: &str) -> Result<()> {
    let frequency = inputs.omega;
    if frequency <= 0.0 {
        bail!("invalid {flag}frequency '{frequency:?}': must be positive");
    }
    if !(t_end > 0.0 && t_end <= MAX_T_END) {
        bail!("invalid {flag}t-end '{t_end:?}': must lie in (0, {MAX_T_END:e}]");
    }
    if dt <= 0.0 || t_end / dt > MAX_SAMPLES {
        bail!("invalid {flag}dt '{dt:?}': must be positive and give at most {MAX_SAMPLES:e} samples");
    }
    Ok(())
}

/// The exit status of a drive that stopped at a singular shape before its final time (its
/// output holds everything up to the stop).
pub const STOPPED_EARLY: u8 = 3;

/// Runs `locomech platform …`.
pub fn run(args: PlatformArgs, ui: &Ui) -> Result<ExitCode> {
    match args.command {
        PlatformCommand::Connection {
            shape,
            heading,
            system,
            format,
        } => with_platform!(system.system()?, sys => connection(&sys, sys.total_mass(), &shape, heading, format, ui)),
        PlatformCommand::Inputs {
            amplitude,
            phase,
            center,
            samples,
            system,
            format,
        } => {
            if !(2..=1_000_000).contains(&samples) {
                bail!("invalid --samples '{samples}': expected a whole number from 2 to 1000000");
            }
            let center = center.as_deref();
            match system.system()? {
                AnyPlatform::J2(sys) => {
                    let [phase] = exactly::<1>(&phase, "--phase PHI")?;
                    let gait = unit_gait(center.unwrap_or(&[0.0, 0.0]), &amplitude, phase)?;
                    inputs(&sys, &gait, samples, format)
                }
                other => with_platform!(other, sys => {
                    let gait = harmonic_gait(center, &amplitude, &phase)?;
                    inputs(&sys, &gait, samples, format)
                }),
            }
        }
        PlatformCommand::Drive {
            shape0,
            amplitude,
            frequency,
            phase,
            phase_rate,
            t_end,
            dt,
            system,
            format,
        } => {
            let sys = system.two_joints(
                "drive",
                "its two platform velocities must determine both joint velocities",
            )?;
            let b0 = exactly::<2>(&shape0, "--shape0 A1,A2")?;
            let inputs = PlatformInputs {
                amplitude,
                omega: frequency,
                phase,
                phase_rate,
            };
            check_drive(&inputs, t_end, dt, "--")?;
            let mut spill = Spill::new()?;
            let mut first = true;
            let mut failed: Option<std::io::Error> = None;
            let mut emit = |w: &mut Spill, s: &DriveSample| -> std::io::Result<()> {
                match format {
                    Format::Json => {
                        w.write_all(if first { b"{\"series\": [\n" } else { b",\n" })?;
                        serde_json::to_writer(&mut *w, s)?;
                    }
                    Format::Csv => {
                        if first {
                            writeln!(w, "t,alpha1,alpha2,x,y,theta,u_p_dot,v_p_dot")?;
                        }
                        let v = [
                            s.t, s.shape[0], s.shape[1], s.pose[0], s.pose[1], s.pose[2], s.input[0], s.input[1],
                        ];
                        let cells: Vec<String> = v.iter().map(|x| num(*x)).collect();
                        writeln!(w, "{}", cells.join(","))?;
                    }
                    Format::Table => {}
                }
                first = false;
                Ok(())
            };
            let end = drive_each(
                &sys,
                inputs,
                b0,
                t_end,
                &DriveOptions {
                    sample_dt: dt,
                    ..DriveOptions::default()
                },
                &mut |s| {
                    if failed.is_none()
                        && let Err(e) = emit(&mut spill, s)
                    {
                        failed = Some(e);
                    }
                },
            )?;
            if let Some(e) = failed {
                return Err(e.into());
            }
            match format {
                Format::Json => {
                    writeln!(spill, "\n],")?;
                    let stopped = end.stopped.as_ref().map(
                        |s| json!({"t": s.t, "shape": s.shape, "reason": s.reason.to_string(), "cause": s.reason}),
                    );
                    let tail = json!({
                        "final": {"t": end.last.t, "shape": end.last.shape, "pose": end.last.pose},
                        "stopped": stopped,
                    });
                    // the object's remaining keys, after "series"
                    let text = serde_json::to_string_pretty(&tail)?;
                    writeln!(spill, "{}", text.trim_start_matches('{').trim_start())?;
                }
                Format::Csv => {}
                Format::Table => {
                    let l = &end.last;
                    writeln!(
                        spill,
                        "final t = {}: shape ({}, {}), pose (x, y, θ) = ({}, {}, {})",
                        fmt(l.t),
                        fmt(l.shape[0]),
                        fmt(l.shape[1]),
                        fmt(l.pose[0]),
                        fmt(l.pose[1]),
                        fmt(l.pose[2])
                    )?;
                    match &end.stopped {
                        Some(s) => writeln!(spill, "stopped at t = {}: {}", fmt(s.t), s.reason)?,
                        None => writeln!(spill, "reached the final time")?,
                    }
                }
            }
            spill.finish()?;
            if let Some(s) = &end.stopped {
                ui.info(format!(
                    "note: the drive stopped at t = {} before t-end {t_end:?} (exit status {STOPPED_EARLY}): {}",
                    fmt(s.t),
                    s.reason
                ));
                return Ok(ExitCode::from(STOPPED_EARLY));
            }
            Ok(ExitCode::SUCCESS)
        }
        PlatformCommand::Design(args) => design::run(*args, ui),
        PlatformCommand::HarmonicBalance {
            amplitude,
            phase,
            center,
            system,
            format,
        } => {
            let sys = system.two_joints(
                "harmonic-balance",
                "the fit is θ ≈ a1 α1 + a2 α2 + C over the paper's ellipse gaits",
            )?;
            let gait = unit_gait(&center, &amplitude, phase)?;
            let hb = harmonic_balance(sys.robot(), &gait, &OdeOptions::with_tolerances(1e-11, 1e-13))?;
            match format {
                Format::Json => print_json(&hb)?,
                Format::Csv => print_csv(
                    &["Theta", "psi", "C", "a1", "a2", "residual_rms", "net_rotation"],
                    &[[
                        hb.theta_amplitude,
                        hb.psi,
                        hb.c,
                        hb.a1,
                        hb.a2,
                        hb.residual_rms,
                        hb.net_rotation,
                    ]
                    .iter()
                    .map(|v| num(*v))
                    .collect()],
                )?,
                Format::Table => {
                    outln!(
                        "θ(t) ≈ Θ cos(t − ψ) + C with Θ = {}, ψ = {}, C = {}",
                        fmt(hb.theta_amplitude),
                        fmt(hb.psi),
                        fmt(hb.c)
                    );
                    outln!("θ ≈ a1 α1 + a2 α2 + C with a1 = {}, a2 = {}", fmt(hb.a1), fmt(hb.a2));
                    outln!(
                        "residual (rms) {}, net rotation {}",
                        fmt(hb.residual_rms),
                        fmt(hb.net_rotation)
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The gait `α1 = c1 + B1 cos t`, `α2 = c2 + B2 cos(t − φ)` of `--center`, `--amplitude`, `--phase`.
fn unit_gait(center: &[f64], amplitude: &[f64], phase: f64) -> Result<EllipseGait> {
    Ok(EllipseGait::new(
        exactly::<2>(center, "--center C1,C2")?,
        exactly::<2>(amplitude, "--amplitude B1,B2")?,
        phase,
        1.0,
    )?)
}

/// The gait `α1 = c1 + B1 cos t`, `α_k = c_k + B_k cos(t − φ_k)` over any number of joints.
fn harmonic_gait<const NB: usize>(center: Option<&[f64]>, amplitude: &[f64], phase: &[f64]) -> Result<FourierGait<NB>> {
    let amplitude = crate::snake::values::<NB>(amplitude, "--amplitude", "B")?;
    let center = match center {
        Some(c) => crate::snake::values::<NB>(c, "--center", "C")?,
        None => [0.0; NB],
    };
    let phases = crate::snake::lags::<NB>(phase)?;
    Ok(FourierGait::harmonic(center, amplitude, phases, 1.0)?)
}

/// `platform connection` at one shape, for any number of joints.
fn connection<C: LocalConnection<2, NB>, const NB: usize>(
    sys: &C,
    total_mass: f64,
    shape: &[f64],
    heading: Option<f64>,
    format: Format,
    ui: &Ui,
) -> Result<ExitCode> {
    let b = crate::snake::values::<NB>(shape, "--shape", "A")?;
    let pairs: Vec<(usize, usize)> = joint_pairs::<NB>().collect();
    let eval = |c: &dyn Fn([f64; NB], usize, usize) -> Result<[f64; 2]>| -> Result<Vec<[f64; 2]>> {
        pairs.iter().map(|&(i, j)| c(b, i, j)).collect()
    };
    let (a, da) = match heading {
        Some(theta) => {
            let r = Rotated { inner: sys, theta };
            (
                r.connection_at(b)?,
                eval(&|b, i, j| Ok(r.exterior_derivative_pair(b, i, j)?.into()))?,
            )
        }
        None => (
            sys.connection_at(b)?,
            eval(&|b, i, j| Ok(sys.exterior_derivative_pair(b, i, j)?.into()))?,
        ),
    };
    let (r0, r1) = if heading.is_some() {
        ("x_p", "y_p")
    } else {
        ("u_p", "v_p")
    };
    if NB != 2 {
        let rows: Vec<Vec<f64>> = (0..2).map(|r| a.row(r).iter().copied().collect()).collect();
        match format {
            Format::Json => print_json(&json!({
                "shape": b.to_vec(),
                "heading": heading,
                "A_ext": rows,
                "pairs": pairs.iter().map(|(i, j)| [i + 1, j + 1]).collect::<Vec<_>>(),
                "dA_ext": da,
                "total_mass": total_mass,
            }))?,
            Format::Csv => {
                let mut header: Vec<String> = (1..=NB).map(|k| format!("alpha{k}")).collect();
                for c in ["u", "v"] {
                    header.extend((1..=NB).map(|k| format!("A_{c}{k}")));
                }
                for (i, j) in &pairs {
                    header.extend(["u", "v"].map(|c| format!("dA_{c}_{}{}", i + 1, j + 1)));
                }
                let mut row: Vec<f64> = b.to_vec();
                row.extend(rows.iter().flatten());
                row.extend(da.iter().flatten());
                let header: Vec<&str> = header.iter().map(String::as_str).collect();
                print_csv(&header, &[row.iter().map(|v| num(*v)).collect()])?
            }
            Format::Table => {
                let shape: Vec<String> = b.iter().map(|v| num(*v)).collect();
                let names: Vec<String> = (1..=NB).map(|k| format!("α{k}")).collect();
                outln!(
                    "shape ({}) = ({}), M = {}",
                    names.join(", "),
                    shape.join(", "),
                    num(total_mass)
                );
                let columns: String = names.iter().map(|n| format!("{:>15}", format!("column {n}"))).collect();
                outln!("A_ext:{columns}");
                for (name, row) in [r0, r1].iter().zip(&rows) {
                    let cells: String = row.iter().map(|v| format!("{:>15}", fmt(*v))).collect();
                    outln!("  {name}{cells}");
                }
                for ((i, j), d) in pairs.iter().zip(&da) {
                    outln!("dA_ext_{}{}   {r0} {}   {r1} {}", i + 1, j + 1, fmt(d[0]), fmt(d[1]));
                }
            }
        }
        return Ok(ExitCode::SUCCESS);
    }
    let a = SMatrix::<f64, 2, 2>::from_fn(|r, c| a[(r, c)]);
    let da = da.first().copied().unwrap_or_default();
    let b = [b[0], b[1]];
    let (value, det, normalised) = connection_json2(&a, da, b, heading, total_mass)?;
    if normalised < INVERTIBILITY_TOLERANCE {
        ui.info(format!(
            "warning: A_ext is not invertible at this shape (normalised |det| = {normalised:.1e}; it vanishes on α1 = −α2 for equal links)"
        ));
    }
    match format {
        Format::Json => print_json(&value)?,
        Format::Csv => print_csv(
            &[
                "alpha1", "alpha2", "A_u1", "A_u2", "A_v1", "A_v2", "dA_u", "dA_v", "det",
            ],
            &[[
                b[0],
                b[1],
                a[(0, 0)],
                a[(0, 1)],
                a[(1, 0)],
                a[(1, 1)],
                da[0],
                da[1],
                det,
            ]
            .iter()
            .map(|v| num(*v))
            .collect()],
        )?,
        Format::Table => {
            let (r0, r1) = if heading.is_some() {
                ("x_p", "y_p")
            } else {
                ("u_p", "v_p")
            };
            outln!(
                "shape (α1, α2) = ({}, {}), M = {}",
                num(b[0]),
                num(b[1]),
                num(total_mass)
            );
            outln!("A_ext:        column α1      column α2");
            outln!("  {r0}  {:>14} {:>14}", fmt(a[(0, 0)]), fmt(a[(0, 1)]));
            outln!("  {r1}  {:>14} {:>14}", fmt(a[(1, 0)]), fmt(a[(1, 1)]));
            outln!("dA_ext   {r0} {}   {r1} {}", fmt(da[0]), fmt(da[1]));
            outln!("det A_ext = {}", fmt(det));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The JSON document of `platform connection --format json` for two joints (also the
/// explorer's answer), with `det A_ext` and its normalised magnitude.
pub(crate) fn connection_json2(
    a: &SMatrix<f64, 2, 2>,
    da: [f64; 2],
    b: [f64; 2],
    heading: Option<f64>,
    total_mass: f64,
) -> Result<(serde_json::Value, f64, f64)> {
    let det = det2(a);
    if !det.is_finite() {
        bail!("det A_ext = {det} overflows double precision at these parameters");
    }
    let norms = a.row(0).norm() * a.row(1).norm();
    let normalised = if norms > 0.0 { det.abs() / norms } else { 0.0 };
    let value = json!({
        "shape": b,
        "heading": heading,
        "A_ext": rows(a),
        "dA_ext": [da[0], da[1]],
        "det": det,
        "det_normalised": normalised,
        "total_mass": total_mass,
    });
    Ok((value, det, normalised))
}

/// `platform inputs`: the platform velocities along one period of a gait, streamed.
fn inputs<C: LocalConnection<2, NB>, G: Gait<NB>, const NB: usize>(
    sys: &C,
    gait: &G,
    n: usize,
    format: Format,
) -> Result<ExitCode> {
    // streamed through a spill file: any number of samples in bounded memory, and
    // nothing on stdout if the computation fails
    let mut spill = Spill::new()?;
    let opts = OdeOptions::with_tolerances(1e-11, 1e-13);
    let mut first = true;
    let mut failed: Option<std::io::Error> = None;
    let mut emit = |w: &mut Spill, t: f64, b: [f64; NB], v: [f64; 2]| -> std::io::Result<()> {
        match format {
            Format::Json => {
                w.write_all(if first { b"{\"series\": [\n" } else { b",\n" })?;
                serde_json::to_writer(&mut *w, &json!({"t": t, "shape": &b[..], "velocity": v}))?;
            }
            Format::Csv => {
                if first {
                    let alphas: Vec<String> = (1..=NB).map(|k| format!("alpha{k}")).collect();
                    writeln!(w, "t,{},u_p_dot,v_p_dot", alphas.join(","))?;
                }
                let cells: Vec<String> = std::iter::once(t).chain(b).chain(v).map(num).collect();
                writeln!(w, "{}", cells.join(","))?;
            }
            Format::Table => {
                if first {
                    let names: Vec<String> = std::iter::once("t".to_string())
                        .chain((1..=NB).map(|k| format!("α{k}")))
                        .chain(["u̇_p".to_string(), "v̇_p".to_string()])
                        .map(|n| format!("{n:>14}"))
                        .collect();
                    writeln!(w, "{}", names.join(" "))?;
                }
                let cells: Vec<String> = std::iter::once(t)
                    .chain(b)
                    .chain(v)
                    .map(|x| format!("{:>14}", fmt(x)))
                    .collect();
                writeln!(w, "{}", cells.join(" "))?;
            }
        }
        first = false;
        Ok(())
    };
    let mean = push_each(sys, gait, n, &opts, &mut |t, b, v| {
        if failed.is_none()
            && let Err(e) = emit(&mut spill, t, b, v)
        {
            failed = Some(e);
        }
    })?;
    if let Some(e) = failed {
        return Err(e.into());
    }
    if mean.iter().any(|v| !v.is_finite()) {
        bail!("the mean platform velocity overflows double precision");
    }
    match format {
        Format::Json => {
            write!(spill, "\n], \"mean_velocity\": ")?;
            serde_json::to_writer(&mut spill, &mean)?;
            writeln!(spill, "}}")?;
        }
        Format::Table => {
            writeln!(
                spill,
                "mean (u̇_p, v̇_p) over one period: ({}, {})",
                fmt(mean[0]),
                fmt(mean[1])
            )?;
        }
        Format::Csv => {}
    }
    spill.finish()?;
    Ok(ExitCode::SUCCESS)
}
