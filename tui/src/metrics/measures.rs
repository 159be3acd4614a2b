//! The error measures of a scene, for `bench` and `measure`: one definition
//! for our own runs and for a snapshot written by another code. A Riemann
//! problem is measured by its L1 errors ([`super::riemann`], as `run`'s
//! summary), the galactic disk by its profile and L_z drift
//! ([`super::disk`]), and a case of the hard-case suite by the case's own
//! measures (`sphgas::problem::suite`, as `sphgas suite`).

use super::disk::DiskReference;
use super::riemann;
use crate::failure::Failure;
use sphgas::problem::suite::{self, Case, CaseRun};
use sphgas::{IdealGas, L1Errors, RiemannReference, Scene, Snapshot, Totals};
use std::mem::discriminant;
use std::path::Path;

/// The suite's names of the three L1 errors of a Riemann case: the same
/// values as [`SceneReference::riemann`]'s, listed once under our names.
const SUITE_L1: [&str; 3] = ["L1(ρ)", "L1(p)", "L1(v)"];

/// What a scene is measured against: any, all or none of these.
pub struct SceneReference {
    /// `reference = "riemann"`: L1(rho), L1(p), L1(v).
    pub riemann: Option<RiemannReference>,
    /// A `[disk]`: the profile error, then the L_z drift.
    pub disk: Option<DiskReference>,
    /// The suite's case of the scene file's name, else the first case with
    /// the scene's `[problem]` kind: the case's measures, in its order.
    pub case: Option<&'static Case>,
}

/// The measures of one run, the plotted error first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measures {
    /// (name, value) in order.
    pub values: Vec<(String, f64)>,
    /// A Riemann scene's L1 errors (also the first three values).
    pub l1: Option<L1Errors>,
}

impl Measures {
    /// The plotted error: the first measure.
    pub fn error(&self) -> Option<(&str, f64)> {
        self.values.first().map(|(n, v)| (n.as_str(), *v))
    }
}

impl SceneReference {
    /// The references of `scene`, whose file is called `stem`.
    pub fn of(scene: &Scene, stem: &str) -> Result<SceneReference, Failure> {
        let case = suite::case(stem).or_else(|| {
            let kind = discriminant(scene.problem.as_ref()?);
            suite::cases().iter().find(|c| {
                Scene::from_toml(c.scene_text)
                    .ok()
                    .and_then(|s| s.problem)
                    .is_some_and(|p| discriminant(&p) == kind)
            })
        });
        Ok(SceneReference {
            riemann: riemann::exact_solution(scene)?,
            disk: DiskReference::of(scene),
            case,
        })
    }

    /// The measures read the states at the scene's output times (a case
    /// with output times, e.g. Kelvin–Helmholtz's growth rate): a final
    /// state alone cannot give them.
    pub fn needs_history(&self, scene: &Scene) -> bool {
        self.case.is_some() && scene.output_times.iter().any(|&t| t < scene.t_end)
    }

    /// The measures of `run` (its first snapshot is the state at t = 0, its
    /// last the state at the end; the states at the output times between
    /// when [`SceneReference::needs_history`]).
    pub fn measure(&self, run: &CaseRun) -> Result<Measures, Failure> {
        let mut m = Measures::default();
        let (start, end) = (&run.snapshots[0], run.last_snapshot());
        if let Some(reference) = &self.riemann {
            let e = riemann::l1(end, reference);
            m.values.extend([
                ("L1(rho)".to_string(), e.density),
                ("L1(p)".to_string(), e.pressure),
                ("L1(v)".to_string(), e.velocity),
            ]);
            m.l1 = Some(e);
        }
        if let Some(d) = &self.disk {
            let drift = d.totals(end).angular_momentum_drift(&d.totals(start));
            m.values.extend([
                ("Sigma profile".to_string(), d.profile_error(start, end)),
                ("L_z drift".to_string(), drift),
            ]);
        }
        if let Some(case) = self.case {
            let judgement = case.judge(std::slice::from_ref(run))?;
            for measure in judgement.measures {
                if m.l1.is_none() || !SUITE_L1.contains(&measure.name.as_str()) {
                    m.values.push((measure.name, measure.value));
                }
            }
        }
        Ok(m)
    }
}

/// Gas particles read from a CSV file with our snapshots' columns (any
/// subset `sphgas::io::read_particles` accepts: positions, `m`, `rho`, and
/// `e` or `p`), as the snapshot of `scene`'s gas at time `time`. Ids are the
/// row numbers from 0, p and c follow from ρ and e by the scene's gas law;
/// h is not read (NaN). An empty file is refused.
pub fn read_snapshot(scene: &Scene, path: &Path, time: f64) -> Result<Snapshot, Failure> {
    let gas: IdealGas = scene.gas()?;
    let table = sphgas::io::read_particles_file(path, scene.dimension, &gas)?;
    if table.is_empty() {
        return Err(Failure {
            message: format!("{}: no particles", path.display()),
            bad_input: true,
        });
    }
    let n = table.len();
    let pressure: Vec<f64> = (0..n)
        .map(|k| gas.pressure(table.density[k], table.internal_energy[k]))
        .collect();
    Ok(Snapshot {
        dimension: scene.dimension,
        time,
        id: (0..n as u64).collect(),
        sound_speed: (0..n)
            .map(|k| gas.sound_speed(table.density[k], pressure[k]))
            .collect(),
        pressure,
        position: table.position,
        velocity: table.velocity,
        density: table.density,
        internal_energy: table.internal_energy,
        mass: table.mass,
        smoothing_length: vec![f64::NAN; n],
        extra: Vec::new(),
    })
}

/// The conserved totals of a snapshot's gas: mass, momentum, kinetic and
/// internal energy (no wall or potential energy: a snapshot does not hold them).
pub fn totals_of(s: &Snapshot) -> Totals {
    let mut t = Totals::default();
    for k in 0..s.len() {
        let m = s.mass[k];
        let mut v2 = 0.0;
        for a in 0..s.dimension {
            t.momentum[a] += m * s.v(k, a);
            v2 += s.v(k, a) * s.v(k, a);
        }
        t.mass += m;
        t.kinetic_energy += 0.5 * m * v2;
        t.internal_energy += m * s.internal_energy[k];
    }
    t
}

/// A run made elsewhere, as the measures read it: our own initial state of
/// `scene` (built and prepared, not stepped) and `end`, the other code's
/// state at t_end, after `steps` steps.
pub fn foreign_run(
    scene: &Scene,
    end: Snapshot,
    steps: u64,
    threads: usize,
) -> Result<CaseRun, Failure> {
    let sim = crate::scene::build_sim(scene, threads)?;
    Ok(CaseRun {
        scene: scene.clone(),
        initial: sim.totals(),
        last: totals_of(&end),
        snapshots: vec![sim.snapshot(), end],
        steps,
        dt: Vec::new(),
        wall_seconds: f64::NAN,
        error: None,
    })
}

/// The files a folder of a run's states holds, in the layout `sphgas run
/// --output` writes: `snapshot_0000.csv` at t = 0, `snapshot_000k.csv` at
/// the scene's k-th output time before t_end, `final.csv` at t_end; with
/// each file's time.
pub fn history_files(scene: &Scene) -> Vec<(String, f64)> {
    let mut files = vec![("snapshot_0000.csv".to_string(), 0.0)];
    let outputs = scene.output_times.iter().filter(|&&t| t < scene.t_end);
    for (k, &t) in outputs.enumerate() {
        files.push((format!("snapshot_{:04}.csv", k + 1), t));
    }
    files.push(("final.csv".to_string(), scene.t_end));
    files
}

/// The names of [`history_files`], in order, for messages.
pub fn history_layout(scene: &Scene) -> String {
    let names: Vec<String> = history_files(scene).into_iter().map(|(n, _)| n).collect();
    names.join(", ")
}

/// A run made elsewhere, as the measures read it, from the folder `dir` of
/// its states at t = 0, at the scene's output times and at t_end
/// ([`history_files`]; each read as [`read_snapshot`]): the measures that
/// read a run's history (Kelvin–Helmholtz's growth, the free tube's
/// masses) take them from its own states, its own initial state included,
/// and its totals are its gas's ([`totals_of`]). A missing or bad file is
/// refused by name.
pub fn foreign_history(scene: &Scene, dir: &Path) -> Result<CaseRun, Failure> {
    let mut snapshots = Vec::new();
    for (name, time) in history_files(scene) {
        let path = dir.join(&name);
        if !path.is_file() {
            return Err(Failure {
                message: format!(
                    "{}: no {name}, the state at t = {time} (a folder of states holds {})",
                    dir.display(),
                    history_layout(scene)
                ),
                bad_input: true,
            });
        }
        snapshots.push(read_snapshot(scene, &path, time)?);
    }
    Ok(CaseRun {
        scene: scene.clone(),
        initial: totals_of(&snapshots[0]),
        last: totals_of(snapshots.last().expect("final.csv")),
        snapshots,
        steps: 0,
        dt: Vec::new(),
        wall_seconds: f64::NAN,
        error: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::tests::example;

    #[test]
    fn a_riemann_scene_is_measured_by_its_l1_and_a_hard_case_by_the_suite() {
        let tube = example("sod_seed_1d").load(Some(100), None).unwrap();
        let r = SceneReference::of(&tube, "sod_seed_1d").unwrap();
        assert!(r.riemann.is_some() && r.disk.is_none() && r.case.is_none());
        assert!(!r.needs_history(&tube));
        let toro = suite::case("toro_2")
            .unwrap()
            .scene(suite::Tier::Quick, None)
            .unwrap();
        let r = SceneReference::of(&toro, "toro_2").unwrap();
        assert_eq!(r.case.map(|c| c.name), Some("toro_2"));
        // Another file of a case's [problem] kind takes that case's measures.
        let gresho = example("gresho_2d").load(None, None).unwrap();
        let r = SceneReference::of(&gresho, "gresho_2d").unwrap();
        assert_eq!(r.case.map(|c| c.name), Some("gresho"));
        let kh = example("kelvin_helmholtz_2d").load(None, None).unwrap();
        let r = SceneReference::of(&kh, "kelvin_helmholtz_2d").unwrap();
        assert!(r.needs_history(&kh));
    }

    #[test]
    fn a_riemann_case_lists_its_l1_once_then_its_own_measures() {
        let case = suite::case("toro_2").unwrap();
        let mut scene = case.scene(suite::Tier::Quick, None).unwrap();
        scene.set_particle_count(100).unwrap();
        let reference = SceneReference::of(&scene, "toro_2").unwrap();
        let run = suite::run_scene(scene, Some(1)).unwrap();
        let m = reference.measure(&run).unwrap();
        let names: Vec<&str> = m.values.iter().map(|v| v.0.as_str()).collect();
        assert_eq!(names, ["L1(rho)", "L1(p)", "L1(v)", "centre ρ", "min e"]);
        // The suite's own values, for the same run.
        let judged = case.judge(std::slice::from_ref(&run)).unwrap().measures;
        assert_eq!(judged[0].name, SUITE_L1[0]);
        assert_eq!(m.values[0].1, judged[0].value);
        assert_eq!(m.values[4].1, judged[4].value);
        assert_eq!(m.error(), Some(("L1(rho)", m.l1.unwrap().density)));
    }

    #[test]
    fn our_own_final_state_read_back_gives_the_same_measures() {
        let scene = example("sod_seed_1d").load(Some(100), Some(0.05)).unwrap();
        let reference = SceneReference::of(&scene, "sod_seed_1d").unwrap();
        let mut sim = crate::scene::build_sim(&scene, 1).unwrap();
        let start = sim.snapshot();
        sim.advance_to(scene.t_end).unwrap();
        let end = sim.snapshot();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("final.csv");
        let from = crate::formats::provenance("sod_seed_1d", sim.as_ref()).provenance;
        sphgas::io::write_csv_file(&path, &end, &from).unwrap();
        let read = read_snapshot(&scene, &path, scene.t_end).unwrap();
        assert_eq!(read.position, end.position);
        assert_eq!(read.pressure, end.pressure);
        let ours = CaseRun {
            scene: scene.clone(),
            snapshots: vec![start, end],
            steps: sim.steps(),
            dt: Vec::new(),
            initial: Totals::default(),
            last: sim.totals(),
            wall_seconds: 0.0,
            error: None,
        };
        let theirs = foreign_run(&scene, read, sim.steps(), 1).unwrap();
        let (a, b) = (
            reference.measure(&ours).unwrap(),
            reference.measure(&theirs).unwrap(),
        );
        assert_eq!(a, b);
        assert_eq!(a.error().map(|e| e.0), Some("L1(rho)"));
        assert!(a.error().unwrap().1 > 0.0);
        let t = totals_of(&theirs.snapshots[1]);
        assert!((t.mass - ours.last.mass).abs() < 1e-12, "{t:?}");
        assert!((t.energy() - ours.last.energy()).abs() < 1e-12 * t.energy());
    }
}
