//! `locomech reproduce`: every figure of the paper as a folder (PNG, SVG, CSV data, caption)
//! plus an `index.html` that shows them all offline.

use crate::common::{Ui, table_csv};
use crate::output::{Staging, create_dir, write_atomic};
use crate::plots;
use anyhow::{Context, Result, bail};
use clap::Args;
use locomech::figures::{Caption, Table, beanie, platform};
use locomech_plot::Figure;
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
    caption: Caption,
    tables: Vec<Table>,
    figure: Figure,
}

struct FigureSpec {
    label: &'static str,
    build: fn() -> Result<Rendered>,
}

const FIGURES: &[FigureSpec] = &[
    FigureSpec {
        label: "TL-ED",
        build: tl_ed,
    },
    FigureSpec {
        label: "platform-curv",
        build: platform_curv,
    },
    FigureSpec {
        label: "bodyPlatformControl",
        build: body_platform_control,
    },
    FigureSpec {
        label: "UVPlatformFeedback",
        build: uv_platform_feedback,
    },
    FigureSpec {
        label: "rotationPlatformCurv",
        build: rotation_platform_curv,
    },
    FigureSpec {
        label: "averagePlatformCurv",
        build: average_platform_curv,
    },
    FigureSpec {
        label: "beanieplattraj",
        build: beanieplattraj,
    },
    FigureSpec {
        label: "momentumplot",
        build: momentumplot,
    },
    FigureSpec {
        label: "frequencyresponse",
        build: frequencyresponse,
    },
    FigureSpec {
        label: "frequencyresponse2",
        build: frequencyresponse2,
    },
    FigureSpec {
        label: "headinganalysis",
        build: headinganalysis,
    },
    FigureSpec {
        label: "trajectories",
        build: trajectories,
    },
    FigureSpec {
        label: "twoBeaniesOnAPlatform",
        build: two_beanies_on_a_platform,
    },
    FigureSpec {
        label: "trajectoryabovemodal",
        build: trajectoryabovemodal,
    },
];

fn beanieplattraj() -> Result<Rendered> {
    let f = beanie::passive_run()?;
    Ok(Rendered {
        caption: f.trajectory_caption(),
        tables: f.tables("beanieplattraj"),
        figure: plots::beanie_trajectory(&f),
    })
}

fn momentumplot() -> Result<Rendered> {
    let f = beanie::passive_run()?;
    Ok(Rendered {
        caption: f.momentum_caption(),
        tables: f.tables("momentumplot"),
        figure: plots::momentum_plot(&f),
    })
}

fn frequencyresponse() -> Result<Rendered> {
    let f = beanie::frequency_response()?;
    Ok(Rendered {
        caption: f.caption("frequencyresponse"),
        tables: f.tables("frequencyresponse"),
        figure: plots::frequency_responses(&f),
    })
}

fn frequencyresponse2() -> Result<Rendered> {
    let f = beanie::frequency_response2()?;
    Ok(Rendered {
        caption: f.caption("frequencyresponse2"),
        tables: f.tables("frequencyresponse2"),
        figure: plots::frequency_responses(&f),
    })
}

fn headinganalysis() -> Result<Rendered> {
    let f = beanie::heading_analysis()?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::heading_analysis(&f),
    })
}

fn trajectories() -> Result<Rendered> {
    let f = beanie::trajectories()?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::trajectories(&f),
    })
}

fn two_beanies_on_a_platform() -> Result<Rendered> {
    let f = beanie::two_beanies()?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::two_beanies(&f),
    })
}

fn trajectoryabovemodal() -> Result<Rendered> {
    let f = beanie::above_modal()?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::above_modal(&f),
    })
}

fn platform_curv() -> Result<Rendered> {
    let f = platform::platform_curv(&Default::default())?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::platform_curv(&f),
    })
}

fn body_platform_control() -> Result<Rendered> {
    let f = platform::body_platform_control(&Default::default())?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::body_platform_control(&f),
    })
}

fn uv_platform_feedback() -> Result<Rendered> {
    let f = platform::uv_platform_feedback(&Default::default())?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::uv_platform_feedback(&f),
    })
}

fn rotation_platform_curv() -> Result<Rendered> {
    let f = platform::rotation_platform_curv(&Default::default())?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::rotation_platform_curv(&f),
    })
}

fn average_platform_curv() -> Result<Rendered> {
    let f = platform::average_platform_curv(&Default::default())?;
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::average_platform_curv(&f),
    })
}

fn tl_ed() -> Result<Rendered> {
    let f = locomech::figures::snake::tl_ed(&Default::default())?;
    let gait = plots::gait_curve(&f.path, "gait B1 = B2 = 1, φ = −π/2");
    Ok(Rendered {
        caption: f.caption(),
        tables: f.tables(),
        figure: plots::curvature_figure(&f.field, &[gait], "R = 1"),
    })
}

/// Runs `locomech reproduce`.
pub fn run(args: ReproduceArgs, ui: &Ui) -> Result<ExitCode> {
    let selected: Vec<&FigureSpec> = match &args.only {
        Some(label) => {
            let label = label.strip_prefix("fig:").unwrap_or(label);
            match FIGURES.iter().find(|f| f.label == label) {
                Some(f) => vec![f],
                None => bail!(
                    "unknown figure label '{label}' (known: {})",
                    FIGURES.iter().map(|f| f.label).collect::<Vec<_>>().join(", ")
                ),
            }
        }
        None => FIGURES.iter().collect(),
    };
    create_dir(&args.out)?;
    let mut done = Vec::new();
    let bar = ui.progress(selected.len(), "figures");
    for spec in selected {
        let started = std::time::Instant::now();
        let rendered = (spec.build)().with_context(|| format!("figure {}", spec.label))?;
        write_figure(&args.out, spec.label, &rendered).with_context(|| format!("figure {}", spec.label))?;
        bar.suspend(|| ui.detail(format!("{}: {:.2} s", spec.label, started.elapsed().as_secs_f64())));
        bar.inc(1);
        done.push((spec.label, rendered));
    }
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
    dir.write(&format!("{label}.png"), &locomech_plot::render_png(&r.figure)?)?;
    dir.write(
        &format!("{label}.svg"),
        locomech_plot::render_svg(&r.figure)?.as_bytes(),
    )?;
    for t in &r.tables {
        dir.write(&format!("{}.csv", t.name), &table_csv(t)?)?;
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

fn write_index(out: &Path, figures: &[(&str, Rendered)], ui: &Ui) -> Result<()> {
    // Keep entries of figures written by earlier runs with --only.
    let mut labels: Vec<String> = figures.iter().map(|(l, _)| l.to_string()).collect();
    for spec in FIGURES {
        if !labels.iter().any(|l| l == spec.label) && out.join(spec.label).join("caption.json").exists() {
            labels.push(spec.label.to_string());
        }
    }
    labels.sort_by_key(|l| FIGURES.iter().position(|f| f.label == l).unwrap_or(usize::MAX));
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>locomech: reproduced figures</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}figure{margin:2em 0;border-top:1px solid #ccc;padding-top:1em}img{max-width:100%}figcaption p{margin:.4em 0}.claim{color:#555}</style></head><body>\n<h1>Reproduced figures</h1>\n<p>Each figure was computed by <code>locomech reproduce</code>; its folder holds the PNG, the SVG and the CSV data it was drawn from.</p>\n",
    );
    for label in &labels {
        let caption: Caption = match figures.iter().find(|(l, _)| l == label) {
            Some((_, r)) => r.caption.clone(),
            None => {
                // an earlier run's figure: listed if its caption still reads back
                let path = out.join(label).join("caption.json");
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
        let csvs: Vec<String> = std::fs::read_dir(out.join(label))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| n.ends_with(".csv"))
            .collect();
        let mut csvs = csvs;
        csvs.sort();
        let links: Vec<String> = csvs
            .iter()
            .map(|c| format!("<a href=\"{l}/{c}\">{c}</a>", l = escape(label), c = escape(c)))
            .collect();
        html.push_str(&format!(
            "<figure id=\"{l}\"><h2>Fig. {l}</h2><img src=\"{l}/{l}.png\" alt=\"{t}\">\n<figcaption><p><b>{t}.</b></p><p class=\"claim\"><b>Paper:</b> {c}</p><p><b>Computed:</b> {f}</p><p>Data: {links} · <a href=\"{l}/{l}.svg\">SVG</a></p></figcaption></figure>\n",
            l = escape(label),
            t = escape(&caption.title),
            c = escape(&caption.claim),
            f = escape(&caption.finding),
            links = links.join(", "),
        ));
    }
    html.push_str("</body></html>\n");
    write_atomic(&out.join("index.html"), html.as_bytes())
}
