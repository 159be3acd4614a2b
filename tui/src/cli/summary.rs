//! The summary `run` and `watch` print on stdout at the end of a run.

use crate::metrics::disk::DiskReference;
use crate::metrics::{riemann, RunStats};
use crate::ui::sig;
use sphgas::memory::format_bytes;
use sphgas::{L1Errors, RiemannReference};
use sphgas::{Scene, Simulation, TimestepLimiter, Timings};
use std::io::Write;
use std::path::Path;

/// The summary both commands print at the end.
pub fn write_summary(
    out: &mut dyn Write,
    scene: &Scene,
    sim: &dyn Simulation,
    threads: usize,
    stats: &RunStats,
    output: Option<&Path>,
    exact: Option<&RiemannReference>,
) -> std::io::Result<()> {
    let totals = sim.totals();
    writeln!(
        out,
        "scene            {}",
        scene.name.as_deref().unwrap_or("(unnamed)")
    )?;
    writeln!(
        out,
        "particles        {} gas + {} wall, {}D, threads {}",
        sim.gas_count(),
        sim.wall_count(),
        sim.dimension(),
        if threads == 0 {
            "all".to_string()
        } else {
            threads.to_string()
        }
    )?;
    if let Ok(estimate) = scene.memory_estimate() {
        let peak = peak_resident().map_or(String::new(), |b| {
            format!(", {} peak resident", format_bytes(b))
        });
        writeln!(
            out,
            "memory           ~{} estimated{peak}",
            format_bytes(estimate.bytes)
        )?;
    }
    writeln!(out, "t                {}", sim.time())?;
    // The wall and energy criteria are listed only when they limited a step.
    let optional = [TimestepLimiter::Wall, TimestepLimiter::Energy];
    let by: Vec<String> = TimestepLimiter::ALL
        .iter()
        .filter(|l| stats.limiters[l.index()] > 0 || !optional.contains(l))
        .map(|l| format!("{} {}", l.name(), stats.limiters[l.index()]))
        .collect();
    writeln!(
        out,
        "steps            {} (dt limited by {})",
        sim.steps(),
        by.join(", ")
    )?;
    if let Some(info) = stats.last {
        writeln!(out, "last dt          {:.4e}", info.dt)?;
    }
    writeln!(out, "wall seconds     {:.3}", stats.wall)?;
    writeln!(out, "steps/s          {:.2}", stats.steps_per_second())?;
    writeln!(
        out,
        "particle-steps/s {:.4e}",
        stats.particle_steps_per_second()
    )?;
    writeln!(
        out,
        "totals           mass {:.12}  energy {:.12}  momentum_x {:.3e}",
        totals.mass,
        totals.energy(),
        totals.momentum[0]
    )?;
    if let Some(disk) = DiskReference::of(scene) {
        let now = disk.totals(&sim.snapshot());
        let drift = stats.disk_start.map_or(String::new(), |start| {
            format!(
                " (drift {:.3e} since t = 0)",
                now.angular_momentum_drift(&start)
            )
        });
        writeln!(
            out,
            "disk             L_z {:.9}{drift}  M(<R_max) {:.4} of the disk",
            now.angular_momentum,
            disk.mass_fraction(&now)
        )?;
    }
    if let Some(dir) = output {
        writeln!(out, "snapshots        {}", dir.display())?;
    }
    if let Some(exact) = exact {
        write_l1(out, &riemann::l1(&sim.snapshot(), exact), exact)?;
    }
    Ok(())
}

/// The process's peak resident memory (`VmHWM` of /proc/self/status), in bytes.
pub fn peak_resident() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The summary's line of L1 errors (`run`, `watch`, `measure`).
pub fn write_l1(
    out: &mut dyn Write,
    e: &L1Errors,
    exact: &RiemannReference,
) -> std::io::Result<()> {
    // Three significant digits at any N (five decimals left two at
    // N = 30 000, where L1 is 1e-4).
    writeln!(
        out,
        "L1 errors        rho {}  p {}  v {}  (mean over {} gas particles with x in [{}, {}])",
        sig(e.density, 3),
        sig(e.pressure, 3),
        sig(e.velocity, 3),
        e.count,
        exact.window.0,
        exact.window.1
    )
}

/// Each stage of the step (`Timings::stages`) with its seconds and its
/// share of the time in `step`, in %.
pub fn stage_shares(t: &Timings) -> [(&'static str, f64, f64); 6] {
    let total = t.total.max(f64::MIN_POSITIVE);
    t.stages().map(|(name, s)| (name, s, 100.0 * s / total))
}

/// Where the time went (`run --timings`, `bench`): seconds and share of
/// each stage of the step, then the work counted per step.
pub fn write_timings(out: &mut dyn Write, t: &Timings, steps: u64) -> std::io::Result<()> {
    let stages: Vec<String> = stage_shares(t)
        .iter()
        .map(|(name, s, share)| format!("{name} {s:.3} s ({share:.0} %)"))
        .collect();
    writeln!(out, "timings          {}", stages.join("  "))?;
    let per_step = |n: u64| n as f64 / steps.max(1) as f64;
    writeln!(
        out,
        "work             {:.2} force evaluations, {:.2} pair-list builds, {:.2} density passes per step; {:.2} Newton iterations on h per particle per pass",
        per_step(t.force_evaluations),
        per_step(t.pair_builds),
        per_step(t.density_passes),
        t.newton_per_particle()
    )?;
    let (build, rates) = t.ns_per_entry();
    writeln!(
        out,
        "per pair         {build:.1} ns a list entry to build (the first density sums included), {rates:.1} ns in the rates (wall time, all threads)"
    )
}
