//! Checkpoint and restart: a simulation saved at T and resumed from the
//! file continues bit for bit as the one that was not stopped — every
//! column of every row (boundary particles too), the time, the step count
//! and the counters — for each boundary kind, both integrators, a
//! viscosity and a conductivity switch, an external potential, and 1 or 2
//! threads. Damaged files and mismatched hosts are refused by name.

use sphgas::io::checkpoint::CheckpointFile;
use sphgas::{Error, Scene, Sim};
use std::path::Path;

fn scene(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/scenes")
        .join(name);
    Scene::from_file(&path).unwrap()
}

/// A 2D recycling flow (the seed's in = out boundary) carrying a denser
/// band through the recycle sides: particles are removed and created
/// every few steps.
const RECYCLE: &str = r#"
dimension = 2
t_end = 1.0
[domain]
lo = [0.0, 0.0]
hi = [1.0, 0.25]
[gas]
gamma = 1.4
[boundary.x]
low = "recycle"
high = "recycle"
inflow = { density = 1.0, pressure = 1.0, velocity = [1.0, 0.0] }
[boundary.y]
low = "periodic"
high = "periodic"
[[region]]
lo = [0.0, 0.0]
hi = [0.5, 0.25]
spacing = 0.025
density = 1.0
pressure = 1.0
velocity = [1.0, 0.0]
[[region]]
lo = [0.5, 0.0]
hi = [1.0, 0.25]
spacing = 0.025
density = 1.0
pressure = 1.5
velocity = [1.0, 0.0]
"#;

/// Run `scene` to `t`, save, run on to `2t`; resume the saved file and run
/// it to `2t` too: the two must agree bit for bit. Returns the steps taken
/// after the checkpoint (so a case can check it tested something).
fn resumed_equals_continued<const D: usize>(scene: &Scene, t: f64, threads: usize) -> u64 {
    let mut sim: Sim<D> = scene.build_sim().unwrap();
    sim.set_threads(threads).unwrap();
    sim.advance_to(t).unwrap();
    let file = sim.checkpoint("host text").unwrap();
    let bytes = file.to_bytes();
    let at = sim.steps();
    sim.advance_to(2.0 * t).unwrap();

    let file = CheckpointFile::from_bytes(&bytes, "memory").unwrap();
    let potential = scene.potential::<D>().unwrap();
    let external =
        potential.map(|p| Box::new(p) as Box<dyn sphgas::potential::ExternalAcceleration<D>>);
    let resumed = Sim::<D>::from_checkpoint(&file, external).unwrap();
    assert_eq!(resumed.host, "host text");
    let mut other = resumed.sim;
    other.set_threads(threads).unwrap();
    assert_eq!(other.time(), t);
    other.advance_to(2.0 * t).unwrap();

    assert_eq!(other.steps(), sim.steps());
    assert_eq!(other.time().to_bits(), sim.time().to_bits());
    assert_eq!(other.created_removed(), sim.created_removed());
    let (a, b) = (sim.particles(), other.particles());
    assert_eq!(a.len(), b.len());
    assert_eq!(a.id, b.id, "row order");
    assert_eq!(a.kind, b.kind);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let vbits = |v: &[sphgas::Vector<D>]| {
        v.iter()
            .flat_map(|x| x.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    assert_eq!(vbits(&a.position), vbits(&b.position), "position");
    assert_eq!(vbits(&a.velocity), vbits(&b.velocity), "velocity");
    for (name, x, y) in [
        ("mass", &a.mass, &b.mass),
        ("density", &a.density, &b.density),
        ("internal_energy", &a.internal_energy, &b.internal_energy),
        ("pressure", &a.pressure, &b.pressure),
        ("sound_speed", &a.sound_speed, &b.sound_speed),
        ("smoothing_length", &a.smoothing_length, &b.smoothing_length),
    ] {
        assert_eq!(bits(x), bits(y), "{name}");
    }
    assert_eq!(a.extra.len(), b.extra.len());
    for (x, y) in a.extra.iter().zip(&b.extra) {
        assert_eq!(bits(&x.values), bits(&y.values), "{}", x.spec.name);
    }
    assert_eq!(sim.totals(), other.totals());
    println!("{} steps after the checkpoint at t = {t}", sim.steps() - at);
    sim.steps() - at
}

#[test]
fn the_seed_tube_resumes_bit_for_bit_with_either_integrator() {
    let mut s = scene("sod_seed_1d.toml");
    s.set_particle_count(400).unwrap();
    for threads in [1, 2] {
        assert!(resumed_equals_continued::<1>(&s, 0.1, threads) > 20);
    }
    let mut paper = scene("sod_seed_1d_paper.toml");
    paper.set_particle_count(400).unwrap();
    assert!(resumed_equals_continued::<1>(&paper, 0.1, 2) > 20);
}

#[test]
fn switches_and_conductivity_resume_bit_for_bit() {
    let mut s = scene("sod_seed_1d.toml");
    s.set_particle_count(400).unwrap();
    s.override_scheme(
        "viscosity.switch = \"cullen_dehnen\"\nconductivity_switch = \"laplacian\"\nconductivity = 0.1",
    )
    .unwrap();
    assert!(resumed_equals_continued::<1>(&s, 0.1, 2) > 20);
    let mut m = scene("sod_seed_1d.toml");
    m.set_particle_count(400).unwrap();
    m.override_scheme("viscosity.switch = \"morris_monaghan\"\nviscosity.balsara = true\nformulation = \"pressure_energy\"")
        .unwrap();
    assert!(resumed_equals_continued::<1>(&m, 0.1, 1) > 20);
}

#[test]
fn walls_resume_bit_for_bit() {
    let mut monaghan = scene("walls_monaghan_1d.toml");
    monaghan.set_particle_count(300).unwrap();
    assert!(resumed_equals_continued::<1>(&monaghan, 0.3, 2) > 20);
    let mut strip = scene("sod_seed_2d.toml");
    strip.set_particle_count(3000).unwrap();
    for threads in [1, 2] {
        assert!(resumed_equals_continued::<2>(&strip, 0.03, threads) > 10);
    }
}

#[test]
fn flows_that_create_and_remove_particles_resume_bit_for_bit() {
    let recycle = Scene::from_toml(RECYCLE).unwrap();
    for threads in [1, 2] {
        assert!(resumed_equals_continued::<2>(&recycle, 0.1, threads) > 10);
    }
    let mut sim: Sim<2> = recycle.build_sim().unwrap();
    sim.advance_to(0.2).unwrap();
    assert!(
        sim.created_removed().0 > 20,
        "the test must cross the sides"
    );
    let mut through = scene("inflow_outflow_2d.toml");
    through.set_particle_count(800).unwrap();
    assert!(resumed_equals_continued::<2>(&through, 0.25, 2) > 10);
}

#[test]
fn the_disk_resumes_bit_for_bit_in_its_potential() {
    let mut disk = scene("galactic_disk.toml");
    disk.set_particle_count(2000).unwrap();
    for threads in [1, 2] {
        assert!(resumed_equals_continued::<2>(&disk, 3.0, threads) > 10);
    }
}

#[test]
fn a_checkpoint_is_refused_by_the_wrong_host() {
    let mut disk = scene("galactic_disk.toml");
    disk.set_particle_count(500).unwrap();
    let mut sim: Sim<2> = disk.build_sim().unwrap();
    sim.step().unwrap();
    let file = sim.checkpoint("").unwrap();
    let no_potential = Sim::<2>::from_checkpoint(&file, None).err().unwrap();
    assert!(
        no_potential
            .to_string()
            .contains("external acceleration: pass it again"),
        "{no_potential}"
    );
    let other_dimension = Sim::<1>::from_checkpoint(&file, None).err().unwrap();
    assert!(
        other_dimension
            .to_string()
            .contains("2D simulation, not 1D"),
        "{other_dimension}"
    );
    assert!(matches!(other_dimension, Error::Checkpoint { .. }));
}

#[test]
fn a_file_on_disk_round_trips_and_damage_is_named() {
    let mut s = scene("sod_seed_1d.toml");
    s.set_particle_count(200).unwrap();
    let mut sim: Sim<1> = s.build_sim().unwrap();
    sim.advance_to(0.05).unwrap();
    let dir = std::env::temp_dir().join(format!("sphgas-checkpoint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.ckpt");
    sim.save_checkpoint(&path, "scene").unwrap();
    let back = Sim::<1>::load_checkpoint(&path, None).unwrap();
    assert_eq!(back.sim.snapshot(), sim.snapshot());
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = Sim::<1>::load_checkpoint(&path, None)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("run.ckpt") && err.contains("truncated"),
        "{err}"
    );
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 1;
    std::fs::write(&path, &flipped).unwrap();
    let err = Sim::<1>::load_checkpoint(&path, None)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("corrupted"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The writer of a checkpoint is killed (SIGKILL) in the middle of
/// writing: the previous checkpoint at the path is intact, and what the
/// writer left is a partial temporary file beside it, never the target.
/// The writer is this test binary run again, writing a 1 GiB payload
/// through [`sphgas::io::write_atomic`].
#[test]
fn a_writer_killed_mid_write_leaves_the_previous_checkpoint_intact() {
    const CHILD: &str = "SPHGAS_TEST_KILLED_WRITER";
    if let Ok(path) = std::env::var(CHILD) {
        let huge = vec![7u8; 1 << 30];
        sphgas::io::write_atomic(Path::new(&path), &huge).unwrap();
        return;
    }
    let dir = std::env::temp_dir().join(format!("sphgas-killed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.ckpt");
    let mut s = scene("sod_seed_1d.toml");
    s.set_particle_count(200).unwrap();
    let mut sim: Sim<1> = s.build_sim().unwrap();
    sim.advance_to(0.02).unwrap();
    sim.save_checkpoint(&path, "previous").unwrap();
    let before = std::fs::read(&path).unwrap();

    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            &crate::common::test_path(
                module_path!(),
                "a_writer_killed_mid_write_leaves_the_previous_checkpoint_intact",
            ),
            "--test-threads",
            "1",
        ])
        .env(CHILD, &path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill once the temporary file has started to fill.
    let partial = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| {
                p.file_name()
                    .unwrap()
                    .to_string_lossy()
                    .starts_with(".run.ckpt.tmp")
            })
    };
    let mut seen = None;
    for _ in 0..4000 {
        if let Some(p) = partial() {
            if std::fs::metadata(&p).map_or(0, |m| m.len()) > 1 << 20 {
                seen = Some(p);
                break;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let tmp = seen.expect("the writer never started its temporary file");
    assert!(!status.success(), "the writer finished before the kill");
    let left = std::fs::metadata(&tmp).unwrap().len();
    println!(
        "killed mid-write: {} holds {left} of {} bytes",
        tmp.display(),
        1u64 << 30
    );
    assert!(left < 1 << 30, "the kill came after the write");
    assert_eq!(
        std::fs::read(&path).unwrap(),
        before,
        "the previous checkpoint changed"
    );
    let back = Sim::<1>::load_checkpoint(&path, None).unwrap();
    assert_eq!(back.host, "previous");
    assert_eq!(back.sim.snapshot(), sim.snapshot());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A one-part "distributed run": the partition trades nothing (every row
/// is its own), so the part steps as one process does; what it saves is
/// a few bytes the test checks come back.
struct Solo;

impl<const D: usize> sphgas::partition::Partition<D> for Solo {
    fn exchange(&mut self, _rows: sphgas::partition::Rows<'_, D>) -> sphgas::Result<()> {
        Ok(())
    }
    fn after_density(
        &mut self,
        _particles: &sphgas::particles::Particles<D>,
        _gas: usize,
    ) -> sphgas::Result<()> {
        Ok(())
    }
    fn timestep(
        &mut self,
        criteria: sphgas::hydro::TimestepCriteria,
        boundary: Option<f64>,
    ) -> sphgas::Result<(sphgas::hydro::TimestepCriteria, Option<f64>)> {
        Ok((criteria, boundary))
    }
    fn any(&mut self, flag: bool) -> sphgas::Result<bool> {
        Ok(flag)
    }
    fn save(&self) -> Vec<u8> {
        b"solo".to_vec()
    }
    fn abandon(&mut self, _error: &Error) {}
}

/// A part's checkpoint (`Sim::part_checkpoint`) holds its rows with the
/// `owned` column and its partition's bytes, resumes bit for bit through
/// `Sim::from_part_checkpoint` (which gives those bytes back), and is
/// refused as a whole simulation, as a whole one is refused as a part.
#[test]
fn a_part_of_a_distributed_run_resumes_bit_for_bit_and_only_as_a_part() {
    let scene = scene("sod_seed_1d.toml");
    let mut sim: Sim<1> = scene.build_sim().unwrap();
    sim.set_partition(Box::new(Solo)).unwrap();
    sim.advance_to(0.05).unwrap();
    assert!(sim.checkpoint("whole").is_err(), "a part is not a whole");
    let part = sim.part_checkpoint("part").unwrap();
    sim.advance_to(0.1).unwrap();

    let err = Sim::<1>::from_checkpoint(&part, None)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("one part of a distributed run"), "{err}");
    let mut given = Vec::new();
    let mut other = Sim::<1>::from_part_checkpoint(&part, None, |_, bytes| {
        given = bytes.to_vec();
        Ok(Box::new(Solo))
    })
    .unwrap()
    .sim;
    assert_eq!(given, b"solo");
    assert!(other.is_partitioned());
    other.advance_to(0.1).unwrap();
    assert_eq!(other.steps(), sim.steps());
    let (a, b) = (sim.snapshot(), other.snapshot());
    assert_eq!(
        format!("{a:?}"),
        format!("{b:?}"),
        "the part's gas, bit for bit"
    );
    assert_eq!(sim.totals(), other.totals());

    let mut whole: Sim<1> = scene.build_sim().unwrap();
    let file = whole.checkpoint("whole").unwrap();
    let err = Sim::<1>::from_part_checkpoint(&file, None, |_, _| Ok(Box::new(Solo)))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("a whole simulation"), "{err}");
}
