//! `sphgas suite`: the hard cases (`sphgas::problem::suite`) at the quick
//! or full tier, one table on stdout; with `--report DIR` the same table as
//! markdown (`DIR/suite.md`) and one figure per case against its reference
//! (`DIR/suite/<case>.svg`). Exits 1 when a case fails.

use super::plot::write_svg;
use crate::failure::Failure;
use clap::Args;
use sphgas::problem::suite::{self, short, Outcome, Tier};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct SuiteArgs {
    /// Run every case at its full resolution (minutes) instead of the quick tier.
    #[arg(long)]
    pub full: bool,
    /// Only these cases (repeat the option or separate by commas); see --list.
    #[arg(long = "case", value_name = "NAME", value_delimiter = ',')]
    pub cases: Vec<String>,
    /// Override [scheme] keys in every case: TOML lines, e.g.
    /// --scheme 'energy = "asymmetric"' --scheme 'viscosity.alpha = 0.5'.
    #[arg(long, value_name = "TOML")]
    pub scheme: Vec<String>,
    /// Write DIR/suite.md and one SVG figure per case in DIR/suite/.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// List the cases and exit.
    #[arg(long)]
    pub list: bool,
}

pub fn suite(args: &SuiteArgs) -> Result<u8, Failure> {
    let bad = |message: String| Failure {
        message,
        bad_input: true,
    };
    if args.list {
        for case in suite::cases() {
            let scene = case.scene(Tier::Quick, None)?;
            println!(
                "{:<18} {}D  {:>7} | {:>7} particles  {}",
                case.name,
                scene.dimension,
                scene.gas_particle_count(),
                case.full_particles,
                scene.name.unwrap_or_default()
            );
        }
        return Ok(0);
    }
    let mut chosen = Vec::new();
    for name in &args.cases {
        chosen.push(suite::case(name).ok_or_else(|| {
            let names: Vec<&str> = suite::cases().iter().map(|c| c.name).collect();
            bad(format!(
                "--case: no case {name:?} (cases: {})",
                names.join(", ")
            ))
        })?);
    }
    if chosen.is_empty() {
        chosen = suite::cases().iter().collect();
    }
    let tier = if args.full { Tier::Full } else { Tier::Quick };
    let scheme = (!args.scheme.is_empty()).then(|| args.scheme.join("\n"));
    // Check the override once, before any run.
    chosen[0].scene(tier, scheme.as_deref())?;
    let threads = (args.threads > 0).then_some(args.threads);
    let start = Instant::now();
    let mut outcomes = Vec::new();
    for case in chosen {
        let _ = write!(std::io::stderr(), "{:<18} ", case.name);
        let outcome = case.run(tier, scheme.as_deref(), threads)?;
        let _ = writeln!(
            std::io::stderr(),
            "{}  ({:.1} s)",
            if outcome.passed() { "pass" } else { "FAIL" },
            outcome.wall_seconds
        );
        outcomes.push(outcome);
    }
    let total = start.elapsed().as_secs_f64();
    let context = Context {
        tier,
        scheme: scheme.clone(),
        total_seconds: total,
    };
    print!("{}", table(&outcomes, &context, false));
    if let Some(dir) = &args.report {
        write_report(dir, &outcomes, &context)?;
        eprintln!("report: {}", dir.join("suite.md").display());
    }
    Ok(if outcomes.iter().all(Outcome::passed) {
        0
    } else {
        1
    })
}

/// What the table's heading says about the run.
struct Context {
    tier: Tier,
    scheme: Option<String>,
    total_seconds: f64,
}

/// The suite's table, one row a measure: aligned text, or markdown.
fn table(outcomes: &[Outcome], context: &Context, markdown: bool) -> String {
    let header = [
        "case",
        "D",
        "particles",
        "steps",
        "wall s",
        "measure",
        "value",
        "criterion",
        "",
    ];
    let mut rows: Vec<[String; 9]> = Vec::new();
    for o in outcomes {
        let first = |k: usize| k == 0;
        let mut lines: Vec<(String, String, String, String)> = o
            .measures
            .iter()
            .map(|m| {
                (
                    m.name.clone(),
                    short(m.value),
                    m.criterion.to_string(),
                    if m.passed() { "pass" } else { "FAIL" }.to_string(),
                )
            })
            .collect();
        if o.error.is_some() {
            // The measures of a stopped run describe where it stopped: shown, not judged.
            for l in &mut lines {
                l.3 = "–".into();
            }
            lines.insert(
                0,
                (
                    format!("stopped at t = {} of {}", short(o.time), short(o.t_end)),
                    String::new(),
                    "runs to t_end".into(),
                    "FAIL".into(),
                ),
            );
        }
        for (k, (name, value, criterion, verdict)) in lines.into_iter().enumerate() {
            let keep = |s: String| if first(k) { s } else { String::new() };
            rows.push([
                keep(o.case.to_string()),
                keep(o.dimension.to_string()),
                keep(o.particles.to_string()),
                keep(o.steps.to_string()),
                keep(format!("{:.1}", o.wall_seconds)),
                name,
                value,
                criterion,
                verdict,
            ]);
        }
    }
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    let tier = match context.tier {
        Tier::Quick => "quick",
        Tier::Full => "full",
    };
    let scheme = context
        .scheme
        .as_ref()
        .map_or("the default scheme".to_string(), |s| {
            format!("scheme overrides `{}`", s.replace('\n', "; "))
        });
    let summary = format!(
        "{passed} of {} cases pass ({tier} tier, {scheme}, {:.0} s in all)",
        outcomes.len(),
        context.total_seconds
    );
    let stops: Vec<String> = outcomes
        .iter()
        .filter_map(|o| o.error.as_ref().map(|e| format!("{}: {e}", o.case)))
        .collect();
    let mut out = String::new();
    if markdown {
        let _ = writeln!(out, "| {} |", header.join(" | "));
        let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
        for r in &rows {
            let cells: Vec<String> = r.iter().map(|c| c.replace('|', "\\|")).collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        let _ = writeln!(out, "\n{summary}.");
        if !stops.is_empty() {
            let _ = writeln!(out);
        }
        for s in &stops {
            let _ = writeln!(out, "- {s}");
        }
    } else {
        let mut width = header.map(|h| h.chars().count());
        for r in &rows {
            for (w, c) in width.iter_mut().zip(r) {
                *w = (*w).max(c.chars().count());
            }
        }
        let line = |cells: &[String]| {
            let mut s = String::new();
            for (k, (c, w)) in cells.iter().zip(width).enumerate() {
                let pad = w - c.chars().count();
                // Numbers right-aligned, words left-aligned.
                if (1..=4).contains(&k) || k == 6 {
                    let _ = write!(s, "{}{c}  ", " ".repeat(pad));
                } else {
                    let _ = write!(s, "{c}{}  ", " ".repeat(pad));
                }
            }
            s.trim_end().to_string()
        };
        let _ = writeln!(out, "{}", line(&header.map(String::from)));
        for r in &rows {
            let _ = writeln!(out, "{}", line(r));
        }
        for s in &stops {
            let _ = writeln!(out, "{s}");
        }
        let _ = writeln!(out, "{summary}");
    }
    out
}

/// The checkout's git revision, if the report is written from one.
fn revision() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

fn write_report(dir: &Path, outcomes: &[Outcome], context: &Context) -> Result<(), Failure> {
    let io = |e: std::io::Error, p: &Path| Failure {
        message: format!("{}: {e}", p.display()),
        bad_input: true,
    };
    let figures = dir.join("suite");
    std::fs::create_dir_all(&figures).map_err(|e| io(e, &figures))?;
    let tier = match context.tier {
        Tier::Quick => "",
        Tier::Full => " --full",
    };
    let scheme: String = context
        .scheme
        .iter()
        .flat_map(|s| s.lines())
        .map(|l| format!(" --scheme '{l}'"))
        .collect();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# The hard-case suite\n\n\
         Generated by `sphgas suite{tier}{scheme} --report {}` \
         (revision {}); do not edit by hand. Each case is a scene in \
         `examples/scenes/hard/`; its measures and criteria are in \
         `src/problem/suite.rs`. Wall times are one run on the machine \
         that wrote this file.\n",
        dir.display(),
        revision()
    );
    md.push_str(&table(outcomes, context, true));
    for o in outcomes {
        let _ = writeln!(md, "\n## {} ({})\n", o.title, o.case);
        if let Some(e) = &o.error {
            let _ = writeln!(md, "Stopped: {e}\n");
        }
        for (k, plot) in o.plots.iter().enumerate() {
            let name = if k == 0 {
                format!("{}.svg", o.case)
            } else {
                format!("{}_{k}.svg", o.case)
            };
            let path = figures.join(&name);
            write_svg(plot, &path).map_err(|e| Failure {
                message: format!("{}: {e}", path.display()),
                bad_input: false,
            })?;
            let _ = writeln!(md, "![{}](suite/{name})\n", plot.title);
        }
    }
    let path = dir.join("suite.md");
    std::fs::write(&path, md).map_err(|e| io(e, &path))
}
