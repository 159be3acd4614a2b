//! Initial conditions: the problem set-ups (Gresho–Chan vortex,
//! Kelvin–Helmholtz shear layers, the square) produce their profiles and
//! their measures start where they should; each runs a few steps
//! conserving mass and energy.

use crate::common;

use sphgas::exact::ShearLayer;
use sphgas::problem::kelvin_helmholtz::growth_rate;
use sphgas::problem::Square;
use sphgas::{Error, Scene, Simulation, Snapshot};

const GRESHO: &str = include_str!("../examples/scenes/gresho_2d.toml");
const KH: &str = include_str!("../examples/scenes/kelvin_helmholtz_2d.toml");
const SQUARE: &str = include_str!("../examples/scenes/square_2d.toml");

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from:?} not in the scene");
    text.replace(from, to)
}

/// The scene's error key and reason.
fn scene_error(text: &str) -> (String, String) {
    let err = Scene::from_toml(text)
        .and_then(|s| s.build().map(drop))
        .expect_err("the scene is refused");
    match err {
        Error::Scene { key, reason } => (key, reason),
        e => panic!("not a scene error: {e}"),
    }
}

/// The state after `prepare` (SPH density, pressure from it).
fn prepared(scene: &Scene) -> (Box<dyn Simulation>, Snapshot) {
    let mut sim = scene.build().unwrap();
    sim.prepare().unwrap();
    let s = sim.snapshot();
    (sim, s)
}

/// Run a few steps; the relative change of mass and of energy.
fn drift(sim: &mut Box<dyn Simulation>, steps: usize) -> (f64, f64) {
    let start = sim.totals();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let end = sim.totals();
    (
        (end.mass - start.mass).abs() / start.mass,
        (end.energy() - start.energy()).abs() / start.energy(),
    )
}

/// The Kelvin–Helmholtz scene with light spacing 1/`light` and dense
/// 1/`dense` (2 dense² ≈ light² for one mass).
fn kh_scene(light: u32, dense: u32) -> Scene {
    Scene::from_toml(&kh_text(light, dense)).unwrap()
}

/// The cubic spline in place of the 2D default: the set-up's densities on
/// its lattices are then exact to round-off (the quintic spline's sums on
/// two lattices of different spacing differ by about 1e-4), so the checks
/// of the set-up stay sharp.
fn with_cubic_spline(text: String) -> Scene {
    Scene::from_toml(&format!("{text}\n[scheme]\nkernel = \"cubic_spline\"\n")).unwrap()
}

fn kh_text(light: u32, dense: u32) -> String {
    KH.replace(
        "spacing = 0.007142857142857143",
        &format!("spacing = {}", 1.0 / light as f64),
    )
    .replace(
        "spacing = 0.005050505050505051",
        &format!("spacing = {}", 1.0 / dense as f64),
    )
}

#[test]
fn the_gresho_vortex_starts_on_its_exact_profile() {
    let scene = common::scene(GRESHO, Some(1600));
    let reference = scene.gresho().unwrap().unwrap();
    let (_, s) = prepared(&scene);
    assert_eq!(s.len(), 1600);
    let l1 = reference.l1_rotation_speed(&s);
    assert!(l1 < 1e-15, "L1(v_phi) = {l1}");
    // p from the SPH density of the lattice: close to the profile.
    let l1p = reference.l1_pressure(&s);
    println!("gresho t = 0: L1(v_phi) = {l1:e}, L1(p) = {l1p:e}");
    assert!(l1p < 5e-4, "L1(p) = {l1p}, measured 3.0e-4");
    let profile = reference.rotation_profile(&s, 0.5, 10);
    for bin in &profile {
        assert!((bin.mean.unwrap() - bin.exact).abs() < 0.05, "{bin:?}");
    }
}

#[test]
fn the_gresho_vortex_scales_with_its_keys_and_refuses_1d() {
    let scene = Scene::from_toml(&edit(
        &edit(GRESHO, "peak_velocity = 1.0", "peak_velocity = 0.5"),
        "central_pressure = 5.0",
        "central_pressure = 1.0\ncentre = [0.1, 0.0]",
    ))
    .unwrap();
    let reference = scene.gresho().unwrap().unwrap();
    assert_eq!(reference.centre, [0.1, 0.0]);
    assert!((reference.vortex.velocity(0.2) - 0.5).abs() < 1e-15);
    assert!((reference.vortex.pressure(0.2) - 1.125).abs() < 1e-15);
    for (from, to, key) in [
        (
            "peak_velocity = 1.0",
            "peak_velocity = 0.0",
            "problem.peak_velocity",
        ),
        (
            "central_pressure = 5.0",
            "central_pressure = -1.0",
            "problem.central_pressure",
        ),
        ("# centre = [0.0, 0.0]", "centre = [0.0]", "problem.centre"),
        (
            "kind = \"gresho\"",
            "kind = \"gresho\"\nspeed = 1.0",
            "problem",
        ),
    ] {
        let (got, reason) = scene_error(&edit(GRESHO, from, to));
        assert!(got.contains(key), "{to}: {got} ({reason})");
    }
    let one_d = "dimension = 1\nt_end = 0.1\n[domain]\nlo = [-0.5]\nhi = [0.5]\n[gas]\ngamma = 1.4\n\
                 [boundary.x]\nlow = \"periodic\"\nhigh = \"periodic\"\n[[region]]\nlo = [-0.5]\nhi = [0.5]\n\
                 particles = 100\ndensity = 1.0\npressure = 1.0\n[problem]\nkind = \"gresho\"\n";
    let (key, reason) = scene_error(one_d);
    assert_eq!(key, "problem.kind", "{reason}");
    assert!(reason.contains("2D or 3D"), "{reason}");
}

#[test]
fn the_gresho_vortex_runs_a_few_steps_conserving_mass_and_energy() {
    let scene = common::scene(GRESHO, Some(400));
    let (mut sim, _) = prepared(&scene);
    let (mass, energy) = drift(&mut sim, 20);
    let reference = scene.gresho().unwrap().unwrap();
    let l1 = reference.l1_rotation_speed(&sim.snapshot());
    println!(
        "gresho 400, 20 steps to t = {}: mass {mass:e}, energy {energy:e}, L1(v_phi) {l1:e}",
        sim.time()
    );
    assert_eq!(mass, 0.0);
    assert!(energy < 1e-7, "{energy}, measured 1.9e-8");
}

#[test]
fn the_shear_layers_have_their_density_ratio_and_seeded_amplitude() {
    let scene = with_cubic_spline(kh_text(48, 68));
    let kh = scene.kelvin_helmholtz().unwrap().unwrap();
    let (_, s) = prepared(&scene);
    assert_eq!(s.len(), 48 * 12 * 2 + 68 * 34);
    let masses = s
        .mass
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &m| (a.min(m), b.max(m)));
    println!("kh masses {:e} .. {:e}", masses.0, masses.1);
    assert!(masses.1 / masses.0 - 1.0 < 4e-3, "one mass to 0.35 %");
    // The mean SPH density away from the interfaces.
    let mean = |band: (f64, f64)| {
        let rows: Vec<f64> = (0..s.len())
            .filter(|&k| (band.0..band.1).contains(&s.x(k, 1)))
            .map(|k| s.density[k])
            .collect();
        rows.iter().sum::<f64>() / rows.len() as f64
    };
    let (light, dense) = (mean((0.05, 0.2)), mean((0.35, 0.65)));
    let ratio = dense / light;
    let amplitude = kh.mode_amplitude(&s);
    println!("kh t = 0: light {light}, dense {dense}, ratio {ratio}, amplitude {amplitude:e}");
    assert!((ratio - 2.0).abs() < 1e-9, "{ratio}, measured 2 - 3e-14");
    assert!(
        (amplitude - 0.01).abs() < 1e-9,
        "{amplitude}, measured 0.01 - 2.9e-11"
    );
    let layer = scene.shear_layer().unwrap().unwrap();
    assert_eq!(layer.densities, [1.0, 2.0]);
    assert!((layer.growth_rate() - 4.0 * std::f64::consts::PI * 2f64.sqrt() / 3.0).abs() < 1e-12);
    // The flow: +0.5 in the layers, -0.5 in the stripe.
    let vx_at = |y0: f64| {
        let k = (0..s.len())
            .min_by(|&a, &b| (s.x(a, 1) - y0).abs().total_cmp(&(s.x(b, 1) - y0).abs()))
            .unwrap();
        s.v(k, 0)
    };
    assert!((vx_at(0.1) - 0.5).abs() < 1e-3 && (vx_at(0.5) + 0.5).abs() < 1e-3);
}

#[test]
fn bad_shear_layer_keys_are_named() {
    for (from, to, key) in [
        (
            "shear_velocity = 1.0",
            "shear_velocity = -1.0",
            "problem.shear_velocity",
        ),
        ("smoothing = 0.025", "smoothing = 0.0", "problem.smoothing"),
        ("amplitude = 0.01", "amplitude = -0.01", "problem.amplitude"),
        ("mode = 2", "mode = 0", "problem.mode"),
        ("mode = 2", "mode = 1.5", "problem"),
        ("mode = 2", "mode = 2\ndensity_ratio = 2.0", "problem"),
        (
            "pressure = 2.5\n\n[[region]]                      # the light layer above",
            "pressure = 2.0\n\n[[region]]",
            "region[1].pressure",
        ),
    ] {
        let text = edit(KH, from, to);
        let (got, reason) = scene_error(&text);
        assert!(got.contains(key), "{to}: {got} ({reason})");
    }
}

#[test]
fn the_shear_layers_and_the_square_need_2d() {
    for (dimension, kind) in [(3, "kelvin_helmholtz"), (1, "square"), (3, "square")] {
        let axes = ["x", "y", "z"];
        let ones = vec!["1.0"; dimension].join(", ");
        let zeros = vec!["0.0"; dimension].join(", ");
        let mut text = format!(
            "dimension = {dimension}\nt_end = 0.1\n[domain]\nlo = [{zeros}]\nhi = [{ones}]\n[gas]\ngamma = 1.4\n"
        );
        for a in &axes[..dimension] {
            text += &format!("[boundary.{a}]\nlow = \"periodic\"\nhigh = \"periodic\"\n");
        }
        text += &format!(
            "[[region]]\nlo = [{zeros}]\nhi = [{ones}]\nspacing = 0.25\ndensity = 1.0\npressure = 1.0\n\
             [problem]\nkind = \"{kind}\"\n"
        );
        let (key, reason) = scene_error(&text);
        assert_eq!(key, "problem.kind", "{reason}");
        assert!(reason.contains("a 2D problem"), "{reason}");
    }
}

#[test]
fn the_shear_layers_run_a_few_steps_conserving_mass_and_energy() {
    let scene = kh_scene(24, 34);
    let kh = scene.kelvin_helmholtz().unwrap().unwrap();
    let (mut sim, s0) = prepared(&scene);
    let a0 = kh.mode_amplitude(&s0);
    let (mass, energy) = drift(&mut sim, 20);
    let a1 = kh.mode_amplitude(&sim.snapshot());
    println!(
        "kh 866, 20 steps to t = {}: mass {mass:e}, energy {energy:e}, amplitude {a0:e} -> {a1:e}",
        sim.time()
    );
    // The rows are reordered by cell, so the same masses can sum to a
    // different last bit (measured 1.5e-16 with the quintic spline).
    assert!(mass.abs() < 1e-15, "{mass}");
    assert!(energy < 5e-6, "{energy}, measured 2.2e-14");
    // The fit of a seeded exponential.
    let times = [0.0, 0.1, 0.2];
    let rate = ShearLayer::new([1.0, 2.0], 1.0, kh.wavenumber())
        .unwrap()
        .growth_rate();
    let amps: Vec<f64> = times.iter().map(|&t: &f64| a0 * (rate * t).exp()).collect();
    assert!((growth_rate(&times, &amps).unwrap() - rate).abs() < 1e-12);
}

#[test]
fn the_square_starts_in_pressure_equilibrium() {
    let text = SQUARE
        .replace("spacing = 0.00390625", "spacing = 0.015625")
        .replace("spacing = 0.0078125", "spacing = 0.03125");
    let scene = with_cubic_spline(text);
    let square = scene.square().unwrap().unwrap();
    assert_eq!(
        (square.lo, square.hi, square.densities),
        ([0.25, 0.25], [0.75, 0.75], [4.0, 1.0])
    );
    // The set-up: p = 2.5 on every particle.
    let sim = scene.build_sim::<2>().unwrap();
    let p = sim.particles();
    let eos = scene.gas().unwrap();
    for i in 0..sim.gas_count() {
        assert!((eos.pressure(p.density[i], p.internal_energy[i]) - 2.5).abs() < 1e-14);
    }
    assert_eq!(sim.gas_count(), 32 * 32 + 768);
    // SPH smooths the density over the contact: p there is off.
    let (_, s) = prepared(&scene);
    let scatter = Square::pressure_scatter(&s);
    let inside = square.inside_fraction(&s, &s);
    let area = square.dense_area(&s);
    println!("square t = 0: p scatter {scatter:e}, inside {inside}, dense area {area}");
    assert_eq!(inside, 1.0);
    assert!(
        (scatter - 0.126).abs() < 0.005,
        "{scatter}, measured 0.1264"
    );
    assert!((area - 1.030).abs() < 0.005, "{area}, measured 1.0296");
}

#[test]
fn the_square_runs_a_few_steps_carried_along() {
    let text = SQUARE
        .replace("spacing = 0.00390625", "spacing = 0.03125")
        .replace("spacing = 0.0078125", "spacing = 0.0625")
        .replace("# velocity = [1.0, 0.0]", "velocity = [1.0, 0.5]");
    let scene = with_cubic_spline(text);
    let square = scene.square().unwrap().unwrap();
    assert_eq!(square.velocity, [1.0, 0.5]);
    let (mut sim, s0) = prepared(&scene);
    let (mass, energy) = drift(&mut sim, 20);
    let s = sim.snapshot();
    let inside = square.inside_fraction(&s0, &s);
    println!("square 448, 20 steps to t = {}: mass {mass:e}, energy {energy:e}, inside {inside}, scatter {:e}", sim.time(), Square::pressure_scatter(&s));
    assert_eq!(mass, 0.0);
    assert!(energy < 2e-5, "{energy}, measured 5.8e-6");
    assert_eq!(
        inside, 1.0,
        "20 steps move no particle out of the carried square"
    );
    let (key, _) = scene_error(&edit(
        SQUARE,
        "pressure = 2.5\n\n[[region]]                      # below",
        "pressure = 3.0\n\n[[region]]",
    ));
    assert_eq!(key, "region[1].pressure");
    let (key, _) = scene_error(&edit(SQUARE, "# velocity = [1.0, 0.0]", "velocity = [1.0]"));
    assert_eq!(key, "problem.velocity");
}

#[test]
fn the_example_scenes_have_the_particles_their_comments_give() {
    for (text, n) in [
        (GRESHO, 10_000),
        (KH, 9_800 + 19_602),
        (SQUARE, 16_384 + 12_288),
    ] {
        assert_eq!(Scene::from_toml(text).unwrap().gas_particle_count(), n);
    }
    let kh = Scene::from_toml(KH).unwrap();
    let layer = kh.shear_layer().unwrap().unwrap();
    assert!(
        (layer.growth_time() - 0.1688).abs() < 1e-4,
        "as the comment says"
    );
}

/// A fresh folder under the test's temporary directory.
fn folder(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The Gresho scene's box and boundaries with the gas from `initial`.
fn from_file_scene(initial: &str) -> String {
    let head = &GRESHO[..GRESHO.find("[[region]]").unwrap()];
    format!("{head}[initial]\nfile = \"{initial}\"\n")
}

#[test]
fn a_snapshot_read_back_as_initial_conditions_is_the_same_gas() {
    let dir = folder("round_trip");
    let scene = common::scene(GRESHO, Some(400));
    let (sim0, s0) = prepared(&scene);
    // With the comment line a run writes (scene, scheme, revision).
    let from = sphgas::io::Provenance {
        scene: "Gresho, 400".into(),
        scheme: sim0.scheme_toml(),
        revision: "test".into(),
    };
    sphgas::io::write_csv_file(&dir.join("ics.csv"), &s0, &from).unwrap();
    let text = std::fs::read_to_string(dir.join("ics.csv")).unwrap();
    assert!(text.starts_with("# sphgas snapshot: t = 0.0, scene = \"Gresho, 400\""));
    std::fs::write(dir.join("scene.toml"), from_file_scene("ics.csv")).unwrap();
    let again = Scene::from_file(&dir.join("scene.toml")).unwrap();
    assert_eq!(again.gas_particle_count(), 400);
    assert_eq!(again.initial_path().unwrap(), dir.join("ics.csv"));
    let sim = again.build_sim::<2>().unwrap();
    let s1 = sim.snapshot();
    assert_eq!(s1.id, s0.id, "new ids in row order");
    assert_eq!(s1.position, s0.position);
    assert_eq!(s1.velocity, s0.velocity);
    assert_eq!(s1.mass, s0.mass);
    assert_eq!(s1.density, s0.density);
    assert_eq!(s1.internal_energy, s0.internal_energy);
    // Prepared again: the SPH density of the same particles, to the
    // tolerance of the adaptive h iteration, which starts from another h
    // (η (m/ρ)^(1/D) with ρ the SPH density instead of the lattice's).
    let (_, s2) = prepared(&again);
    let worst = (0..s2.len())
        .map(|k| (s2.density[k] - s0.density[k]).abs() / s0.density[k])
        .fold(0.0, f64::max);
    println!("round trip: prepared density differs by {worst:e} at most");
    assert!(worst < 2e-6, "{worst}, measured 5.6e-7");
    let l1 = again.gresho().unwrap();
    assert!(l1.is_none(), "no problem: the vortex came with the file");
}

#[test]
fn an_hdf5_snapshot_read_back_as_initial_conditions_is_the_same_gas() {
    let dir = folder("round_trip_hdf5");
    let scene = common::scene(GRESHO, Some(400));
    let (sim, s0) = prepared(&scene);
    let info = sim.snapshot_info(Default::default());
    sphgas::io::write_hdf5_file(&dir.join("ics.hdf5"), &s0, &info).unwrap();
    std::fs::write(dir.join("scene.toml"), from_file_scene("ics.hdf5")).unwrap();
    let again = Scene::from_file(&dir.join("scene.toml")).unwrap();
    assert_eq!(again.gas_particle_count(), 400);
    let s1 = again.build_sim::<2>().unwrap().snapshot();
    assert_eq!(s1.id, s0.id, "new ids in row order");
    assert_eq!(s1.position, s0.position);
    assert_eq!(s1.velocity, s0.velocity);
    assert_eq!(s1.mass, s0.mass);
    assert_eq!(s1.density, s0.density);
    assert_eq!(s1.internal_energy, s0.internal_energy);
    // A bad value is named by its dataset and row, under initial.file; so
    // is a file of another dimension.
    let mut bad = s0.clone();
    bad.mass[6] = f64::NAN;
    sphgas::io::write_hdf5_file(&dir.join("bad.hdf5"), &bad, &info).unwrap();
    match Scene::from_toml_in(&from_file_scene("bad.hdf5"), &dir).unwrap_err() {
        Error::Scene { key, reason } => {
            assert_eq!(key, "initial.file");
            assert!(
                reason.contains("bad.hdf5: PartType0/Masses, row 7: not finite"),
                "{reason}"
            );
        }
        e => panic!("{e}"),
    }
    let mut line = s0.clone();
    line.dimension = 1;
    line.position = s0.position.iter().step_by(2).copied().collect();
    line.velocity = s0.velocity.iter().step_by(2).copied().collect();
    sphgas::io::write_hdf5_file(&dir.join("line.hdf5"), &line, &info).unwrap();
    let reason = Scene::from_toml_in(&from_file_scene("line.hdf5"), &dir)
        .unwrap_err()
        .to_string();
    assert!(
        reason.contains("Header/Dimension = 1, the scene is 2D"),
        "{reason}"
    );
}

#[test]
fn bad_initial_files_are_refused_naming_the_row_and_the_column() {
    let dir = folder("bad_files");
    let header = "id,x,y,vx,vy,rho,p,e,m,h\n";
    let good = "0,0.1,0.2,0,0,1,1,2.5,0.01,0.02\n";
    for (name, body, words) in [
        (
            "nan.csv",
            format!("{header}{good}1,0.1,0.2,0,0,abc,1,2.5,0.01,0.02\n"),
            "row 2 (line 3), column rho: not a number",
        ),
        (
            "outside.csv",
            format!("{header}{good}{good}1,0.7,0.2,0,0,1,1,2.5,0.01,0.02\n"),
            "row 3, column x: 0.7 is outside the domain [-0.5, 0.5]",
        ),
        (
            "unknown.csv",
            format!("x,y,rho,e,m,T\n{good}"),
            "unknown column \"T\"",
        ),
        ("empty.csv", header.to_string(), "no particles"),
    ] {
        std::fs::write(dir.join(name), body).unwrap();
        let scene = from_file_scene(name);
        let err = Scene::from_toml_in(&scene, &dir).expect_err(name);
        match err {
            Error::Scene { key, reason } => {
                assert_eq!(key, "initial.file");
                assert!(reason.contains(name) && reason.contains(words), "{reason}");
            }
            e => panic!("{name}: {e}"),
        }
    }
    // A relative path without a scene file is relative to the working
    // directory; a missing file is named.
    let (key, reason) = scene_error(&from_file_scene("no_such_file.csv"));
    assert_eq!(key, "initial.file");
    assert!(reason.contains("no_such_file.csv"), "{reason}");
    let (key, _) = scene_error(&from_file_scene("x.csv").replace("file =", "path ="));
    assert!(key.starts_with("initial"), "{key}");
    // The file's particles cannot be rescaled.
    std::fs::write(dir.join("good.csv"), format!("{header}{good}")).unwrap();
    let mut scene = Scene::from_toml_in(&from_file_scene("good.csv"), &dir).unwrap();
    assert_eq!(scene.gas_particle_count(), 1);
    assert!(scene.set_particle_count(100).is_err());
}

#[test]
fn initial_particles_run_a_few_steps_conserving_mass_and_energy() {
    let dir = folder("run_from_file");
    let scene = common::scene(GRESHO, Some(400));
    let (_, s0) = prepared(&scene);
    sphgas::io::write_csv_file(&dir.join("ics.csv"), &s0, &Default::default()).unwrap();
    let again = Scene::from_toml_in(&from_file_scene("ics.csv"), &dir).unwrap();
    let (mut sim, _) = prepared(&again);
    let (mass, energy) = drift(&mut sim, 20);
    let l1 = scene
        .gresho()
        .unwrap()
        .unwrap()
        .l1_rotation_speed(&sim.snapshot());
    println!(
        "from file: mass {mass:e}, energy {energy:e}, L1(v_phi) {l1:e} at t = {}",
        sim.time()
    );
    assert_eq!(mass, 0.0);
    assert!(energy < 1e-7, "{energy}, measured 1.9e-8");
}

/// The measures over longer runs, for docs/validation.md; too slow for
/// every CI run (about 5 minutes, most of it the shear layers):
/// `cargo test --release --test engine initial_conditions:: -- --ignored --nocapture`.
#[test]
#[ignore]
fn the_gresho_vortex_after_one_time_unit() {
    let scene = common::scene(GRESHO, Some(2500));
    let reference = scene.gresho().unwrap().unwrap();
    let (mut sim, _) = prepared(&scene);
    let e0 = sim.totals().energy();
    let mut l1 = Vec::new();
    for t in [0.25, 0.5, 1.0] {
        sim.advance_to(t).unwrap();
        l1.push(reference.l1_rotation_speed(&sim.snapshot()));
    }
    let energy = (sim.totals().energy() - e0).abs() / e0;
    println!("gresho 2500: L1(v_phi) at t = 0.25, 0.5, 1: {l1:.4?}, energy {energy:.2e}");
    for (got, measured) in l1.iter().zip([0.0867, 0.1579, 0.2854]) {
        assert!(
            (got - measured).abs() < 0.005,
            "{got} (measured {measured})"
        );
    }
    assert!(energy < 5e-7, "{energy}, measured 1.45e-7");
}

/// The example's shear layers (29 402 particles): the seeded mode first
/// decays (to 0.59 of A at t = 0.3), then grows at about 2.1 per unit time
/// over t in [0.5, 1] (the sharp interface: 5.92).
#[test]
#[ignore]
fn the_shear_layers_grow_at_the_example_resolution() {
    let scene = Scene::from_toml(KH).unwrap();
    let kh = scene.kelvin_helmholtz().unwrap().unwrap();
    let (mut sim, _) = prepared(&scene);
    let e0 = sim.totals().energy();
    let times: Vec<f64> = (0..=10).map(|k| 0.1 * k as f64).collect();
    let mut amplitudes = Vec::new();
    for &t in &times {
        if t > 0.0 {
            sim.advance_to(t).unwrap();
        }
        amplitudes.push(kh.mode_amplitude(&sim.snapshot()));
    }
    let rate = growth_rate(&times[5..], &amplitudes[5..]).unwrap();
    let energy = (sim.totals().energy() - e0).abs() / e0;
    println!("kh example: amplitudes {amplitudes:.4?}, growth rate on [0.5, 1] {rate:.3}, energy {energy:.2e}");
    assert!((amplitudes[3] - 0.00595).abs() < 3e-4, "measured 0.00595");
    assert!((amplitudes[10] - 0.0273).abs() < 1.5e-3, "measured 0.0273");
    assert!((rate - 2.06).abs() < 0.2, "{rate}, measured 2.06");
    assert!(energy < 1e-6, "{energy}, measured 3.6e-7");
}

/// The square at rest, 1 792 particles, to t = 1.
#[test]
#[ignore]
fn the_square_at_rest_to_t_1() {
    let text = SQUARE
        .replace("spacing = 0.00390625", "spacing = 0.015625")
        .replace("spacing = 0.0078125", "spacing = 0.03125");
    let scene = with_cubic_spline(text);
    let square = scene.square().unwrap().unwrap();
    let (mut sim, s0) = prepared(&scene);
    sim.advance_to(1.0).unwrap();
    let s = sim.snapshot();
    let (scatter, inside, area) = (
        Square::pressure_scatter(&s),
        square.inside_fraction(&s0, &s),
        square.dense_area(&s),
    );
    println!(
        "square 1792, t = 1: p scatter {scatter:.4}, inside {inside:.4}, dense area {area:.4}"
    );
    assert!((scatter - 0.1187).abs() < 0.005, "measured 0.1187");
    assert!((inside - 0.8828).abs() < 0.01, "measured 0.8828");
    assert!((area - 1.037).abs() < 0.005, "measured 1.0370");
}

#[test]
fn the_gresho_vortex_in_3d_is_a_column_along_z() {
    let mut text = String::from(
        "dimension = 3\nt_end = 0.1\n[domain]\nlo = [-0.5, -0.5, 0.0]\nhi = [0.5, 0.5, 0.2]\n\
         [gas]\ngamma = 1.6666666666666667\n",
    );
    for a in ["x", "y", "z"] {
        text += &format!("[boundary.{a}]\nlow = \"periodic\"\nhigh = \"periodic\"\n");
    }
    text +=
        "[[region]]\nlo = [-0.5, -0.5, 0.0]\nhi = [0.5, 0.5, 0.2]\nspacing = 0.05\ndensity = 1.0\n\
             pressure = 1.0\n[problem]\nkind = \"gresho\"\ncentre = [0.0, 0.0, 0.1]\n";
    let scene = Scene::from_toml(&text).unwrap();
    let reference = scene.gresho().unwrap().unwrap();
    let (_, s) = prepared(&scene);
    assert_eq!(s.len(), 20 * 20 * 4);
    assert!(reference.l1_rotation_speed(&s) < 1e-15);
    assert!((0..s.len()).all(|k| s.v(k, 2) == 0.0));
    let eos = scene.gas().unwrap();
    for k in 0..s.len() {
        let p = reference.vortex.pressure(s.radius(k, reference.centre));
        assert!((s.internal_energy[k] - eos.internal_energy(1.0, p)).abs() < 1e-14);
    }
}

const LATTICE: &str = include_str!("../examples/scenes/hard/lattice_at_rest.toml");

/// Distance between particles k and l through the periodic unit box.
fn periodic_distance(s: &Snapshot, k: usize, l: usize) -> f64 {
    (0..2)
        .map(|a| {
            let d = (s.x(k, a) - s.x(l, a)).abs();
            d.min(1.0 - d).powi(2)
        })
        .sum::<f64>()
        .sqrt()
}

#[test]
fn a_hexagonal_region_gives_each_particle_six_nearest_neighbours() {
    let scene = Scene::from_toml(&edit(LATTICE, "jitter = 0.05", "jitter = 0.0")).unwrap();
    let s = scene.build().unwrap().snapshot();
    // spacing 0.0125: sites 0.0125 (2/√3)^½ = 0.01343 apart along a row (74
    // in the unit length), rows √3/2 of that apart (85.97, made even: 86)
    assert_eq!(s.len(), 74 * 86);
    let (site, row) = (1.0 / 74.0, 1.0 / 86.0);
    assert!((row / site - 3f64.sqrt() / 2.0).abs() < 0.006);
    // one mass: ρ × the area per particle
    for k in 0..s.len() {
        assert!((s.mass[k] - 1.0 / s.len() as f64).abs() < 1e-16);
    }
    let diagonal = (row * row + 0.25 * site * site).sqrt();
    for k in (0..s.len()).step_by(97) {
        let mut d: Vec<f64> = (0..s.len())
            .filter(|&l| l != k)
            .map(|l| periodic_distance(&s, k, l))
            .collect();
        d.sort_by(f64::total_cmp);
        // two neighbours in the row, four in the rows either side
        assert!((d[0] - diagonal).abs() < 1e-12, "{k}: {:?}", &d[..7]);
        assert!((d[5] - site).abs() < 1e-12, "{k}: {:?}", &d[..7]);
        assert!(d[6] > 1.7 * site, "{k}: {:?}", &d[..7]);
    }
}

#[test]
fn jitter_moves_each_particle_a_little_and_the_same_every_time() {
    let sites = Scene::from_toml(&edit(LATTICE, "jitter = 0.05", "jitter = 0.0")).unwrap();
    let sites = sites.build().unwrap().snapshot();
    let jittered = || {
        Scene::from_toml(LATTICE)
            .unwrap()
            .build()
            .unwrap()
            .snapshot()
    };
    let (s, again) = (jittered(), jittered());
    assert_eq!(s.position, again.position);
    let spacing = [1.0 / 74.0, 1.0 / 86.0];
    let mut largest: f64 = 0.0;
    for k in 0..s.len() {
        for (a, h) in spacing.iter().enumerate() {
            let moved = (s.x(k, a) - sites.x(k, a)).abs() / h;
            assert!(moved <= 0.05 + 1e-12, "particle {k}, axis {a}: {moved}");
            largest = largest.max(moved);
        }
    }
    assert!(largest > 0.049, "{largest}");
    // uniform in ±0.05: the mean displacement vanishes, its rms is 0.05/√3
    let n = s.len() as f64;
    let mean = (0..s.len())
        .map(|k| (s.x(k, 0) - sites.x(k, 0)) / spacing[0])
        .sum::<f64>()
        / n;
    let rms = ((0..s.len())
        .map(|k| ((s.x(k, 1) - sites.x(k, 1)) / spacing[1]).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    assert!(mean.abs() < 0.002, "{mean}");
    assert!((rms - 0.05 / 3f64.sqrt()).abs() < 0.001, "{rms}");
}

#[test]
fn bad_lattice_keys_are_named() {
    let sedov = include_str!("../examples/scenes/hard/sedov_3d.toml");
    for (text, key, reason) in [
        (
            edit(LATTICE, "lattice = \"hexagonal\"", "lattice = \"hex\""),
            "region[0].lattice",
            "unknown variant",
        ),
        (
            edit(LATTICE, "jitter = 0.05", "jitter = 0.3"),
            "region[0].jitter",
            "[0, 0.25]",
        ),
        (
            edit(LATTICE, "jitter = 0.05", "jitter = -0.01"),
            "region[0].jitter",
            "[0, 0.25]",
        ),
        (
            edit(
                sedov,
                "pressure = 1e-5",
                "pressure = 1e-5\nlattice = \"hexagonal\"",
            ),
            "region[0].lattice",
            "needs dimension 2",
        ),
    ] {
        let (k, r) = scene_error(&text);
        assert_eq!(k, key, "{r}");
        assert!(r.contains(reason), "{key}: {r}");
    }
}

/// The mean over the gas of |ρ_i − ρ_M(y_i)| / ρ_M(y_i), ρ_M McNally's
/// smoothed density (the regions' 1 and 2).
fn off_mcnally(scene: &Scene, s: &Snapshot) -> f64 {
    let kh = scene.kelvin_helmholtz().unwrap().unwrap();
    let sum: f64 = (0..s.len())
        .map(|k| {
            let target = kh.density(s.x(k, 1), 1.0, 2.0);
            (s.density[k] - target).abs() / target
        })
        .sum();
    sum / s.len() as f64
}

#[test]
fn a_relaxed_start_takes_the_shear_layers_to_mcnallys_smoothed_density() {
    let lattice = kh_scene(71, 100);
    let relaxed = Scene::from_toml(&format!(
        "{}\n[relax]\niterations = 200\n",
        kh_text(71, 100)
    ))
    .unwrap();
    let (_, s_lattice) = prepared(&lattice);
    let (mut sim, s) = prepared(&relaxed);
    let (before, after) = (off_mcnally(&lattice, &s_lattice), off_mcnally(&relaxed, &s));
    let kh = relaxed.kelvin_helmholtz().unwrap().unwrap();
    let amplitude = kh.mode_amplitude(&s);
    let p_mean = s.pressure.iter().sum::<f64>() / s.len() as f64;
    let p_scatter = (s.pressure.iter().map(|p| (p - p_mean).powi(2)).sum::<f64>() / s.len() as f64)
        .sqrt()
        / p_mean;
    println!(
        "kh relaxed: off McNally's density {before:.4} (lattices) -> {after:.4}, \
         p scatter {p_scatter:.4}, amplitude {amplitude:e}"
    );
    assert_eq!(s.len(), s_lattice.len());
    // Measured: 0.0229 -> 0.0081 (the pressure scatter 0.0100).
    assert!(after < 0.009, "{before} -> {after}");
    assert!(p_scatter < 0.011, "{p_scatter}");
    // The flow is set after the relaxation, at the relaxed positions.
    assert!((amplitude - 0.01).abs() < 1e-3, "{amplitude}");
    assert!(s.velocity.iter().all(|v| v.is_finite()));
    let (mass, energy) = drift(&mut sim, 10);
    assert!(mass.abs() < 1e-15 && energy < 1e-6, "{mass}, {energy}");
}

#[test]
fn a_relaxation_is_refused_where_it_cannot_hold_the_gas() {
    let base = format!("{}\n[relax]\niterations = 10\n", kh_text(24, 34));
    let (key, reason) = scene_error(&base.replace("iterations = 10", "iterations = 0"));
    assert_eq!(key, "relax.iterations", "{reason}");
    let (key, reason) = scene_error(&base.replace("iterations = 10", "iterations = 10\nsteps = 3"));
    assert!(
        key.contains("relax") || reason.contains("steps"),
        "{key}: {reason}"
    );
    let free = base
        .replacen("low = \"periodic\"", "low = \"free\"", 1)
        .replacen("high = \"periodic\"", "high = \"free\"", 1);
    let (key, reason) = scene_error(&free);
    assert_eq!(key, "relax", "{reason}");
    assert!(reason.contains("boundary.x.low is free"), "{reason}");
    let folder = folder("relax_initial");
    std::fs::write(
        folder.join("ics.csv"),
        "x,y,rho,m,p\n0.5,0.5,1.0,0.001,1.0\n",
    )
    .unwrap();
    let with_file = format!(
        "{base}\n[initial]\nfile = \"{}\"\n",
        folder.join("ics.csv").display()
    );
    let (key, reason) = scene_error(&with_file);
    assert_eq!(key, "relax", "{reason}");
    assert!(reason.contains("[initial]"), "{reason}");
}
