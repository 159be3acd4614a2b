//! Periodic, recycling (in = out) and inflow + outflow flows: a uniform gas
//! moving through the box for several crossing times stays uniform, and every
//! particle is accounted for. And walls parallel to a uniform flow: they must
//! not drag the inviscid gas.

use sphgas::{Scene, Simulation, ID_GENERATION};
use std::collections::HashSet;

/// A uniform flow (ρ = 1, p = 1, γ = 1.4, v = 1 along x) filling the unit
/// box of `dimension` dimensions with an n-per-axis lattice; boundary kind
/// `kind` on both sides of x, periodic on the other axes.
fn uniform_flow(dimension: usize, kind: &str, n_per_axis: usize) -> String {
    uniform_flow_through(dimension, kind, kind, n_per_axis)
}

/// [`uniform_flow`] with kinds `low` and `high` on the two sides of x; the
/// inflow state (the initial state) is given when a side needs it.
fn uniform_flow_through(dimension: usize, low: &str, high: &str, n_per_axis: usize) -> String {
    uniform_flow_along(dimension, 0, low, high, n_per_axis)
}

/// [`uniform_flow_through`] with the flow (v = 1) along axis `flow_axis`.
fn uniform_flow_along(
    dimension: usize,
    flow_axis: usize,
    low: &str,
    high: &str,
    n_per_axis: usize,
) -> String {
    let axes = ["x", "y", "z"];
    let v: Vec<String> = (0..dimension)
        .map(|a| {
            if a == flow_axis {
                "1.0".into()
            } else {
                "0.0".into()
            }
        })
        .collect();
    let v = v.join(", ");
    let lo = vec!["0.0"; dimension].join(", ");
    let hi = vec!["1.0"; dimension].join(", ");
    let mut s = format!(
        "dimension = {dimension}\nt_end = 3.0\n[domain]\nlo = [{lo}]\nhi = [{hi}]\n[gas]\ngamma = 1.4\n"
    );
    for (a, name) in axes[..dimension].iter().enumerate() {
        if a == 0 {
            s += &format!("[boundary.x]\nlow = \"{low}\"\nhigh = \"{high}\"\n");
            if [low, high]
                .iter()
                .any(|k| *k == "recycle" || *k == "inflow")
            {
                s += &format!("inflow = {{ density = 1.0, pressure = 1.0, velocity = [{v}] }}\n");
            }
        } else {
            s += &format!("[boundary.{name}]\nlow = \"periodic\"\nhigh = \"periodic\"\n");
        }
    }
    s += &format!(
        "[[region]]\nlo = [{lo}]\nhi = [{hi}]\nspacing = {}\ndensity = 1.0\npressure = 1.0\nvelocity = [{v}]\n",
        1.0 / n_per_axis as f64
    );
    s
}

struct Flow {
    /// max |ρ − 1| over all gas particles and checks.
    max_density_error: f64,
    /// Where (x) and when the largest |ρ − 1| was.
    worst_at: (f64, f64),
    /// max |ρ − mean ρ| within one snapshot: the noise.
    max_density_noise: f64,
    count_range: (usize, usize),
    /// Steps after which the count was not the initial one, and the longest
    /// run of such consecutive steps.
    steps_off_count: usize,
    longest_off_count: usize,
    /// Sums of the per-step `StepInfo::created` / `removed`.
    created: u64,
    removed: u64,
    sim: Box<dyn Simulation>,
}

/// Run to t = 3 (three box crossings at v = 1), checking the density of
/// every gas particle after every step and accounting for every id: each
/// step's new gas ids are ids never seen as gas before and as many as the
/// step says it created, the ids gone are as many as it says it removed,
/// ids are never duplicated, and the simulation's running totals agree with
/// the per-step sums.
fn run_flow(text: &str) -> Flow {
    let scene = Scene::from_toml(text).unwrap();
    match scene.dimension {
        1 => run_flow_in::<1>(&scene),
        2 => run_flow_in::<2>(&scene),
        _ => run_flow_in::<3>(&scene),
    }
}

fn run_flow_in<const D: usize>(scene: &Scene) -> Flow {
    let mut sim = scene.build_sim::<D>().unwrap();
    sim.prepare().unwrap();
    let n0 = sim.gas_count();
    let mut worst: f64 = 0.0;
    let mut worst_at = (f64::NAN, f64::NAN);
    let mut noise: f64 = 0.0;
    let mut range = (n0, n0);
    let (mut steps_off, mut run_off, mut longest_off) = (0, 0, 0);
    let (mut created, mut removed) = (0u64, 0u64);
    let mut live: HashSet<u64> = sim.snapshot().id.iter().copied().collect();
    assert_eq!(live.len(), n0, "duplicated ids at t = 0");
    let mut ever = live.clone();
    let mut gone_total = 0usize;
    while sim.time() < scene.t_end {
        let info = sim.step_until(scene.t_end).unwrap();
        created += info.created as u64;
        removed += info.removed as u64;
        let snap = sim.snapshot();
        let t = snap.time;
        let now: HashSet<u64> = snap.id.iter().copied().collect();
        assert_eq!(now.len(), snap.len(), "duplicated ids at t = {t}");
        assert_eq!(info.particle_count, snap.len());
        let new: Vec<u64> = now.difference(&live).copied().collect();
        let gone = live.difference(&now).count();
        assert_eq!(new.len(), info.created, "new gas ids at t = {t}");
        assert_eq!(gone, info.removed, "gas ids gone at t = {t}");
        for id in new {
            assert!(ever.insert(id), "id {id} is gas again at t = {t}");
        }
        gone_total += gone;
        live = now;
        let mean = snap.density.iter().sum::<f64>() / snap.len() as f64;
        for (k, &rho) in snap.density.iter().enumerate() {
            if (rho - 1.0).abs() > worst {
                worst = (rho - 1.0).abs();
                worst_at = (snap.x(k, 0), t);
            }
            noise = noise.max((rho - mean).abs());
        }
        range = (range.0.min(snap.len()), range.1.max(snap.len()));
        if snap.len() == n0 {
            run_off = 0;
        } else {
            steps_off += 1;
            run_off += 1;
            longest_off = longest_off.max(run_off);
        }
    }
    // Every id ever gas is gas now or was counted removed, once.
    assert_eq!(ever.len(), live.len() + gone_total);
    assert_eq!(gone_total as u64, removed);
    assert_eq!(ever.len() - n0, created as usize);
    assert_eq!(sim.created_removed(), (created, removed));
    Flow {
        max_density_error: worst,
        worst_at,
        max_density_noise: noise,
        count_range: range,
        steps_off_count: steps_off,
        longest_off_count: longest_off,
        created,
        removed,
        sim: Box::new(sim),
    }
}

fn periodic_case(d: usize, n: usize) {
    {
        let f = run_flow(&uniform_flow(d, "periodic", n));
        println!(
            "{d}D periodic: max |rho - 1| = {:e}, noise {:e}",
            f.max_density_error, f.max_density_noise
        );
        // The summation density of a square lattice differs from m/Δ² by a
        // constant (−5e-5 in 2D at η = 1.3); what must not appear is noise.
        // Asked: noise below 1e-3. Measured (after every step) 1.4e-13 (1D), 8e-14
        // (2D); offset 5.3e-5 (2D).
        assert!(f.max_density_noise < 1e-12);
        assert!(f.max_density_error < 6e-5);
        assert_eq!(f.count_range, (n.pow(d as u32), n.pow(d as u32)));
        assert_eq!((f.created, f.removed), (0, 0));
    }
}

fn recycle_case(d: usize, n: usize) {
    recycle_checks(&uniform_flow(d, "recycle", n), d, n);
}

fn recycle_checks(text: &str, d: usize, n: usize) {
    {
        let f = run_flow(text);
        let n0 = n.pow(d as u32);
        println!(
            "{d}D recycle: max |rho - 1| = {:e} (x = {}, t = {}), noise {:e}, created {} removed {}",
            f.max_density_error, f.worst_at.0, f.worst_at.1, f.max_density_noise, f.created, f.removed
        );
        // Asked: within 1 % of the inflow state everywhere. Measured (after
        // every step) 5.3e-5 (2D lattice offset) and noise 1.6e-14 (1D), 1.2e-13 (2D).
        assert!(f.max_density_error < 6e-5);
        assert!(f.max_density_noise < 1e-12);
        // Every particle leaves and re-enters three times: it is replaced by
        // a new particle each time, so the count stays exactly n0.
        assert_eq!(f.count_range, (n0, n0));
        assert_eq!(f.created, f.removed);
        assert!(
            f.created as usize >= 3 * n0 - n0 / 10,
            "created {}",
            f.created
        );
        // Ids are never reused: each re-entering particle continues the
        // id of the one it replaces by one generation, so the live ids'
        // origins are the initial ids and their generations count the
        // particles created.
        let snap = f.sim.snapshot();
        let origins: HashSet<u64> = snap.id.iter().map(|&id| id % ID_GENERATION).collect();
        assert_eq!(origins, (0..n0 as u64).collect::<HashSet<u64>>());
        let generations: u64 = snap.id.iter().map(|&id| id / ID_GENERATION).sum();
        assert_eq!(generations, f.created);
    }
}

#[test]
fn recycle_needs_both_sides_and_an_inflow_state() {
    let one_side =
        uniform_flow(1, "recycle", 10).replacen("low = \"recycle\"", "low = \"free\"", 1);
    let err = Scene::from_toml(&one_side).unwrap_err().to_string();
    assert!(
        err.contains("boundary.x") && err.contains("both sides"),
        "{err}"
    );
    let no_state = uniform_flow(1, "recycle", 10)
        .lines()
        .filter(|l| !l.starts_with("inflow"))
        .collect::<Vec<_>>()
        .join("\n");
    let err = Scene::from_toml(&no_state).unwrap_err().to_string();
    assert!(err.contains("boundary.x.inflow"), "{err}");
}

#[test]
fn uniform_flow_through_a_periodic_box_stays_uniform_1d() {
    periodic_case(1, 200);
}

#[test]
fn recycled_uniform_flow_stays_uniform_and_accounts_for_every_particle_1d() {
    recycle_case(1, 200);
}

// In 2D the cubic spline at η = 1.5 puts the nearest lattice neighbours at
// q = 2/3, the inflection point of the kernel, where a square lattice has no
// restoring force: round-off at the periodic seam then grows (velocity noise
// 1e-10 at t = 1.5, 1e-2 at t = 3). The 2D default η = 1.3 is stable.
#[test]
fn uniform_flow_through_a_periodic_box_stays_uniform_2d() {
    periodic_case(2, 40);
}

#[test]
fn recycled_uniform_flow_stays_uniform_and_accounts_for_every_particle_2d() {
    recycle_case(2, 40);
}

fn inflow_outflow_case(d: usize, n: usize, max_error: f64, max_noise: f64) {
    let text = uniform_flow_through(d, "inflow", "outflow", n);
    flow_through_case(&text, d, n, max_error, max_noise);
}

fn flow_through_case(text: &str, d: usize, n: usize, max_error: f64, max_noise: f64) {
    let f = run_flow(text);
    let n0 = n.pow(d as u32);
    println!(
        "{d}D inflow + outflow: max |rho - 1| = {:e} (x = {}, t = {}), noise {:e}, count {:?} \
         (off after {} steps, at most {} in a row), created {} removed {}",
        f.max_density_error,
        f.worst_at.0,
        f.worst_at.1,
        f.max_density_noise,
        f.count_range,
        f.steps_off_count,
        f.longest_off_count,
        f.created,
        f.removed
    );
    // Asked: within 1 % of the inflow state everywhere.
    assert!(f.max_density_error < max_error);
    assert!(f.max_density_noise < max_noise);
    // Asked: steady within 1 %. A buffer column enters in the step in which
    // the gas column a box length downstream leaves, unless the two cross
    // their sides on either side of a step's end: the gas column has moved
    // at the gas's velocity (1 to within the ripple), the buffer column at
    // exactly 1. Measured (2D, cubic spline): after one step of the run, at
    // t = 1.0375, the leaving column was 7e-7 beyond x = 1 while the
    // entering one was 1.3e-6 short of x = 0, and the next step restored
    // the count. So: never more than one column off, and for one step at a
    // time; a lasting offset would be a phase error of the two boundaries.
    let column = n.pow(d as u32 - 1);
    assert!(
        f.count_range.0 + column >= n0 && f.count_range.1 <= n0 + column,
        "count {:?}",
        f.count_range
    );
    assert!(
        f.longest_off_count <= 1,
        "{} steps in a row off",
        f.longest_off_count
    );
    assert!(f.steps_off_count <= 2, "{} steps off", f.steps_off_count);
    assert_eq!(f.created, f.removed);
    assert!(
        f.created as usize >= 3 * n0 - n0 / 10,
        "created {}",
        f.created
    );
}

/// Measured: max |ρ − 1| 8.6e-14, noise 7.6e-14; 200 particles throughout,
/// 600 created and 600 removed. (Before the outflow side had a buffer at
/// t = 0 the last particle's density was 40 % low at the first step, and
/// the count fell to 192.)
#[test]
fn inflow_outflow_uniform_flow_stays_uniform_and_accounts_for_every_particle_1d() {
    inflow_outflow_case(1, 200, 1e-12, 1e-12);
}

/// Measured with the default (the quintic spline in 2D): max |ρ − 1|
/// 8.28e-5 (next to the inflow side), noise 3.12e-5; with the cubic spline
/// 7.3e-5 and 2.4e-5. 1600 particles throughout, 4800 created and removed.
/// The buffer carries the inflow density 1 exactly, the lattice's summation
/// density is a little less (1 − 5.4e-5 with the cubic spline, see
/// `periodic_case`): the mismatch makes a steady ripple next to the inflow
/// side (cubic spline: 2e-5 there, 2e-6 downstream); it does not grow (run
/// to t = 12 with the cubic spline: the mean settles at 1 − 6.1e-5 by
/// t = 5, the ripple stays 2.1e-5). Measured with the default quintic
/// spline: max |ρ − 1| 8.00e-5, ripple 3.314e-5 since h is solved to 10⁻⁶
/// (`adaptive_density`; with 10⁻³ h lagged and the ripple was a little
/// under 3.3e-5): the ripple is the buffer's density mismatch, and the
/// solve of h moves it by half a percent.
#[test]
fn inflow_outflow_uniform_flow_stays_uniform_and_accounts_for_every_particle_2d() {
    inflow_outflow_case(2, 40, 8.6e-5, 3.35e-5);
    let cubic = format!(
        "{}[scheme]\nkernel = \"cubic_spline\"\n",
        uniform_flow_through(2, "inflow", "outflow", 40)
    );
    flow_through_case(&cubic, 2, 40, 8e-5, 3e-5);
}

/// What walls parallel to a flow do to it.
struct Drag {
    /// Relative loss of the total momentum along the flow.
    loss: f64,
    /// Mean flow velocity of the gas column next to each wall (both walls)
    /// and of the two central columns, at the end.
    first_column: f64,
    centre: f64,
}

/// A 2D channel: walls of `kind` on x, periodic along y, the uniform gas
/// moving at v = (0, 1) through the unit box (40 × 40), to `t_end` in
/// steps of 0.5.
fn wall_drag(kind: &str, t_end: f64) -> Drag {
    wall_drag_with(kind, t_end, "")
}

/// [`wall_drag`] with `[scheme]` lines.
fn wall_drag_with(kind: &str, t_end: f64, scheme: &str) -> Drag {
    let n = 40;
    let text = format!(
        "{}[scheme]\n{scheme}\n",
        uniform_flow_along(2, 1, kind, kind, n)
    );
    let scene = Scene::from_toml(&text).unwrap();
    let mut sim = scene.build_sim::<2>().unwrap();
    sim.prepare().unwrap();
    let p0 = sim.totals().momentum[1];
    let mut t = 0.0;
    while t < t_end {
        t = (t + 0.5).min(t_end);
        sim.advance_to(t).unwrap();
    }
    let loss = (p0 - sim.totals().momentum[1]) / p0;
    let snap = sim.snapshot();
    // The n particles nearest each wall, and the 2n nearest the centre line.
    let mean_vy_of_nearest = |count: usize, distance: &dyn Fn(f64) -> f64| {
        let mut by: Vec<(f64, f64)> = (0..snap.len())
            .map(|k| (distance(snap.x(k, 0)), snap.v(k, 1)))
            .collect();
        by.sort_by(|a, b| a.0.total_cmp(&b.0));
        by[..count].iter().map(|&(_, v)| v).sum::<f64>() / count as f64
    };
    let first_column = 0.5 * (mean_vy_of_nearest(n, &|x| x) + mean_vy_of_nearest(n, &|x| 1.0 - x));
    let centre = mean_vy_of_nearest(2 * n, &|x| (x - 0.5).abs());
    println!(
        "{kind}: momentum loss {loss:e}, v_y next to the walls {first_column}, at the centre {centre}"
    );
    Drag {
        loss,
        first_column,
        centre,
    }
}

/// Morris walls parallel to the flow do not drag the inviscid gas: the
/// viscosity of a gas–wall pair sees only the velocity normal to the wall
/// (free slip). Measured at t = 3 (three lengths of the channel): the
/// momentum along the flow changes by −2.5e-5 (relative, a gain), the
/// column next to the walls moves at 1.0016 (the centre 1.0000: the gas
/// lattice sliding over the wall lattice starts at the top of the
/// washboard of the wall particles' pressure, so it oscillates about a
/// slightly higher mean speed; it is there at t = 0.25 and does not grow).
/// With the full relative velocity in the gas–wall viscosity instead
/// (measured once, `slip` all ones in `neighbour_roles`): loss 0.163, the
/// column next to the walls at 0.25, the centre at 0.91.
#[test]
fn morris_walls_parallel_to_the_flow_do_not_drag_it() {
    let d = wall_drag("morris_wall", 3.0);
    assert!(d.loss.abs() < 3e-5, "loss {:e}", d.loss);
    assert!((d.first_column - 1.0).abs() < 2e-3);
    assert!((d.centre - 1.0).abs() < 1e-4);
}

/// Monaghan walls parallel to the flow do not drag it either: their
/// repulsion acts along the wall's normal as a function of the distance from
/// the plane, and the wall particles' pressure and viscosity only along the
/// normal (free slip). Measured at t = 3: momentum change −2.1e-14
/// (round-off), the columns next to the walls at 1.00009, the centre at
/// 1.00002; with the quintic spline at η = 1.2 −1.4e-14, and the flow
/// stays uniform to 5e-15 (a lattice the quintic's reach holds in place).
/// Before (each wall particle's repulsion along its separation, the pair
/// forces along theirs, and the wall particles on the periodic seam y = 0
/// counted as corners): −2.74 % of the momentum by t = 1, the columns next
/// to the walls at 0.734 (6.4 % and 0.34 with the quintic spline at η = 1.2:
/// the loss grew with the kernel's reach).
#[test]
fn monaghan_walls_parallel_to_the_flow_do_not_drag_it() {
    let d = wall_drag("monaghan_wall", 3.0);
    assert!(d.loss.abs() < 1e-12, "loss {:e}", d.loss);
    assert!((d.first_column - 1.0).abs() < 3e-4);
    assert!((d.centre - 1.0).abs() < 1e-4);
    let q = wall_drag_with(
        "monaghan_wall",
        3.0,
        "kernel = \"quintic_spline\"\neta = 1.2",
    );
    assert!(q.loss.abs() < 1e-12, "loss {:e}", q.loss);
    assert!((q.first_column - 1.0).abs() < 1e-12);
    assert!((q.centre - 1.0).abs() < 1e-12);
}

/// Gas at rest between Monaghan walls (the channel above, v = 0) stays
/// inside without the walls having to reflect any of it, to t = 3. With the
/// wall layer at the gas's spacing (Δx apart, range r0 = Δx/2) a particle
/// reaching the wall midway between two wall particles felt no repulsion
/// and went through at t = 1.45; the layer is now Δx/2 apart.
#[test]
fn monaghan_walls_hold_gas_at_rest() {
    let text = uniform_flow_along(2, 1, "monaghan_wall", "monaghan_wall", 40)
        .replace("velocity = [0.0, 1.0]", "velocity = [0.0, 0.0]");
    let scene = Scene::from_toml(&text).unwrap();
    let mut sim = scene.build_sim::<2>().unwrap();
    while sim.time() < 3.0 {
        let info = sim.step_until(3.0).unwrap();
        // The walls mirror back gas found beyond them; a leak shows as such
        // a reflection.
        let r = sim.wall_reflections();
        assert_eq!(
            r.count, 0,
            "gas reached {:e} beyond a wall by t = {}",
            r.deepest, info.time
        );
    }
}

/// The 1D flow mirrored: inflow on the high side, outflow on the low side,
/// v = −1 (the other branch of every side-dependent step). Measured: max
/// |ρ − 1| 1.1e-13; 200 particles throughout.
#[test]
fn inflow_on_the_high_side_outflow_on_the_low_side_1d() {
    let text = uniform_flow_through(1, "outflow", "inflow", 200)
        .replace("velocity = [1.0]", "velocity = [-1.0]");
    assert_eq!(
        text.matches("velocity = [-1.0]").count(),
        2,
        "test bug: flow not reversed"
    );
    flow_through_case(&text, 1, 200, 1e-12, 1e-12);
}

/// The leapfrog through flow boundaries: a step that creates or removes
/// particles makes the next evaluate its rates afresh, so every particle is
/// still accounted for and the flow stays as uniform as with RK2.
#[test]
fn inflow_outflow_and_recycle_with_the_leapfrog_1d() {
    let kdk = "[scheme]\nintegrator = \"kdk\"\n";
    let text = uniform_flow_through(1, "inflow", "outflow", 200) + kdk;
    flow_through_case(&text, 1, 200, 1e-12, 1e-12);
    recycle_checks(&(uniform_flow(1, "recycle", 200) + kdk), 1, 200);
}
