//! Memory (issue 14): a scene, or particles added, that need more memory
//! than there is give `Error::OutOfMemory` naming what needed how much —
//! never an abort (`memory allocation of … failed`, exit 134) — and leave
//! the simulation as it was; `Scene::memory_estimate` against the real peak.
//!
//! The limits are on the address space (`setrlimit(RLIMIT_AS)`), so each
//! case runs in a child process: this test binary again, running the one
//! test with `SPHGAS_MEMORY_CHILD` set, which sets its own limit from what
//! it measures (`VmPeak` of /proc/self/status: the binary's mappings, the
//! test harness's and rayon's threads with their stacks and malloc arenas)
//! plus a margin, and reports on stdout. The parent checks the child's exit
//! code: 0 when the child's checks held; an abort would be 134 (SIGABRT).

use sphgas::particles::Particles;
use sphgas::{Error, Scene};
use std::process::{Command, Output};

const CHILD: &str = "SPHGAS_MEMORY_CHILD";

fn is_child() -> bool {
    std::env::var_os(CHILD).is_some()
}

/// Run the test `name` of this module in a child process (see the module doc).
fn in_child(name: &str) -> Output {
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            &crate::common::test_path(module_path!(), name),
            "--exact",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, "1")
        .output()
        .unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    eprintln!(
        "--- child {name}: {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
        out.status,
        text(&out.stdout),
        text(&out.stderr)
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "the child failed (134 or a signal: it aborted)"
    );
    out
}

/// A field of /proc/self/status in bytes (`VmPeak`, `VmHWM`, `VmRSS`, …).
fn status_bytes(field: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status
        .lines()
        .find(|l| l.starts_with(&format!("{field}:")))
        .unwrap_or_else(|| panic!("no {field} in /proc/self/status"));
    let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kb * 1024
}

/// Limit this process's address space to `bytes` (the soft limit; the hard
/// one stays, so a test may raise it again).
fn limit_address_space(bytes: u64) {
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: plain system calls on a local struct.
    unsafe {
        assert_eq!(libc::getrlimit(libc::RLIMIT_AS, &mut limit), 0);
        limit.rlim_cur = bytes as libc::rlim_t;
        assert_eq!(libc::setrlimit(libc::RLIMIT_AS, &limit), 0);
    }
}

fn unlimit_address_space() {
    limit_address_space(libc::RLIM_INFINITY);
}

/// A 3D periodic box of gas at rest on a cubic lattice of `spacing`.
fn box_3d(spacing: f64) -> Scene {
    Scene::from_toml(&format!(
        r#"
        name = "box"
        dimension = 3
        t_end = 1.0
        [domain]
        lo = [0.0, 0.0, 0.0]
        hi = [1.0, 1.0, 1.0]
        [gas]
        gamma = 1.4
        [boundary.x]
        low = "periodic"
        high = "periodic"
        [boundary.y]
        low = "periodic"
        high = "periodic"
        [boundary.z]
        low = "periodic"
        high = "periodic"
        [[region]]
        lo = [0.0, 0.0, 0.0]
        hi = [1.0, 1.0, 1.0]
        spacing = {spacing}
        density = 1.0
        pressure = 1.0
        jitter = 0.1
        "#
    ))
    .unwrap()
}

/// The issue's case: a 3D region of spacing 0.0015 (296 million particles,
/// 546 GB estimated) under an 8 GB limit on the address space, where it
/// used to end in `memory allocation of 3221225472 bytes failed`. 8 GB is
/// the issue's limit; the child's own baseline (VmPeak) is 0.16 GB
/// (measured), so the first columns are granted and a later one is
/// refused: the reservation gives back what it had taken.
#[test]
fn a_scene_larger_than_the_memory_is_refused_with_what_it_needs() {
    if !is_child() {
        let out = in_child("a_scene_larger_than_the_memory_is_refused_with_what_it_needs");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("refused: out of memory: "), "{stdout}");
        return;
    }
    let scene = box_3d(0.0015);
    let estimate = scene.memory_estimate().unwrap();
    assert!(estimate.gas > 290_000_000, "{estimate:?}");
    let baseline = status_bytes("VmPeak");
    println!("baseline VmPeak {baseline} B; estimate {estimate:?}");
    assert!(
        baseline < 2 << 30,
        "a baseline of {baseline} B leaves no room"
    );
    limit_address_space(8 << 30);
    match scene.build() {
        Err(e @ Error::OutOfMemory { .. }) => {
            let Error::OutOfMemory {
                bytes, particles, ..
            } = &e
            else {
                unreachable!()
            };
            println!("refused: {e}");
            // The estimate, refused before a particle was made.
            assert_eq!(*bytes, estimate.bytes, "{e}");
            assert_eq!(*particles as usize, estimate.particles(), "{e}");
            assert!(e.to_string().contains(" GB ("), "{e}");
            assert!(e.to_string().contains("particles × "), "{e}");
        }
        Err(e) => panic!("expected out of memory, got {e}"),
        Ok(sim) => panic!("built {} particles under 8 GB", sim.gas_count()),
    }
    // The memory it took is back: a small scene still builds and steps.
    let mut small = box_3d(0.1).build().unwrap();
    small.prepare().unwrap();
    small.step().unwrap();
}

/// The estimate against the peak resident memory of a run: 3D, 125 000
/// particles (the jittered lattice of spacing 0.02), prepared and stepped.
/// The child measures VmHWM before building and after the steps. Measured:
/// 230 MB estimated, 236 MB peak (ratio 0.97; the lists' stride 100
/// expected, about 103 built).
#[test]
fn the_estimate_is_close_to_the_peak_of_a_run() {
    if !is_child() {
        let out = in_child("the_estimate_is_close_to_the_peak_of_a_run");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("estimate "), "{stdout}");
        return;
    }
    let scene = box_3d(0.02);
    let estimate = scene.memory_estimate().unwrap();
    let before = status_bytes("VmHWM");
    let mut sim = scene.build_sim::<3>().unwrap();
    sim.prepare().unwrap();
    for _ in 0..4 {
        sim.step().unwrap();
    }
    let peak = status_bytes("VmHWM") - before;
    let ratio = estimate.bytes as f64 / peak as f64;
    let rows = sim.particles().len();
    println!(
        "estimate {} B for {} particles (stride {}), peak {} B: ratio {ratio:.3}; \
         the buffers at the lists' stride after the steps: {} B",
        estimate.bytes,
        estimate.particles(),
        estimate.stride,
        peak,
        sim.memory_for(rows, 0)
    );
    assert_eq!(estimate.particles(), 125_000);
    assert!((0.9..1.1).contains(&ratio), "estimate / peak = {ratio}");
}

/// Particles added to a running simulation beyond the memory: refused by
/// name, none added, the simulation steps on; with the limit lifted, the
/// same call succeeds. The limit: the child's VmPeak after the small
/// simulation stepped, plus 64 MB, against the 1.8 GB that a million more
/// 3D particles need.
#[test]
fn particles_beyond_the_memory_are_refused_and_the_simulation_steps_on() {
    if !is_child() {
        let out = in_child("particles_beyond_the_memory_are_refused_and_the_simulation_steps_on");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("refused: out of memory: "), "{stdout}");
        return;
    }
    let mut sim = box_3d(0.1).build_sim::<3>().unwrap();
    sim.prepare().unwrap();
    sim.step().unwrap();
    let (count, time) = (sim.gas_count(), sim.time());
    let before = sim.snapshot();
    limit_address_space(status_bytes("VmPeak") + (64 << 20));
    let more = 1_000_000;
    match sim.reserve(more) {
        Err(e @ Error::OutOfMemory { .. }) => println!("refused: {e}"),
        other => panic!("expected out of memory, got {other:?}"),
    }
    assert_eq!(sim.gas_count(), count);
    assert_eq!(sim.time(), time);
    assert_eq!(sim.snapshot(), before);
    sim.step().unwrap();
    unlimit_address_space();
    sim.reserve(more).unwrap();
}

/// Noh's implosion in 2D with h fixed (RK2): the gas piles up at the
/// centre to 16 times its density, so the neighbour lists there grow step
/// by step and the pair lists must widen in the middle of a step (after
/// the predictor). 200 × 200 particles.
fn noh_fixed_h() -> Scene {
    Scene::from_toml(
        r#"
        name = "Noh 2D, fixed h"
        dimension = 2
        t_end = 0.6
        [domain]
        lo = [-0.9, -0.9]
        hi = [0.9, 0.9]
        [gas]
        gamma = 1.6666666666666667
        [scheme]
        smoothing = "fixed"
        integrator = "rk2"
        [boundary.x]
        low = "free"
        high = "free"
        [boundary.y]
        low = "free"
        high = "free"
        [[region]]
        lo = [-0.9, -0.9]
        hi = [0.9, 0.9]
        spacing = 0.009
        density = 1.0
        pressure = 1e-6
        [problem]
        kind = "noh"
        speed = 1.0
        "#,
    )
    .unwrap()
}

/// Room above the address space in use that the steps get: they need no
/// more once their buffers are grown, so what they allocate meanwhile
/// (rayon's jobs, the error's text) is small; the pair lists of the Noh
/// test outgrow it within a few steps.
const STEP_MARGIN: u64 = 16 << 20;

/// Every column of `a` and `b` equal, bit for bit.
fn same_rows<const D: usize>(a: &Particles<D>, b: &Particles<D>) -> bool {
    a.id == b.id
        && a.kind == b.kind
        && a.position == b.position
        && a.velocity == b.velocity
        && a.mass == b.mass
        && a.density == b.density
        && a.internal_energy == b.internal_energy
        && a.pressure == b.pressure
        && a.sound_speed == b.sound_speed
        && a.smoothing_length == b.smoothing_length
        && a.extra == b.extra
}

/// A step that cannot get the memory for wider pair lists returns
/// OutOfMemory naming the pair lists, and the simulation holds the state
/// after the last good step, row for row; with the memory back, it goes on
/// exactly as a run that never lacked it. Measured: refused in step 31,
/// the lists at 223 neighbours a particle needing 36 MB, against the
/// 16 MB margin.
#[test]
fn a_step_that_cannot_widen_its_lists_keeps_the_last_good_state() {
    if !is_child() {
        let out = in_child("a_step_that_cannot_widen_its_lists_keeps_the_last_good_state");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("refused in step "), "{stdout}");
        return;
    }
    let mut sim = noh_fixed_h().build_sim::<2>().unwrap();
    sim.prepare().unwrap();
    sim.step().unwrap();
    // Room for the last good state, taken before the limit.
    let mut good = sim.particles().clone();
    let size = status_bytes("VmSize");
    limit_address_space(size + STEP_MARGIN);
    let (e, time, steps) = loop {
        good.clone_from(sim.particles());
        let (time, steps) = (sim.time(), sim.steps());
        match sim.step() {
            Ok(_) => assert!(steps < 200, "200 steps under the limit"),
            Err(e) => break (e, time, steps),
        }
    };
    unlimit_address_space();
    println!(
        "refused in step {} (t = {time}) under VmSize {size} B + {STEP_MARGIN} B: {e}",
        steps + 1
    );
    assert!(
        e.to_string().starts_with("out of memory: the pair lists ("),
        "{e}"
    );
    assert!(steps >= 2, "the first steps under the limit need no memory");
    assert_eq!(sim.time(), time);
    assert_eq!(sim.steps(), steps);
    assert!(same_rows(sim.particles(), &good), "the state moved");

    // With the memory, on as if nothing had happened.
    sim.step().unwrap();
    let mut reference = noh_fixed_h().build_sim::<2>().unwrap();
    for _ in 0..=steps {
        reference.step().unwrap();
    }
    assert_eq!(reference.steps(), sim.steps());
    assert_eq!(reference.snapshot(), sim.snapshot());
}

/// The particles of every example scene: the estimate's gas is what the
/// scene builds (a disk: within 1 %), its boundary particles within 10 %
/// of what preparing creates (see the printed table).
#[test]
fn the_estimate_counts_the_particles_of_the_example_scenes() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 8, "{paths:?}");
    for path in paths {
        let scene = Scene::from_file(&path).unwrap();
        let estimate = scene.memory_estimate().unwrap();
        let mut sim = scene.build().unwrap();
        sim.prepare().unwrap();
        let (gas, walls) = (sim.gas_count(), sim.wall_count());
        let name = path.file_name().unwrap().to_string_lossy();
        println!(
            "{name:30} gas {gas:6} (estimate {:6}), boundary {walls:5} (estimate {:5}), {} B",
            estimate.gas, estimate.boundary, estimate.bytes
        );
        if scene.disk.is_none() {
            assert_eq!(estimate.gas, gas, "{name}");
        } else {
            // The disk's rings hold about the particles asked for.
            assert!(estimate.gas.abs_diff(gas) * 100 <= gas, "{name}");
        }
        let off = estimate.boundary.abs_diff(walls) as f64;
        assert!(
            off <= 0.1 * walls.max(100) as f64,
            "{name}: {} boundary particles estimated, {walls} created",
            estimate.boundary
        );
    }
}
