//! `locomech reproduce`: every figure of the paper as a folder (PNG, SVG, CSV data, caption)
//! plus an `index.html` that shows them all offline.

use crate::common::{Ui, table_csv};
use crate::output::{Staging, create_dir, write_atomic};
use crate::{animations, plots};
use anyhow::{Context, Result, bail};
use clap::Args;
use locomech::figures::band::BeanieBand;
use locomech::figures::beanie::{
    AboveModal, BeaniePlatTraj, FrequencyResponse, FrequencyResponse2, HeadingAnalysis, MomentumPlot, Trajectories,
    TwoBeanies,
};
use locomech::figures::beyond::{FourLinkParams, FourLinkStokes};
use locomech::figures::design::PlatformDesign;
use locomech::figures::optimal::OptimalGait;
use locomech::figures::platform::{
    AveragePlatformCurv, BodyPlatformControl, PlatformCurv, RotationPlatformCurv, UvPlatformFeedback,
};
use locomech::figures::snake::TlEd;
use locomech::figures::swim::{PurcellOptimal, PurcellStokes, ShearSwimmer};
use locomech::figures::{Caption, Detail, Figure, FigureError, Table, Verdict};
use locomech_plot::animation::Animation;
use rayon::prelude::*;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
/// Arguments of `locomech reproduce`.
#[derive(Args)]
pub struct ReproduceArgs {
    /// Output folder (one subfolder per figure, plus index.html).
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Only this figure (its LaTeX label without `fig:`, e.g. TL-ED).
    #[arg(long, value_name = "LABEL")]
    only: Option<String>,
}

/// A computed figure, ready to be written.
pub struct Rendered {
    /// Claim, checks and verdict.
    pub caption: Caption,
    /// The data.
    pub tables: Vec<Table>,
    /// The drawing.
    pub figure: locomech_plot::Figure,
    /// The motion, for trajectory figures.
    pub animation: Option<Animation>,
}

/// Where a figure is listed on the index page.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// A figure of the paper.
    Paper,
    /// A figure that goes beyond the paper.
    Beyond,
}

/// A figure of the registry: computed, checked and drawn at a level of detail.
pub trait Entry: Sync {
    /// The label (folder name).
    fn label(&self) -> &'static str;
    /// Where it is listed.
    fn section(&self) -> Section;
    /// Computes, checks and draws the figure.
    ///
    /// # Errors
    /// When the parameters cannot be built or the computation fails.
    fn render(&self, detail: Detail) -> Result<Rendered>;
}

/// A [`Figure`] with its parameters and its drawing.
struct Drawn<F: Figure> {
    params: fn(Detail) -> Result<F::Params>,
    plot: fn(&F) -> locomech_plot::Figure,
    animate: Option<fn(&F) -> Option<Animation>>,
    section: Section,
    figure: PhantomData<fn() -> F>,
}

fn default_params<F: Figure>(detail: Detail) -> Result<F::Params> {
    Ok(F::params(detail)?)
}

impl<F: Figure> Drawn<F> {
    const fn paper(plot: fn(&F) -> locomech_plot::Figure) -> Self {
        Self {
            params: default_params::<F>,
            plot,
            animate: None,
            section: Section::Paper,
            figure: PhantomData,
        }
    }

    const fn beyond(plot: fn(&F) -> locomech_plot::Figure) -> Self {
        Self {
            params: default_params::<F>,
            plot,
            animate: None,
            section: Section::Beyond,
            figure: PhantomData,
        }
    }

    const fn animated(mut self, animate: fn(&F) -> Option<Animation>) -> Self {
        self.animate = Some(animate);
        self
    }
}

impl<F: Figure> Entry for Drawn<F> {
    fn label(&self) -> &'static str {
        F::LABEL
    }

    fn section(&self) -> Section {
        self.section
    }

    fn render(&self, detail: Detail) -> Result<Rendered> {
        let f = F::compute(&(self.params)(detail)?)?;
        Ok(Rendered {
            caption: f.caption(),
            tables: f.tables(),
            figure: (self.plot)(&f),
            animation: self.animate.and_then(|a| a(&f)),
        })
    }
}

/// The robot file of the four-link snake, shipped with the examples.
const FOUR_LINK_SNAKE: &str = include_str!("../../../examples/robots/four-link-snake.toml");

/// The four-link figure's parameters, with the robot read from its file.
fn four_link_params(detail: Detail) -> Result<FourLinkParams> {
    let robot = locomech::model::parse(FOUR_LINK_SNAKE).context("examples/robots/four-link-snake.toml")?;
    let locomech::model::Robot::Chain(spec) = robot else {
        bail!("examples/robots/four-link-snake.toml is not a kinematic chain");
    };
    Ok(FourLinkParams::new(spec.chain::<3>()?, detail).map_err(|e: FigureError| e)?)
}

/// Every figure `reproduce` writes, in the order of the index page.
pub static FIGURES: &[&dyn Entry] = &[
    &Drawn::<TlEd>::paper(plots::tl_ed).animated(animations::tl_ed),
    &Drawn::<PlatformCurv>::paper(plots::platform_curv),
    &Drawn::<BodyPlatformControl>::paper(plots::body_platform_control),
    &Drawn::<UvPlatformFeedback>::paper(plots::uv_platform_feedback),
    &Drawn::<RotationPlatformCurv>::paper(plots::rotation_platform_curv),
    &Drawn::<AveragePlatformCurv>::paper(plots::average_platform_curv),
    &Drawn::<BeaniePlatTraj>::paper(plots::beanie_trajectory).animated(animations::beanie_platform),
    &Drawn::<MomentumPlot>::paper(plots::momentum_plot),
    &Drawn::<FrequencyResponse>::paper(plots::frequency_response),
    &Drawn::<FrequencyResponse2>::paper(plots::frequency_response2),
    &Drawn::<HeadingAnalysis>::paper(plots::heading_analysis),
    &Drawn::<Trajectories>::paper(plots::trajectories).animated(animations::trajectories),
    &Drawn::<TwoBeanies>::paper(plots::two_beanies).animated(animations::two_beanies),
    &Drawn::<AboveModal>::paper(plots::above_modal).animated(animations::above_modal),
    &Drawn::<FourLinkStokes> {
        params: four_link_params,
        plot: plots::four_link_stokes,
        animate: None,
        section: Section::Beyond,
        figure: PhantomData,
    },
    &Drawn::<OptimalGait>::beyond(plots::optimal_gait),
    &Drawn::<PlatformDesign>::beyond(plots::platform_design),
    &Drawn::<PurcellOptimal>::beyond(plots::purcell_optimal),
    &Drawn::<PurcellStokes>::beyond(plots::purcell_stokes),
    &Drawn::<ShearSwimmer>::beyond(plots::shear_swimmer),
    &Drawn::<BeanieBand>::beyond(plots::beanie_band),
];

/// Runs `locomech reproduce`.
pub fn run(args: ReproduceArgs, ui: &Ui) -> Result<ExitCode> {
    let selected: Vec<&dyn Entry> = match &args.only {
        Some(label) => {
            let label = label.strip_prefix("fig:").unwrap_or(label);
            match FIGURES.iter().find(|f| f.label() == label) {
                Some(f) => vec![*f],
                None => bail!(
                    "unknown figure label '{label}' (known: {})",
                    FIGURES.iter().map(|f| f.label()).collect::<Vec<_>>().join(", ")
                ),
            }
        }
        None => FIGURES.to_vec(),
    };
    create_dir(&args.out)?;
    let bar = ui.progress(selected.len(), "figures");
    let done: Vec<(&'static str, Rendered)> = selected
        .par_iter()
        .map(|spec| -> Result<(&'static str, Rendered)> {
            let label = spec.label();
            let started = std::time::Instant::now();
            let rendered = spec.render(Detail::Full).with_context(|| format!("figure {label}"))?;
            write_figure(&args.out, label, &rendered).with_context(|| format!("figure {label}"))?;
            bar.suspend(|| ui.detail(format!("{label}: {:.2} s", started.elapsed().as_secs_f64())));
            bar.inc(1);
            Ok((label, rendered))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    write_index(&args.out, &done, ui)?;
    ui.info(format!(
        "wrote {} figure(s) and {}",
        done.len(),
        args.out.join("index.html").display()
    ));
    Ok(ExitCode::SUCCESS)
}

fn write_figure(out: &Path, label: &str, r: &Rendered) -> Result<()> {
    // the folder's files appear together, or (on a failure) none of them
    let mut dir = Staging::new(&out.join(label))?;
    let svg = locomech_plot::render_svg(&r.figure)?;
    // the rasters (print and web resolution), and the TeX and the animation, drawn side by side
    let ((png, web), (pgf, gif)) = rayon::join(
        || {
            rayon::join(
                || locomech_plot::rasterize(&svg, locomech_plot::DPI),
                || locomech_plot::rasterize(&svg, locomech_plot::WEB_DPI),
            )
        },
        || {
            (
                locomech_plot::pgf::render_pgf(&r.figure, label),
                r.animation
                    .as_ref()
                    .map(locomech_plot::animation::render_gif)
                    .transpose(),
            )
        },
    );
    dir.write(&format!("{label}.png"), &png?)?;
    dir.write(&format!("{label}-web.png"), &web?)?;
    dir.write(&format!("{label}.svg"), svg.as_bytes())?;
    for t in &r.tables {
        dir.write(&format!("{}.csv", t.name), &table_csv(t)?)?;
    }
    if let Some(gif) = gif? {
        dir.write(&format!("{label}.gif"), &gif)?;
    }
    // the figure for LaTeX: PGFPlots source and the tables and rasters it reads
    let pgf = pgf?;
    dir.write(&format!("{label}.tex"), pgf.tex.as_bytes())?;
    for (name, bytes) in &pgf.files {
        dir.write(name, bytes)?;
    }
    dir.write("caption.json", &serde_json::to_vec_pretty(&r.caption)?)?;
    dir.commit()
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn verdict_class(v: Option<Verdict>) -> &'static str {
    match v {
        Some(Verdict::Reproduced) => "reproduced",
        Some(Verdict::PartlyReproduced) => "partly",
        Some(Verdict::Refuted) => "refuted",
        None => "none",
    }
}

fn figure_html(out: &Path, label: &str, caption: &Caption) -> Result<String> {
    let l = escape(label);
    let animation = if out.join(label).join(format!("{label}.gif")).exists() {
        format!(
            "<p class=\"animation\"><img src=\"{l}/{l}.gif\" alt=\"animation of Fig. {l}: the robot drawn to scale along its path\"><br>Animation: the robot drawn to scale along its path.</p>"
        )
    } else {
        String::new()
    };
    let mut csvs: Vec<String> = std::fs::read_dir(out.join(label))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(".csv"))
        .collect();
    csvs.sort();
    let links: Vec<String> = csvs
        .iter()
        .map(|c| format!("<a href=\"{l}/{c}\">{c}</a>", c = escape(c)))
        .collect();
    let verdict = match caption.verdict {
        Some(v) => format!(
            "<span class=\"verdict {}\">{}</span>",
            verdict_class(caption.verdict),
            escape(v.words())
        ),
        None => String::new(),
    };
    let rows: Vec<String> = caption
        .checks
        .iter()
        .map(|c| {
            let values: Vec<String> = c
                .values
                .iter()
                .map(|(k, v)| format!("{} = {}", escape(k), locomech::figures::number(*v)))
                .collect();
            format!(
                "<tr class=\"{}\"><td>{}</td><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td></tr>",
                if c.holds { "holds" } else { "fails" },
                if c.holds { "✓" } else { "✗" },
                if c.claim { "paper" } else { "computation" },
                escape(&c.name),
                escape(&c.statement),
                values.join(", ")
            )
        })
        .collect();
    Ok(format!(
        "<figure id=\"{l}\"><h3>Fig. {l} {verdict}</h3><a href=\"{l}/{l}.png\"><img src=\"{l}/{l}-web.png\" alt=\"{t}\"></a>{animation}\n<figcaption><p><b>{t}.</b></p><p class=\"claim\"><b>Paper:</b> {c}</p><p><b>Computed:</b> {f}</p><table class=\"checks\"><tr><th></th><th>about</th><th>check</th><th>statement</th><th>values</th></tr>{rows}</table><p>Data: {links} · <a href=\"{l}/{l}.svg\">SVG</a> · <a href=\"{l}/{l}.tex\">PGFPlots (.tex)</a> · <a href=\"{l}/caption.json\">caption.json</a></p></figcaption></figure>\n",
        t = escape(&caption.title),
        c = escape(&caption.claim),
        f = escape(&caption.finding),
        rows = rows.join(""),
        links = links.join(", "),
    ))
}

fn write_index(out: &Path, figures: &[(&str, Rendered)], ui: &Ui) -> Result<()> {
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>locomech: reproduced figures</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}figure{margin:2em 0;border-top:1px solid #ccc;padding-top:1em}img{max-width:100%}figcaption p{margin:.4em 0}.claim{color:#555}.verdict{font-size:70%;padding:.15em .5em;border-radius:.3em;color:#fff;vertical-align:middle}.verdict.reproduced{background:#2a7a2a}.verdict.partly{background:#b07800}.verdict.refuted{background:#b02a2a}table.checks{border-collapse:collapse;font-size:85%;margin:.5em 0}table.checks td,table.checks th{border-bottom:1px solid #ddd;padding:.2em .5em;text-align:left;vertical-align:top}tr.fails td:first-child{color:#b02a2a}tr.holds td:first-child{color:#2a7a2a}</style></head><body>\n<h1>Reproduced figures</h1>\n<p>Each figure was computed by <code>locomech reproduce</code>; its folder holds the PNG, the SVG, the CSV data it was drawn from and <code>caption.json</code> with the checks. A claim is <em>reproduced</em> when every check of it holds, <em>refuted</em> when none does, and <em>partly reproduced</em> otherwise.</p>\n",
    );
    for (section, heading) in [
        (Section::Paper, "Figures of the paper"),
        (Section::Beyond, "Beyond the paper"),
    ] {
        let mut body = String::new();
        for spec in FIGURES.iter().filter(|f| f.section() == section) {
            let label = spec.label();
            let caption: Caption = match figures.iter().find(|(l, _)| *l == label) {
                Some((_, r)) => r.caption.clone(),
                None => {
                    // an earlier run's figure (with --only): listed if its caption still reads back
                    let path = out.join(label).join("caption.json");
                    if !path.exists() {
                        continue;
                    }
                    match std::fs::read_to_string(&path)
                        .map_err(anyhow::Error::from)
                        .and_then(|t| serde_json::from_str(&t).map_err(anyhow::Error::from))
                    {
                        Ok(c) => c,
                        Err(e) => {
                            ui.info(format!(
                                "warning: {} is unreadable ({e}); that figure is left out of index.html",
                                path.display()
                            ));
                            continue;
                        }
                    }
                }
            };
            body.push_str(&figure_html(out, label, &caption)?);
        }
        if !body.is_empty() {
            html.push_str(&format!("<h2>{heading}</h2>\n{body}"));
        }
    }
    html.push_str("</body></html>\n");
    write_atomic(&out.join("index.html"), html.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The claims of the paper the computation does not bear out, by figure and check. Every
    /// other check of every figure must hold.
    const FAILING_CLAIMS: &[(&str, &str)] = &[
        ("TL-ED", "every-loop-moves-forward"),
        ("UVPlatformFeedback", "centre-moves-to-the-first-quadrant"),
        ("averagePlatformCurv", "first-row-x-stays-close"),
        ("averagePlatformCurv", "second-row-y-stays-close"),
        ("momentumplot", "descartes-rule-suffices"),
    ];

    const VERDICTS: &[(&str, Verdict)] = &[
        ("TL-ED", Verdict::PartlyReproduced),
        ("platform-curv", Verdict::Reproduced),
        ("bodyPlatformControl", Verdict::Reproduced),
        ("UVPlatformFeedback", Verdict::PartlyReproduced),
        ("rotationPlatformCurv", Verdict::Reproduced),
        ("averagePlatformCurv", Verdict::PartlyReproduced),
        ("beanieplattraj", Verdict::Reproduced),
        ("momentumplot", Verdict::PartlyReproduced),
        ("frequencyresponse", Verdict::Reproduced),
        ("frequencyresponse2", Verdict::Reproduced),
        ("headinganalysis", Verdict::Reproduced),
        ("trajectories", Verdict::Reproduced),
        ("twoBeaniesOnAPlatform", Verdict::Reproduced),
        ("trajectoryabovemodal", Verdict::Reproduced),
        ("fourLinkStokes", Verdict::Reproduced),
        ("optimalGait", Verdict::Reproduced),
        ("platformDesign", Verdict::Reproduced),
        ("purcellOptimal", Verdict::Reproduced),
        ("purcellStokes", Verdict::Reproduced),
        ("shearSwimmer", Verdict::Reproduced),
        ("beanieBand", Verdict::Reproduced),
    ];

    #[test]
    fn every_figure_computes_its_checks_at_reduced_resolution() {
        // last registered first: the slowest figure to compute (purcellOptimal) is among the
        // last, and started first it does not leave one thread working alone at the end
        let results: Vec<(&str, Result<Rendered>)> = FIGURES
            .par_iter()
            .rev()
            .map(|f| (f.label(), f.render(Detail::Reduced)))
            .collect();
        let mut failures = Vec::new();
        for (label, r) in results {
            let r = r.unwrap_or_else(|e| panic!("{label}: {e:#}"));
            let c = &r.caption;
            assert_eq!(c.label, label);
            assert!(!c.checks.is_empty(), "{label} has no checks");
            for check in &c.checks {
                let expected = !FAILING_CLAIMS.contains(&(label, check.name.as_str()));
                if check.holds != expected {
                    failures.push(format!("{label}: {}", check.sentence()));
                }
                // every verdict word of the caption comes from a check
                assert!(c.finding.contains(&check.sentence()), "{label}: {}", check.name);
            }
            let want = VERDICTS.iter().find(|v| v.0 == label).map(|v| v.1);
            assert_eq!(c.verdict, want, "{label}");
            assert!(!r.tables.is_empty(), "{label} has no data");
            // the figure draws (at screen resolution: the print PNG is the same drawing at a
            // larger scale, tested below for TL-ED), and the trajectory figures move
            let png = locomech_plot::render_png_at(&r.figure, locomech_plot::WEB_DPI)
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            assert_eq!(&png[1..4], b"PNG", "{label}");
            locomech_plot::pgf::render_pgf(&r.figure, label).unwrap_or_else(|e| panic!("{label}: {e}"));
            let animated = [
                "TL-ED",
                "beanieplattraj",
                "trajectories",
                "twoBeaniesOnAPlatform",
                "trajectoryabovemodal",
            ];
            match &r.animation {
                Some(a) => {
                    assert!(animated.contains(&label), "{label} is animated");
                    assert!(a.frames.len() > 10, "{label}");
                    let gif = locomech_plot::animation::render_gif(a).unwrap_or_else(|e| panic!("{label}: {e}"));
                    assert_eq!(&gif[..6], b"GIF89a", "{label}");
                }
                None => assert!(!animated.contains(&label), "{label} has no animation"),
            }
        }
        assert!(failures.is_empty(), "checks that changed:\n{}", failures.join("\n"));
    }

    #[test]
    fn every_failing_claim_names_a_check_of_a_registered_figure() {
        for (label, name) in FAILING_CLAIMS {
            assert!(FIGURES.iter().any(|f| f.label() == *label), "{label}");
            assert!(!name.is_empty());
        }
        assert_eq!(VERDICTS.len(), FIGURES.len());
    }

    /// Width and height of a PNG, from its header.
    fn png_size(png: &[u8]) -> (u32, u32) {
        assert_eq!(&png[1..4], b"PNG");
        let be = |k: usize| u32::from_be_bytes([png[k], png[k + 1], png[k + 2], png[k + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn the_readme_hero_image_is_the_web_rendering_of_tl_ed() {
        // README.md shows docs/tl-ed.png, a copy of out/TL-ED/TL-ED-web.png
        let hero = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/tl-ed.png")).unwrap();
        assert!(hero.len() < 500_000, "docs/tl-ed.png has {} bytes", hero.len());
        let tl_ed = FIGURES.iter().find(|f| f.label() == "TL-ED").unwrap();
        let r = tl_ed.render(Detail::Reduced).unwrap();
        let web = locomech_plot::render_png_at(&r.figure, locomech_plot::WEB_DPI).unwrap();
        // the current layout (a stale copy has another size); the print PNG is 300 dpi
        assert_eq!(
            png_size(&hero),
            png_size(&web),
            "docs/tl-ed.png is not the current TL-ED-web.png"
        );
        let print = locomech_plot::render_png(&r.figure).unwrap();
        let (w, _) = r.figure.size();
        assert_eq!(
            png_size(&print).0,
            (f64::from(w) * locomech_plot::DPI / 96.0).ceil() as u32
        );
    }

    #[test]
    fn the_four_link_robot_file_is_the_library_default() {
        let from_file = four_link_params(Detail::Reduced).unwrap();
        let builtin = FourLinkStokes::params(Detail::Reduced).unwrap();
        assert_eq!(from_file.chain.lengths(), builtin.chain.lengths());
        assert_eq!(from_file, builtin);
    }
}
