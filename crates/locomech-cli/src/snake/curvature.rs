//! `locomech snake curvature`: the exterior derivative `d(−A)` over a grid of shapes — the whole
//! map for two joints, a 2-D slice (`--slice I,J --fix K=VALUE,…`) for more — streamed as CSV,
//! with a figure.

use super::frame_name;
use crate::common::{Format, exactly, number, print_csv, print_json};
use crate::output::{self, Staging, fmt, num};
use crate::plots;
use anyhow::{Result, bail};
use locomech::connection::grid::{GridField, ShapeGrid, evaluate_rows};
use locomech::connection::{LocalConnection, Slice, joint_pairs};
use locomech::figures::curvature_field;
use locomech::system::kinematic::KinematicChain;
use rayon::prelude::*;
use serde_json::json;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// What `snake curvature` was asked for.
pub struct Settings<'a> {
    /// Points per axis.
    pub n: usize,
    /// `LO,HI` of both axes, if given.
    pub range: Option<&'a [f64]>,
    /// The two joints of the slice (1-based), if given.
    pub slice: &'a [usize],
    /// `K=VALUE` settings of the other joints.
    pub fix: &'a [String],
    /// The output folder, if any.
    pub out: Option<&'a Path>,
    /// Format of the summary (or of the grid, without `--out`).
    pub format: Format,
}

/// The slice's joints (0-based) and the values of the others, from `--slice` and `--fix`.
fn slice_of<const NB: usize>(set: &Settings<'_>) -> Result<([usize; 2], [f64; NB])> {
    let axes = match set.slice {
        [] => [0, 1],
        [i, j] if *i >= 1 && *j >= 1 && i != j && *i <= NB && *j <= NB => [i - 1, j - 1],
        other => bail!(
            "invalid --slice {}: expected two different joints I,J between 1 and {NB}",
            other.iter().map(ToString::to_string).collect::<Vec<_>>().join(",")
        ),
    };
    let mut point = [0.0; NB];
    let mut given = [false; NB];
    for item in set.fix.iter().flat_map(|f| f.split(',')) {
        let item = item.trim();
        let Some((k, v)) = item.split_once('=') else {
            bail!(
                "invalid --fix '{}': expected K=VALUE (K a joint, 1-based)",
                output::excerpt(item)
            );
        };
        let k: usize = match k.trim().parse() {
            Ok(k) if (1..=NB).contains(&k) => k,
            _ => bail!(
                "invalid --fix '{}': the joint must be a number from 1 to {NB}",
                output::excerpt(item)
            ),
        };
        if axes.contains(&(k - 1)) {
            bail!(
                "invalid --fix '{}': joint {k} spans the slice; fix only the other joints",
                output::excerpt(item)
            );
        }
        if std::mem::replace(&mut given[k - 1], true) {
            bail!("invalid --fix: joint {k} is fixed twice");
        }
        point[k - 1] = number(v, &format!("--fix {k}"))?;
    }
    Ok((axes, point))
}

/// Whether the line `α1 = α2` is singular for this map (tested at a few points of it).
fn diagonal_is_singular<C: LocalConnection<3, 2>>(conn: &C) -> bool {
    [-1.2, -0.5, 0.3, 0.9].iter().all(|t| {
        conn.singularity_measure(&nalgebra::SVector::<f64, 2>::new(*t, *t))
            .abs()
            < 1e-12
    })
}

/// `snake curvature` for a chain with `NB` joints.
pub fn curvature<const NB: usize>(
    chain: &KinematicChain<NB>,
    set: &Settings<'_>,
    ui: &crate::common::Ui,
) -> Result<ExitCode> {
    let (axes, point) = slice_of::<NB>(set)?;
    let title = format!("links {:?}, frame {}", chain.lengths(), frame_name(chain.frame()));
    let names = [format!("alpha{}", axes[0] + 1), format!("alpha{}", axes[1] + 1)];
    let labels = [format!("α{}", axes[0] + 1), format!("α{}", axes[1] + 1)];
    let all_pairs = |b: [f64; 2]| -> Option<Vec<[f64; 3]>> {
        let full: [f64; NB] = std::array::from_fn(|k| {
            if k == axes[0] {
                b[0]
            } else if k == axes[1] {
                b[1]
            } else {
                point[k]
            }
        });
        let jac = chain.jacobian(full).ok()?;
        Some(joint_pairs::<NB>().map(|(i, j)| (-jac.pair(i, j)).into()).collect())
    };
    let slice = Slice::new(chain, axes, point)?;
    let fixed: Vec<(usize, f64)> = (0..NB).filter(|k| !axes.contains(k)).map(|k| (k, point[k])).collect();
    let at: Vec<String> = fixed.iter().map(|(k, v)| format!("α{} = {}", k + 1, num(*v))).collect();
    let title = if at.is_empty() {
        title
    } else {
        format!("{title}; {}", at.join(", "))
    };
    let map = Map {
        names,
        labels,
        title,
        fixed,
        all_pairs: (NB > 2).then_some(&all_pairs as AllPairs<'_>),
    };
    draw(&slice, &map, set, ui)
}

/// Every component of `d(−A)` at a point of a slice.
type AllPairs<'a> = &'a (dyn Fn([f64; 2]) -> Option<Vec<[f64; 3]>> + Sync);

/// How a map is labelled.
struct Map<'a> {
    /// CSV column names of the two axes.
    names: [String; 2],
    /// Axis labels of the figure.
    labels: [String; 2],
    /// The figure's subtitle.
    title: String,
    /// The fixed joints (0-based) and their values.
    fixed: Vec<(usize, f64)>,
    /// Every component of `d(−A)` at a point of the map (JSON output, more than two joints).
    all_pairs: Option<AllPairs<'a>>,
}

/// Grid points drawn in the figure per axis at most (a finer grid is drawn from a uniform
/// grid of this size over the same range; its CSV holds every point).
const FIGURE_GRID: usize = 801;

/// The step through the CSV grid's points that gives the figure's grid: every point up to
/// [`FIGURE_GRID`] points a side; for a finer grid, the smallest step `s` dividing `n − 1` that
/// leaves at most [`FIGURE_GRID`] (and at least half as many) points a side, so that the figure
/// reuses values already evaluated. `None`: no such step (a uniform grid of [`FIGURE_GRID`]
/// points is evaluated for the figure).
fn figure_stride(n: usize) -> Option<usize> {
    if n <= FIGURE_GRID {
        return Some(1);
    }
    (2..n)
        .find(|&s| (n - 1).is_multiple_of(s) && (n - 1) / s < FIGURE_GRID)
        .filter(|s| (n - 1) / s + 1 >= FIGURE_GRID / 2)
}

/// Rows of the grid evaluated and written at a time.
const ROW_BLOCK: usize = 64;

/// Running extremes of a grid's components.
struct Extremes {
    min: [f64; 3],
    max: [f64; 3],
    masked: usize,
}

impl Extremes {
    fn new() -> Self {
        Self {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
            masked: 0,
        }
    }
    fn add(&mut self, v: &Option<[f64; 3]>) {
        match v {
            Some(v) => {
                for ((lo, hi), x) in self.min.iter_mut().zip(self.max.iter_mut()).zip(v) {
                    *lo = lo.min(*x);
                    *hi = hi.max(*x);
                }
            }
            None => self.masked += 1,
        }
    }
    /// `[min, max]` of component `k`, `None` when every point is masked.
    fn range(&self, k: usize) -> Option<[f64; 2]> {
        (self.min[k] <= self.max[k]).then_some([self.min[k], self.max[k]])
    }
}

/// Formats a block of grid rows as CSV lines (`alpha_i,alpha_j,neg_dA_x,neg_dA_y,neg_dA_theta`,
/// masked components empty) in parallel, one buffer per row: the caller's buffers, cleared and
/// reused from block to block (no allocation, page faults or regrowth per row). `axis` holds
/// the axis values already formatted.
fn curvature_csv_block(
    axis: &[Vec<u8>],
    rows: std::ops::Range<usize>,
    values: &[Option<[f64; 3]>],
    bufs: &mut Vec<Vec<u8>>,
) {
    let n = axis.len();
    // five numbers of at most 24 characters and their separators per line
    bufs.resize_with(rows.len(), || Vec::with_capacity(n * 128));
    bufs.truncate(rows.len());
    bufs.par_iter_mut()
        .zip(rows.into_par_iter())
        .zip(values.par_chunks(n))
        .for_each(|((b, i2), row)| {
            b.clear();
            for (i1, v) in row.iter().enumerate() {
                b.extend_from_slice(&axis[i1]);
                b.push(b',');
                b.extend_from_slice(&axis[i2]);
                for k in 0..3 {
                    b.push(b',');
                    if let Some(v) = v {
                        output::push_num(b, v[k]);
                    }
                }
                b.push(b'\n');
            }
        });
}

fn draw<C: LocalConnection<3, 2>>(
    conn: &C,
    map: &Map<'_>,
    set: &Settings<'_>,
    ui: &crate::common::Ui,
) -> Result<ExitCode> {
    let (n, out, format) = (set.n, set.out, set.format);
    let [lo, hi] = match set.range {
        Some(r) => exactly::<2>(r, "--range LO,HI")?,
        None => [-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2],
    };
    let grid = ShapeGrid::new(lo, hi, n)?;
    let neg_da = |b: [f64; 2]| conn.exterior_derivative(b).map(|d| [-d[0], -d[1], -d[2]]);
    let mut ext = Extremes::new();
    let phase = ui.spinner(&format!("evaluating d(−A) on the {n}×{n} grid"));
    let header = format!("{},{},neg_dA_x,neg_dA_y,neg_dA_theta\n", map.names[0], map.names[1]);
    // Without --out the grid goes to stdout (through a spill file, so that a failure prints
    // nothing); with --out to curvature.csv in a staged folder.
    let mut staging = out.map(Staging::new).transpose()?;
    // the figure's values, picked from the grid's as they are evaluated (with --out)
    let stride = figure_stride(n);
    let mut coarse = Vec::new();
    let mut spill = match (&staging, format) {
        (None, _) => Some(output::Spill::new()?),
        _ => None,
    };
    {
        let sink: &mut dyn Write = match (&mut staging, &mut spill) {
            (Some(s), _) => s.create("curvature.csv")?,
            (None, Some(sp)) => sp,
            (None, None) => unreachable!("one sink is open"),
        };
        let table = out.is_none() && format == Format::Table;
        let json = out.is_none() && format == Format::Json;
        if json {
            sink.write_all(b"{\"points\":[\n")?;
        } else if table {
            writeln!(
                sink,
                "{:>12} {:>12} {:>14} {:>14} {:>14}",
                map.labels[0], map.labels[1], "d(−A)_x", "d(−A)_y", "d(−A)_θ"
            )?;
        } else {
            sink.write_all(header.as_bytes())?;
        }
        let axis = grid.axis();
        let mut first = true;
        let mut bufs = Vec::new();
        // the axis values formatted once, for every CSV row
        let axis_csv: Vec<Vec<u8>> = axis
            .iter()
            .map(|&a| {
                let mut t = Vec::new();
                output::push_num(&mut t, a);
                t
            })
            .collect();
        for start in (0..n).step_by(ROW_BLOCK) {
            let rows = start..(start + ROW_BLOCK).min(n);
            let values = evaluate_rows(&grid, rows.clone(), neg_da);
            values.iter().for_each(|v| ext.add(v));
            if let (Some(s), true) = (stride, out.is_some()) {
                for (r, row) in rows.clone().zip(values.chunks(n)) {
                    if r % s == 0 {
                        coarse.extend(row.iter().step_by(s));
                    }
                }
            }
            if table || json {
                for (k, v) in values.iter().enumerate() {
                    let (a1, a2) = (axis[k % n], axis[rows.start + k / n]);
                    if table {
                        let c = |k: usize| v.map_or("masked".to_string(), |v| fmt(v[k]));
                        writeln!(
                            sink,
                            "{:>12} {:>12} {:>14} {:>14} {:>14}",
                            fmt(a1),
                            fmt(a2),
                            c(0),
                            c(1),
                            c(2)
                        )?;
                    } else {
                        if !first {
                            sink.write_all(b",\n")?;
                        }
                        first = false;
                        let mut point = json!({"shape": [a1, a2], "neg_dA": v});
                        if let Some(all) = map.all_pairs {
                            point["neg_dA_pairs"] = json!(all([a1, a2]));
                        }
                        serde_json::to_writer(&mut *sink, &point)?;
                    }
                }
            } else {
                curvature_csv_block(&axis_csv, rows, &values, &mut bufs);
                for line in &bufs {
                    sink.write_all(line)?;
                }
            }
        }
        if json {
            let summary = summary_json(&grid, &ext, map, &[]);
            write!(sink, "\n],\"summary\":")?;
            serde_json::to_writer(&mut *sink, &summary)?;
            sink.write_all(b"}\n")?;
        }
    }
    if let Some(sp) = spill {
        phase.finish_and_clear();
        sp.finish()?;
        return Ok(ExitCode::SUCCESS);
    }
    let Some(mut staging) = staging else {
        unreachable!("a staging folder without a spill")
    };
    phase.set_message("drawing the figure");
    let coarse = match stride {
        Some(s) => GridField {
            grid: ShapeGrid::new(lo, hi, (n - 1) / s + 1)?,
            values: coarse,
        },
        None => curvature_field(conn, &ShapeGrid::new(lo, hi, FIGURE_GRID)?),
    };
    let labels = map
        .labels
        .clone()
        .map(|l| format!("{} (rad)", l.replacen('α', "α_", 1)));
    let labels = [labels[0].as_str(), labels[1].as_str()];
    let fig = plots::curvature_map(&coarse, &[], &map.title, labels, diagonal_is_singular(conn));
    // one drawing for both files
    let svg = locomech_plot::render_svg(&fig)?;
    staging.write("curvature.png", &locomech_plot::rasterize(&svg, locomech_plot::DPI)?)?;
    staging.write("curvature.svg", svg.as_bytes())?;
    let dir = staging.dir().to_path_buf();
    staging.commit()?;
    phase.finish_and_clear();
    let files = ["curvature.csv", "curvature.png", "curvature.svg"];
    let summary = summary_json(&grid, &ext, map, &files);
    match format {
        Format::Json => print_json(&summary)?,
        Format::Csv => {
            let r = |k: usize, j: usize| ext.range(k).map(|r| num(r[j])).unwrap_or_default();
            print_csv(
                &[
                    "n",
                    "lo",
                    "hi",
                    "masked",
                    "neg_dA_x_min",
                    "neg_dA_x_max",
                    "neg_dA_theta_min",
                    "neg_dA_theta_max",
                ],
                &[vec![
                    n.to_string(),
                    num(lo),
                    num(hi),
                    ext.masked.to_string(),
                    r(0, 0),
                    r(0, 1),
                    r(2, 0),
                    r(2, 1),
                ]],
            )?
        }
        Format::Table => {
            outln!(
                "grid {n}×{n} over [{}, {}]², {} singular points masked",
                num(lo),
                num(hi),
                ext.masked
            );
            if map.names != ["alpha1", "alpha2"] || !map.fixed.is_empty() {
                let at: Vec<String> = map
                    .fixed
                    .iter()
                    .map(|(k, v)| format!("α{} = {}", k + 1, num(*v)))
                    .collect();
                outln!(
                    "slice ({}, {}) at {}",
                    map.labels[0],
                    map.labels[1],
                    if at.is_empty() {
                        "—".to_string()
                    } else {
                        at.join(", ")
                    }
                );
            }
            for (k, name) in [(0, "x"), (2, "θ")] {
                match ext.range(k) {
                    Some([a, b]) => outln!("d(−A)_{name} in [{}, {}]", fmt(a), fmt(b)),
                    None => outln!("d(−A)_{name}: every point is masked"),
                }
            }
            outln!("wrote {}", dir.join("curvature.{csv,png,svg}").display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn summary_json(grid: &ShapeGrid, ext: &Extremes, map: &Map<'_>, files: &[&str]) -> serde_json::Value {
    let range = |k: usize| ext.range(k).map(|[a, b]| json!({"min": a, "max": b}));
    let mut v = json!({
        "grid": {"n": grid.n(), "lo": grid.lo(), "hi": grid.hi()},
        "masked": ext.masked,
        "neg_dA_x": range(0),
        "neg_dA_theta": range(2),
    });
    if !files.is_empty() {
        v["files"] = json!(files);
    }
    if !map.fixed.is_empty() || map.names != ["alpha1", "alpha2"] {
        v["slice"] = json!({
            "axes": [&map.names[0], &map.names[1]],
            "fixed": map.fixed.iter().map(|(k, x)| (format!("alpha{}", k + 1), *x)).collect::<std::collections::BTreeMap<_, _>>(),
        });
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step is the smallest that divides the grid into at most `FIGURE_GRID` points a
    /// side, and leaves at least half as many; otherwise there is none.
    #[test]
    fn the_figure_grid_is_every_step_th_point_of_the_csv_grid() {
        for n in 2..5000usize {
            let ok = |s: usize| (n - 1).is_multiple_of(s) && (n - 1) / s < FIGURE_GRID;
            match figure_stride(n) {
                Some(s) => {
                    assert!(ok(s) && (n - 1) / s + 1 >= FIGURE_GRID.min(n) / 2, "{n}: {s}");
                    assert!((1..s).all(|t| !ok(t)), "{n}: {s} is not the smallest step");
                }
                None => assert!(
                    (1..n).filter(|&s| ok(s)).all(|s| (n - 1) / s + 1 < FIGURE_GRID / 2),
                    "{n}"
                ),
            }
        }
        assert_eq!(figure_stride(801), Some(1));
        assert_eq!(figure_stride(1501), Some(2));
        assert_eq!(figure_stride(4001), Some(5));
        // 1502 − 1 = 19 · 79: the best step leaves 80 points, too coarse
        assert_eq!(figure_stride(1502), None);
    }
}
