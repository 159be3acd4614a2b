//! The table `bench` prints on stdout: one line a run (ours and the
//! peer's), then a line for each further measure, and what the numbers are.

use super::table::Row;
use crate::cli::summary::stage_shares;
use crate::metrics::measures::Measures;
use sphgas::problem::suite::short;
use sphgas::Timings;
use std::fmt::Write as _;

/// One run of a resolution × scheme, or a peer's.
pub struct Outcome {
    pub row: Row,
    pub measures: Option<Measures>,
    /// The median run's timings (ours only).
    pub timings: Option<Timings>,
    /// Where and why the run stopped before t_end: `t = 0.1 of 0.3`, the error.
    pub stopped: Option<(String, String)>,
}

/// The table on stdout: one line a run, then a line for each further
/// measure (a run that stopped says where instead, and why below the
/// table), and `context`, what the numbers are.
pub fn text_table(outcomes: &[Outcome], context: &str) -> String {
    const HEADER: [&str; 17] = [
        "tool",
        "scheme",
        "N",
        "steps",
        "force ev.",
        "wall s",
        "min–max",
        "p-steps/s",
        "cells",
        "pairs",
        "density",
        "rates",
        "bound.",
        "other",
        "ns/pair",
        "measure",
        "value",
    ];
    let mut rows: Vec<[String; 17]> = Vec::new();
    for o in outcomes {
        let r = &o.row;
        let shares: Vec<String> = match &o.timings {
            Some(t) => stage_shares(t)
                .iter()
                .map(|(_, _, share)| format!("{share:.0} %"))
                .collect(),
            None => vec![String::new(); 6],
        };
        let range = match (r.wall_min, r.wall_max) {
            (Some(a), Some(b)) => format!("{a:.3}–{b:.3}"),
            _ => String::new(),
        };
        let values: Vec<(String, String)> = match (&o.measures, &o.stopped) {
            (_, Some((at, _))) => vec![(format!("stopped at {at}"), String::new())],
            (Some(m), None) => m
                .values
                .iter()
                .map(|(n, v)| (n.clone(), short(*v)))
                .collect(),
            (None, None) => Vec::new(),
        };
        let mut first = [
            r.tool.clone(),
            r.scheme.clone(),
            r.particles.to_string(),
            r.steps.to_string(),
            r.force_evaluations.map_or(String::new(), |n| n.to_string()),
            format!("{:.3}", r.wall_median),
            range,
            format!("{:.3e}", r.particle_steps_per_second()),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            r.ns_per_pair
                .map_or(String::new(), |(b, f)| format!("{b:.1}, {f:.1}")),
            String::new(),
            String::new(),
        ];
        for (cell, share) in first[8..14].iter_mut().zip(shares) {
            *cell = share;
        }
        let mut values = values.into_iter();
        if let Some((name, value)) = values.next() {
            first[15..17].clone_from_slice(&[name, value]);
        }
        rows.push(first);
        for (name, value) in values {
            let mut more: [String; 17] = Default::default();
            more[15..17].clone_from_slice(&[name, value]);
            rows.push(more);
        }
    }
    let mut width = HEADER.map(|h| h.chars().count());
    for r in &rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::new();
        for (k, (c, w)) in cells.iter().zip(width).enumerate() {
            let pad = " ".repeat(w - c.chars().count());
            // Numbers right-aligned, words left-aligned.
            if (2..15).contains(&k) || k == 16 {
                let _ = write!(s, "{pad}{c}  ");
            } else {
                let _ = write!(s, "{c}{pad}  ");
            }
        }
        s.trim_end().to_string()
    };
    let mut out = String::new();
    let _ = writeln!(out, "{}", line(&HEADER.map(String::from)));
    for r in &rows {
        let _ = writeln!(out, "{}", line(r));
    }
    for o in outcomes {
        if let Some((at, error)) = &o.stopped {
            let r = &o.row;
            let _ = writeln!(
                out,
                "{} {} N = {}: stopped at {at}: {error}",
                r.tool, r.scheme, r.particles
            );
        }
    }
    let _ = writeln!(out, "{context}");
    out
}
