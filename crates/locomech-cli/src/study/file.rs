//! The study file (TOML, documented in `docs/studies.md`): the command, its fixed parameters,
//! the axes and how they combine, the outputs and the result formats. Everything is checked
//! when the file is read; every problem is one line naming the file and what is wrong.

use super::axes::{Axis, Design, Spread, Values};
use super::eval::{self, Default, Evaluator, Kind, Params, StudyRobot, Value};
use anyhow::{Result, anyhow, bail};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The most points a study may have.
pub const MAX_POINTS: usize = 100_000_000;

/// The largest study file read, in bytes.
const MAX_FILE: u64 = 1 << 20;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    command: String,
    description: Option<String>,
    robot: Option<String>,
    #[serde(default)]
    params: BTreeMap<String, toml::Value>,
    #[serde(default)]
    axes: Vec<RawAxis>,
    combine: Option<String>,
    sample: Option<RawSample>,
    outputs: Option<Vec<String>>,
    formats: Option<Vec<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    name: String,
    values: Option<Vec<toml::Value>>,
    range: Option<[f64; 2]>,
    log: Option<[f64; 2]>,
    count: Option<usize>,
    zip: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSample {
    count: usize,
    seed: u64,
}

/// A checked study.
pub struct Study {
    /// The file it was read from.
    pub path: PathBuf,
    /// The file's bytes.
    pub bytes: Vec<u8>,
    /// The file's hash ([`hash`]): shards and results of the same study carry the same one.
    pub hash: String,
    /// What the study is for (optional).
    pub description: Option<String>,
    /// What a point computes.
    pub evaluator: &'static dyn Evaluator,
    /// Fixed values (or defaults) of the evaluator's parameters, in its order.
    base: Vec<Option<Value>>,
    /// The axes, in file order.
    pub axes: Vec<Axis>,
    /// The evaluator parameter each axis sets.
    axis_param: Vec<usize>,
    /// How the axes combine.
    pub design: Design,
    /// The number of points.
    pub points: usize,
    /// The outputs kept (indices into the evaluator's outputs), in order.
    pub outputs: Vec<usize>,
    /// The robot file the study names (`robot = …`), if any.
    pub robot: Option<StudyRobot>,
    /// Whether results are also written as Parquet.
    pub parquet: bool,
}

/// The hash of a study: [`hash`] of the study file's bytes, followed (for a study that names a
/// robot file) by a zero byte and the robot file's bytes.
pub fn study_hash(bytes: &[u8], robot: Option<&[u8]>) -> String {
    match robot {
        None => hash(bytes),
        Some(r) => hash(&[bytes, &[0], r].concat()),
    }
}

/// FNV-1a (64 bit) of some bytes, as 16 hex digits.
pub fn hash(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{h:016x}")
}

impl Study {
    /// Reads and checks a study file.
    ///
    /// # Errors
    /// A file that cannot be read, is not TOML, or describes no valid study: one line naming
    /// the file (and the line for TOML errors).
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_with(path, None)
    }

    /// As [`Study::load`], with the robot file the study names read from `robot` instead (the
    /// copy in a results folder).
    ///
    /// # Errors
    /// As [`Study::load`].
    pub fn load_with(path: &Path, robot: Option<&Path>) -> Result<Self> {
        let shown = path.display();
        let meta = std::fs::metadata(path).map_err(|e| anyhow!("cannot read study file {shown}: {e}"))?;
        if meta.is_dir() {
            bail!("cannot read study file {shown}: it is a folder");
        }
        if !meta.is_file() {
            bail!("cannot read study file {shown}: not a regular file");
        }
        if meta.len() > MAX_FILE {
            bail!("study file {shown} is larger than {MAX_FILE} bytes");
        }
        let bytes = std::fs::read(path).map_err(|e| anyhow!("cannot read study file {shown}: {e}"))?;
        Self::parse_with(path, bytes, robot)
    }

    /// Checks a study file's contents (`path` names it in messages); a robot file it names is
    /// read relative to `path`'s folder, or from `robot` (the copy in a results folder).
    ///
    /// # Errors
    /// As [`Study::load`].
    pub fn parse_with(path: &Path, bytes: Vec<u8>, robot: Option<&Path>) -> Result<Self> {
        let shown = path.display().to_string();
        let text = std::str::from_utf8(&bytes).map_err(|_| anyhow!("{shown}: not UTF-8 text"))?;
        let raw: RawStudy = toml::from_str(text).map_err(|e| {
            let at = e.span().map(|s| line_col(text, s.start)).unwrap_or_default();
            anyhow!("{shown}{at}: {}", one_line(e.message()))
        })?;
        let fail = |msg: String| anyhow!("{shown}: {msg}");
        let evaluator = eval::evaluator(&raw.command).map_err(|e| fail(e.to_string()))?;
        let command = evaluator.command();
        let robot = match &raw.robot {
            None => None,
            Some(name) => Some(read_robot(path, name, robot, evaluator).map_err(|e| fail(format!("{e:#}")))?),
        };
        let spec = evaluator.params();
        let known = || spec.iter().map(|p| p.name).collect::<Vec<_>>().join(", ");
        let find = |name: &str, what: &str| {
            spec.iter().position(|p| p.name == name).ok_or_else(|| {
                fail(format!(
                    "unknown parameter '{}' {what} ({command} has: {})",
                    crate::output::excerpt(name),
                    known()
                ))
            })
        };
        // parameters a robot file describes
        if robot.is_some() {
            let named = raw
                .params
                .keys()
                .map(String::as_str)
                .chain(raw.axes.iter().map(|a| a.name.as_str()));
            for name in named {
                if evaluator.robot_params().contains(&name) {
                    return Err(fail(format!(
                        "'{name}' is described by the robot file; leave it out of [params] and [[axes]]"
                    )));
                }
            }
        }
        // fixed parameters
        let mut base: Vec<Option<Value>> = spec.iter().map(|p| p.default.value()).collect();
        let mut given = vec![false; spec.len()];
        for (name, v) in &raw.params {
            let k = find(name, "in [params]")?;
            let v = value(v).map_err(|e| fail(format!("parameter '{name}' {e}")))?;
            spec[k]
                .kind
                .check(&v)
                .map_err(|e| fail(format!("parameter '{name}' {e}")))?;
            base[k] = Some(v);
            given[k] = true;
        }
        // axes
        if raw.axes.is_empty() {
            return Err(fail(
                "the study has no axes: add at least one [[axes]] entry (name = …, values = […] or range = [lo, hi] with count = …)"
                    .into(),
            ));
        }
        let sampling = raw.sample.is_some();
        let mut axes = Vec::with_capacity(raw.axes.len());
        let mut axis_param = Vec::with_capacity(raw.axes.len());
        for a in &raw.axes {
            let k = find(&a.name, "in [[axes]]")?;
            let name = spec[k].name;
            if raw.params.contains_key(name) {
                return Err(fail(format!("'{name}' is both in [params] and an axis")));
            }
            if axes.iter().any(|x: &Axis| x.name == name) {
                return Err(fail(format!("axis '{name}' is given twice")));
            }
            let values = axis_values(a, spec[k].kind, sampling).map_err(|e| fail(format!("axis '{name}': {e}")))?;
            axes.push(Axis {
                name: name.to_string(),
                values,
            });
            axis_param.push(k);
            given[k] = true;
        }
        for (p, g) in spec.iter().zip(&given) {
            if p.default == Default::Required && !g {
                return Err(fail(format!(
                    "{command} needs the parameter '{}' (in [params] or as an axis)",
                    p.name
                )));
            }
        }
        let design = design(&raw, &axes).map_err(fail)?;
        let points = design
            .points(&axes)
            .filter(|n| *n <= MAX_POINTS)
            .ok_or_else(|| fail(format!("the study has more than {MAX_POINTS} points")))?;
        if points == 0 {
            return Err(fail("the study has no points".into()));
        }
        // outputs and formats
        let all = evaluator.outputs();
        let outputs = match &raw.outputs {
            None => (0..all.len()).collect(),
            Some(list) if list.is_empty() => {
                return Err(fail(
                    "outputs is empty: name at least one output, or leave outputs out for all".into(),
                ));
            }
            Some(list) => {
                let mut out = Vec::with_capacity(list.len());
                for name in list {
                    let k = all.iter().position(|o| o.name == name).ok_or_else(|| {
                        let names: Vec<&str> = all.iter().map(|o| o.name).collect();
                        fail(format!(
                            "unknown output '{}' ({command} has: {})",
                            crate::output::excerpt(name),
                            names.join(", ")
                        ))
                    })?;
                    if out.contains(&k) {
                        return Err(fail(format!("output '{name}' is listed twice")));
                    }
                    out.push(k);
                }
                out
            }
        };
        let mut parquet = false;
        for f in raw.formats.iter().flatten() {
            match f.as_str() {
                "csv" => {}
                "parquet" => parquet = true,
                other => {
                    return Err(fail(format!(
                        "unknown format '{}' in formats (known: csv, parquet)",
                        crate::output::excerpt(other)
                    )));
                }
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            hash: study_hash(&bytes, robot.as_ref().map(|r| r.bytes.as_slice())),
            robot,
            bytes,
            description: raw.description,
            evaluator,
            base,
            axes,
            axis_param,
            design,
            points,
            outputs,
            parquet,
        })
    }

    /// The axis values of point `i`.
    pub fn axis_values(&self, i: usize) -> Vec<Value> {
        self.design.point(&self.axes, i)
    }

    /// Every parameter value of the point with these axis values, in the evaluator's order.
    pub fn values(&self, axis_values: &[Value]) -> Vec<Option<Value>> {
        let mut v = self.base.clone();
        for (&k, x) in self.axis_param.iter().zip(axis_values) {
            if let Some(slot) = v.get_mut(k) {
                *slot = Some(x.clone());
            }
        }
        v
    }

    /// Checks the parameters of point `i` (with its axis values).
    ///
    /// # Errors
    /// One line naming the point, its axis values, and what is wrong.
    pub fn check_point(&self, i: usize) -> Result<()> {
        let ax = self.axis_values(i);
        let values = self.values(&ax);
        self.evaluator.check(&self.params(&values)).map_err(|e| {
            anyhow!(
                "{}: point {i} ({}): {e:#}",
                self.path.display(),
                self.describe_point(&ax)
            )
        })
    }

    /// A point's parameters (every value, in the evaluator's order) with the study's robot.
    pub fn params<'a>(&'a self, values: &'a [Option<Value>]) -> Params<'a> {
        Params::new(self.evaluator.params(), values).with_robot(self.robot.as_ref())
    }

    /// `omega = 0.3, A = 1`.
    pub fn describe_point(&self, ax: &[Value]) -> String {
        self.axes
            .iter()
            .zip(ax)
            .map(|(a, v)| format!("{} = {v}", a.name))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The column type of axis `j`.
    pub fn axis_type(&self, j: usize) -> eval::Type {
        let spec = self.evaluator.params();
        self.axis_param
            .get(j)
            .and_then(|&k| spec.get(k))
            .map_or(eval::Type::F64, |p| p.kind.column())
    }
}

/// The largest robot file a study reads.
const MAX_ROBOT_FILE: u64 = 1 << 20;

/// Reads and checks the robot file `name` of the study at `study` (relative to the study's
/// folder), or the copy at `copy`.
fn read_robot(study: &Path, name: &str, copy: Option<&Path>, evaluator: &dyn Evaluator) -> Result<StudyRobot> {
    let command = evaluator.command();
    if evaluator.robot_kinds().is_empty() {
        bail!(
            "robot = \"{}\": {command} takes no robot file",
            crate::output::excerpt(name)
        );
    }
    let file = match copy {
        Some(c) => c.to_path_buf(),
        None => study.parent().unwrap_or(Path::new("")).join(name),
    };
    let text = crate::common::read_text(&file, "robot file", MAX_ROBOT_FILE)?;
    let robot = locomech::model::parse(&text).map_err(|e| anyhow!("robot file {}: {e}", file.display()))?;
    if !evaluator.robot_kinds().contains(&robot.kind()) {
        bail!(
            "robot file {}: {command} runs robot files of kind {}, and this one is a `{}`",
            file.display(),
            evaluator.robot_kinds().join(" or "),
            robot.kind()
        );
    }
    Ok(StudyRobot {
        name: name.to_string(),
        bytes: text.into_bytes(),
        robot,
    })
}

/// A TOML value as a parameter value.
fn value(v: &toml::Value) -> std::result::Result<Value, String> {
    match v {
        toml::Value::Integer(i) => Ok(Value::Num(*i as f64)),
        toml::Value::Float(f) if f.is_finite() => Ok(Value::Num(*f)),
        toml::Value::Float(_) => Err("must be a finite number".into()),
        toml::Value::Boolean(b) => Ok(Value::Bool(*b)),
        toml::Value::String(s) => Ok(Value::Text(s.clone())),
        _ => Err("must be a number, true/false or a string".into()),
    }
}

/// The values of one axis: exactly one of `values`, `range` or `log`.
fn axis_values(a: &RawAxis, kind: Kind, sampling: bool) -> std::result::Result<Values, String> {
    let forms = [a.values.is_some(), a.range.is_some(), a.log.is_some()];
    if forms.iter().filter(|f| **f).count() != 1 {
        return Err("give exactly one of values = […], range = [lo, hi] or log = [lo, hi]".into());
    }
    if let Some(list) = &a.values {
        if a.count.is_some() {
            return Err("count applies to range and log axes, not to values".into());
        }
        if list.is_empty() {
            return Err("values is empty".into());
        }
        if list.len() > MAX_POINTS {
            return Err(format!("more than {MAX_POINTS} values"));
        }
        let mut out = Vec::with_capacity(list.len());
        for (i, v) in list.iter().enumerate() {
            let v = value(v).map_err(|e| format!("value {} {e}", i + 1))?;
            kind.check(&v).map_err(|e| format!("value {} ({v}) {e}", i + 1))?;
            out.push(v);
        }
        return Ok(Values::List(out));
    }
    let (spread, [lo, hi]) = match (a.range, a.log) {
        (Some(r), _) => (Spread::Linear, r),
        (_, Some(l)) => (Spread::Log, l),
        _ => unreachable!("one form is given"),
    };
    let form = if spread == Spread::Log { "log" } else { "range" };
    if !matches!(kind, Kind::Num) {
        return Err(format!("{form} needs a numeric parameter; list the values instead"));
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(format!("{form} end points must be finite"));
    }
    if spread == Spread::Log && !(lo > 0.0 && hi > 0.0) {
        return Err(format!("log end points must be positive, got [{lo:?}, {hi:?}]"));
    }
    let count = match (a.count, sampling) {
        (Some(_), true) => {
            return Err("count has no meaning in a random sample (its [sample] count sets the points)".into());
        }
        (None, true) => None,
        (None, false) => return Err(format!("{form} needs count = N (the number of values)")),
        (Some(0), false) => return Err("count is 0: the axis is empty".into()),
        (Some(n), false) if n > MAX_POINTS => return Err(format!("count is more than {MAX_POINTS}")),
        (Some(n), false) if n > 1 && lo == hi => {
            return Err(format!(
                "{form} [{lo:?}, {hi:?}] is empty: {n} values need two different end points"
            ));
        }
        (Some(1), false) if lo != hi => {
            return Err(format!("count = 1 needs lo = hi, got [{lo:?}, {hi:?}]"));
        }
        (Some(n), false) => Some(n),
    };
    Ok(Values::Range { lo, hi, spread, count })
}

/// How the axes combine: `combine` ("product", the default, or "zip"), `zip` labels within a
/// product, or a `[sample]`.
fn design(raw: &RawStudy, axes: &[Axis]) -> std::result::Result<Design, String> {
    let labelled = raw.axes.iter().any(|a| a.zip.is_some());
    if let Some(s) = &raw.sample {
        if raw.combine.is_some() {
            return Err("combine and [sample] exclude each other: a sample draws every axis at random".into());
        }
        if labelled {
            return Err("zip labels apply to products, not to a random sample".into());
        }
        if s.count == 0 {
            return Err("[sample] count is 0: the study has no points".into());
        }
        if s.count > MAX_POINTS {
            return Err(format!("[sample] count is more than {MAX_POINTS}"));
        }
        return Ok(Design::Sample {
            count: s.count,
            seed: s.seed,
        });
    }
    match raw.combine.as_deref().unwrap_or("product") {
        "product" => {
            let mut groups: Vec<Vec<usize>> = Vec::new();
            let mut labels: Vec<Option<&str>> = Vec::new();
            for (j, a) in raw.axes.iter().enumerate() {
                match a.zip.as_deref() {
                    Some(l) => match labels.iter().position(|x| *x == Some(l)) {
                        Some(g) => groups[g].push(j),
                        None => {
                            groups.push(vec![j]);
                            labels.push(Some(l));
                        }
                    },
                    None => {
                        groups.push(vec![j]);
                        labels.push(None);
                    }
                }
            }
            for g in &groups {
                equal_lengths(g.iter().map(|&j| &axes[j]))?;
            }
            Ok(Design::Product { groups })
        }
        "zip" => {
            if labelled {
                return Err("zip labels apply to products; with combine = \"zip\" every axis is zipped".into());
            }
            equal_lengths(axes.iter())?;
            Ok(Design::Zip)
        }
        other => Err(format!(
            "unknown combine '{}' (known: product, zip; or a [sample] table)",
            crate::output::excerpt(other)
        )),
    }
}

fn equal_lengths<'a>(mut axes: impl Iterator<Item = &'a Axis>) -> std::result::Result<(), String> {
    let Some(first) = axes.next() else { return Ok(()) };
    for a in axes {
        if a.values.len() != first.values.len() {
            return Err(format!(
                "zipped axes need equal lengths: '{}' has {} values, '{}' has {}",
                first.name,
                first.values.len(),
                a.name,
                a.values.len()
            ));
        }
    }
    Ok(())
}

/// `:LINE:COL` of a byte offset.
fn line_col(text: &str, offset: usize) -> String {
    let before = text.get(..offset.min(text.len())).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    format!(":{line}:{col}")
}

/// A possibly multi-line message on one line.
fn one_line(msg: &str) -> String {
    msg.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Study> {
        Study::parse_with(Path::new("s.toml"), text.as_bytes().to_vec(), None)
    }

    const SWEEP: &str = r#"
command = "beanie sweep"
[params]
t_end = 60
[[axes]]
name = "frequency"
range = [0.5, 2.0]
count = 4
[[axes]]
name = "amplitude"
values = [0.5, 1]
"#;

    #[test]
    fn a_sweep_study_has_the_product_of_its_axes() {
        let s = parse(SWEEP).unwrap();
        assert_eq!(s.points, 8);
        assert_eq!(s.describe_point(&s.axis_values(1)), "frequency = 0.5, amplitude = 1.0");
        assert_eq!(s.describe_point(&s.axis_values(7)), "frequency = 2.0, amplitude = 1.0");
        assert_eq!(s.hash, hash(SWEEP.as_bytes()));
        assert_eq!(s.hash.len(), 16);
        assert!(!s.parquet);
        for i in 0..s.points {
            s.check_point(i).unwrap();
        }
    }

    /// Each bad file gives one line naming the file and the problem.
    #[test]
    fn bad_study_files_give_one_line_errors() {
        let cases: &[(&str, &str)] = &[
            (
                "command = \"beanie sweep\"\nfoo = 1\n",
                "s.toml:2:1: unknown field `foo`",
            ),
            (
                "command = \"beanie sweep\"\n[[axes]]\nname = \"frequency\"\nvalues = []\n[params]\nt_end = 60\n",
                "axis 'frequency': values is empty",
            ),
            (&SWEEP.replace("count = 4", "count = 0"), "count is 0"),
            (&SWEEP.replace("count = 4", ""), "range needs count"),
            (
                &SWEEP.replace("\"amplitude\"", "\"amplitud\""),
                "unknown parameter 'amplitud' in [[axes]]",
            ),
            (
                &SWEEP.replace("t_end = 60", "t_end = 60\nfrequency = 1"),
                "both in [params] and an axis",
            ),
            (&SWEEP.replace("t_end = 60", ""), "needs the parameter 't_end'"),
            (
                &SWEEP.replace("beanie sweep", "platform design"),
                "unknown command 'platform design'",
            ),
            (
                &SWEEP.replace("beanie sweep", "beanie dance"),
                "unknown command 'beanie dance'",
            ),
            (&format!("robot = \"r.toml\"\n{SWEEP}"), "cannot read robot file r.toml"),
            (&format!("combine = \"zip\"\n{SWEEP}"), "zipped axes need equal lengths"),
            (&format!("combine = \"cross\"\n{SWEEP}"), "unknown combine 'cross'"),
            (&format!("outputs = [\"J\"]\n{SWEEP}"), "unknown output 'J'"),
            (&format!("outputs = []\n{SWEEP}"), "outputs is empty"),
            (&format!("formats = [\"xlsx\"]\n{SWEEP}"), "unknown format 'xlsx'"),
            (&SWEEP.replace("t_end = 60", "t_end = nan"), "must be a finite number"),
            (
                &SWEEP.replace("t_end = 60", "t_end = \"long\""),
                "parameter 't_end' must be a number",
            ),
            (
                &SWEEP.replace("range = [0.5, 2.0]", "log = [0, 2.0]"),
                "log end points must be positive",
            ),
            (
                &format!("{SWEEP}[sample]\ncount = 10\nseed = 1\n"),
                "count has no meaning in a random sample",
            ),
            (
                "command = \"beanie sweep\"\n[params]\nt_end = 60\nfrequency = 1\n",
                "no axes",
            ),
            ("command = [", "s.toml:1:"),
            ("\u{0}", "s.toml"),
        ];
        for (text, want) in cases {
            let e = match parse(text) {
                Ok(_) => panic!("accepted:\n{text}"),
                Err(e) => format!("{e:#}"),
            };
            assert!(e.contains(want), "{e} does not say {want}");
            assert!(e.starts_with("s.toml"), "{e}");
            assert!(!e.contains('\n'), "more than one line: {e}");
        }
        assert!(Study::parse_with(Path::new("s.toml"), vec![0xff, 0xfe], None).is_err());
    }

    #[test]
    fn zip_labels_group_axes_and_samples_need_no_counts() {
        let s = parse(
            r#"
command = "snake gait"
[params]
phase = -1.5707963267948966
[[axes]]
name = "B1"
range = [0.2, 1.0]
count = 5
zip = "amplitude"
[[axes]]
name = "R"
values = [0.5, 1, 2]
[[axes]]
name = "B2"
range = [0.2, 1.0]
count = 5
zip = "amplitude"
"#,
        )
        .unwrap();
        assert_eq!(s.points, 15);
        assert_eq!(s.describe_point(&s.axis_values(4)), "B1 = 0.4, R = 1.0, B2 = 0.4");
        let r = parse(
            r#"
command = "beanie sweep"
[params]
t_end = 300
[sample]
count = 20
seed = 42
[[axes]]
name = "frequency"
range = [0.5, 2.0]
[[axes]]
name = "k"
log = [0.1, 10]
"#,
        )
        .unwrap();
        assert_eq!(r.points, 20);
        assert_eq!(r.axis_values(3), r.axis_values(3));
    }
}
