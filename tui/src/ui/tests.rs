//! Rendering tests with ratatui's TestBackend: the panels, titles and numbers
//! that must be on screen at 80×24 and 120×40, the too-small message, the
//! help, the map, NO_COLOR and a failed run.

use super::*;
use crate::app::field::Field;
use crate::app::keys::Action;
use crate::app::tests::stepped_app;
use crate::app::{App, SceneInfo};
use crate::engine::messages::{Frame as EngineFrame, Level, Message, Outbox};
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::Terminal;

fn render(app: &App, width: u16, height: u16) -> Buffer {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    terminal.draw(|f| draw(f, app)).unwrap();
    terminal.backend().buffer().clone()
}

/// The buffer as lines of text.
fn text(buf: &Buffer) -> String {
    let area = buf.area;
    let mut out = String::new();
    for y in 0..area.height {
        for x in 0..area.width {
            out.push_str(buf[(x, y)].symbol());
        }
        out.push('\n');
    }
    out
}

#[track_caller]
fn assert_has(screen: &str, needles: &[&str]) {
    for n in needles {
        assert!(screen.contains(n), "{n:?} is not on the screen:\n{screen}");
    }
}

/// The numbers that must be on the screen for a stepped App.
fn must_show(app: &App) -> Vec<String> {
    let s = app.stats().unwrap();
    let l1 = s.l1.unwrap();
    vec![
        "Profile: ρ(x)".into(),
        " Stats ".into(),
        " Messages ".into(),
        format!("t =       {} / 0.3", sig(s.time, 5)),
        format!("step      {}  running", s.step),
        format!("{} {}", sig(s.dt.unwrap(), 4), s.limiter.unwrap().name()),
        format!("particles {} + {} wall", s.particles, s.walls),
        format!("K         {}", sig(s.courant, 3)),
        format!("L1 ρ      {}", sig(l1.density, 3)),
        format!("L1 {} ", sig(l1.density, 3)),
        "a test warning".into(),
        "RUNNING".into(),
        "? help".into(),
        "q quit".into(),
    ]
}

#[test]
fn screen_80x24_shows_every_panel_and_number() {
    let app = stepped_app(200, 20);
    let screen = text(&render(&app, 80, 24));
    let needles = must_show(&app);
    assert_has(
        &screen,
        &needles.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert_has(
        &screen,
        &[
            "Δt1 Δt2",
            "max|μ_ij|",
            "max v_sig",
            "ΔM/M",
            "|ΔP|",
            "ΔE/E",
            "steps/s",
            "p-steps/s",
            "ETA",
            "L1 p v",
            "dt ",
            "20 steps",
            "exact",
        ],
    );
    assert!(!screen.contains("too small") && !screen.contains("at least"));
}

#[test]
fn screen_120x40_shows_every_panel_and_number() {
    let app = stepped_app(200, 20);
    let buf = render(&app, 120, 40);
    let screen = text(&buf);
    let needles = must_show(&app);
    assert_has(
        &screen,
        &needles.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    // The particles are drawn: braille dots inside the profile.
    assert!(screen
        .chars()
        .any(|c| ('\u{2801}'..='\u{28ff}').contains(&c)));
    // The sparkline has room for several rows at this size.
    let bars = screen
        .lines()
        .filter(|l| l.contains('█') || l.contains('▇'))
        .count();
    assert!(bars >= 1, "{screen}");
}

#[test]
fn every_field_has_its_profile() {
    let mut app = stepped_app(200, 5);
    for field in Field::ALL {
        assert_eq!(app.field, field);
        let screen = text(&render(&app, 80, 24));
        assert_has(&screen, &[&format!("Profile: {}(x)", field.symbol())]);
        // The profile's title line has the field's L1 (ρ, p and v_x only).
        let title = screen.lines().next().unwrap();
        let l1 = app.l1.unwrap();
        match profile::field_l1(&l1, field) {
            Some(v) => assert!(title.contains(&format!(" L1 {} ", sig(v, 3))), "{title}"),
            None => assert!(!title.contains(" L1 "), "{title}"),
        }
        app.update(Action::NextField);
    }
}

#[test]
fn too_small_says_what_it_needs() {
    let app = stepped_app(100, 1);
    for (w, h) in [(59, 24), (80, 15), (40, 10), (20, 5)] {
        let screen = text(&render(&app, w, h));
        let squeezed: String = screen.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            squeezed.contains("at least 60×16") || w < 30,
            "{w}×{h}:\n{screen}"
        );
        assert!(
            !screen.contains("Stats"),
            "{w}×{h}: panels drawn:\n{screen}"
        );
    }
    let squeezed: String = text(&render(&app, 59, 24))
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(squeezed.contains("this one is 59×24"), "{squeezed}");
    assert_eq!(
        too_small_text(50, 12),
        "sphgas watch needs a terminal of at least 60×16 (80×24 shows everything); this one is 50×12. q quits."
    );
}

#[test]
fn smallest_screen_still_has_the_essentials() {
    let app = stepped_app(200, 5);
    let s = app.stats().unwrap();
    let screen = text(&render(&app, MIN_WIDTH, MIN_HEIGHT));
    assert_has(
        &screen,
        &[
            "Profile",
            "Stats",
            "Messages",
            "t =",
            &format!("step      {}", s.step),
            s.limiter.unwrap().name(),
            "RUNNING",
        ],
    );
}

#[test]
fn help_lists_every_key() {
    let mut app = stepped_app(100, 1);
    app.update(Action::ToggleHelp);
    let screen = text(&render(&app, 80, 24));
    assert_has(
        &screen,
        &[
            "Keys (? closes)",
            "pause / resume",
            "steps per frame",
            "quit",
        ],
    );
    for (key, _) in crate::app::keys::KEYS {
        assert!(screen.contains(&format!(" {key}")), "{key}\n{screen}");
    }
}

#[test]
fn before_the_first_frame() {
    let scene = crate::scene::tests::small_scene(100);
    let app = App::new(SceneInfo::of(&scene), None, true);
    let screen = text(&render(&app, 80, 24));
    assert_has(
        &screen,
        &[
            "waiting for the first snapshot",
            "waiting for the engine",
            "STARTING",
        ],
    );
}

#[test]
fn a_failed_run_says_why_and_keeps_the_state() {
    let mut app = stepped_app(200, 5);
    let mut frame: EngineFrame = app.frame.clone().unwrap();
    frame.state = crate::engine::messages::EngineState::Failed;
    app.receive(Outbox {
        frame: Some(frame),
        dts: vec![],
        messages: vec![Message {
            level: Level::Error,
            time: 0.01,
            text: "unstable step at t = 0.01: particle 42 has internal_energy = -0.001".into(),
        }],
    });
    let screen = text(&render(&app, 80, 24));
    assert_has(
        &screen,
        &[
            "FAILED",
            "error: unstable step at t = 0.01: particle 42",
            "Profile: ρ(x)",
            "stopped",
        ],
    );
}

/// A 2D strip with about `n` particles, stepped once.
fn app_2d(n: usize, color: bool) -> App {
    app_of_example("sod_seed_2d", n, 1, color)
}

/// The example scene `name` with about `n` particles, paused after `steps`
/// steps (with the frame of t = 0 before, as the engine hands it over).
fn app_of_example(name: &str, n: usize, steps: usize, color: bool) -> App {
    let scene = crate::scene::tests::example(name)
        .load(Some(n), None)
        .unwrap();
    let exact = crate::metrics::riemann::exact_solution(&scene).unwrap();
    let mut sim = crate::scene::build_sim(&scene, 1).unwrap();
    let mut app = App::new(SceneInfo::of(&scene), exact, color);
    let mut stats = crate::metrics::RunStats::default();
    let frame = |sim: &dyn sphgas::Simulation, stats| {
        crate::app::tests::sim_frame(sim, stats, crate::engine::messages::EngineState::Paused)
    };
    app.receive(Outbox {
        frame: Some(frame(sim.as_ref(), stats)),
        ..Default::default()
    });
    let mut dts = vec![];
    for _ in 0..steps {
        let info = sim.step().unwrap();
        stats.record(&info);
        dts.push(info.dt);
    }
    app.receive(Outbox {
        frame: Some(frame(sim.as_ref(), stats)),
        dts,
        messages: vec![],
    });
    app
}

#[test]
fn profile_2d_is_binned_and_map_uses_half_blocks() {
    let mut app = app_2d(2000, true);
    let screen = text(&render(&app, 80, 24));
    assert_has(
        &screen,
        &["Profile: ρ(x)", "mean, band min–max", "exact", "PAUSED"],
    );
    app.update(Action::ToggleMap);
    let buf = render(&app, 80, 24);
    let screen = text(&buf);
    assert_has(&screen, &["Map: ρ(x, y)", "x -0.5…0.5", "y 0…0.1"]);
    let half_blocks = screen.matches('▀').count();
    // The map fills its panel: no rows of empty pixels between lattice rows.
    assert!(
        half_blocks > 40 * 10,
        "{half_blocks} half-blocks:\n{screen}"
    );
    let coloured = buf
        .content()
        .iter()
        .filter(|c| matches!(c.fg, Color::Rgb(..)))
        .count();
    assert!(coloured > 400);
}

#[test]
fn no_color_draws_without_colours() {
    for app in [
        {
            let mut a = stepped_app(200, 5);
            a.color = false;
            a
        },
        {
            let mut a = app_2d(2000, false);
            a.update(Action::ToggleMap);
            a
        },
    ] {
        let buf = render(&app, 80, 24);
        for cell in buf.content() {
            assert_eq!(cell.fg, Color::Reset, "{cell:?}");
            assert_eq!(cell.bg, Color::Reset, "{cell:?}");
            assert!(cell.modifier.is_empty(), "{cell:?}");
        }
        let screen = text(&buf);
        assert_has(&screen, &["Stats", "Messages", "t ="]);
        if app.view == crate::app::View::Map {
            // The map without colour is a character ramp.
            assert!(screen.contains('@') || screen.contains('%') || screen.contains('#'));
            assert!(!screen.contains('▀'));
        }
    }
}

#[test]
fn numbers_are_short() {
    assert_eq!(sig(0.0074412, 3), "0.00744");
    assert_eq!(sig(0.3, 3), "0.300");
    assert_eq!(sig(1234.5, 4), "1234");
    assert_eq!(sig(8.059e-5, 4), "8.059e-5");
    assert_eq!(sig(1.7e6, 3), "1.70e6");
    assert_eq!(sig(0.0, 3), "0");
    assert_eq!(sig(-0.5, 3), "-0.500");
}

/// A synthetic 2D disk of the galactic disk example (Σ₀ = 1, L = 1,
/// R_max = 5): rings at R = 0.125, 0.375 … 4.875, 6k particles on ring k,
/// Σ(R) (1 + cos 3φ / 20), turning at v_φ = 2R/(1 + R), masses adding up
/// to the disk's; the velocities scaled by `spin`.
fn synthetic_disk(spin: f64) -> sphgas::Snapshot {
    let info = crate::app::tests::disk_scene_info();
    let disk = &info.disk.as_ref().unwrap().profile;
    let mut rows = vec![];
    for ring in 1..=20 {
        let r = 0.25 * ring as f64 - 0.125;
        let count = 6 * ring;
        for j in 0..count {
            let (sin, cos) = (2.0 * std::f64::consts::PI * j as f64 / count as f64).sin_cos();
            let v = spin * 2.0 * r / (1.0 + r);
            let sigma = disk.surface_density_at(r) * (1.0 + (3.0 * j as f64).cos() / 20.0);
            rows.push([r * cos, r * sin, -v * sin, v * cos, 1.0, sigma]);
        }
    }
    let n = rows.len() as f64;
    for row in &mut rows {
        row[4] = disk.total_mass() / n;
    }
    crate::metrics::disk::tests::snapshot(&rows)
}

/// The synthetic disk at its start and after a spin-up of 0.2 %.
fn disk_app(color: bool) -> App {
    let mut app = App::new(crate::app::tests::disk_scene_info(), None, color);
    for spin in [1.0, 1.002] {
        app.receive(Outbox {
            frame: Some(crate::app::tests::frame_of(synthetic_disk(spin), 0)),
            ..Default::default()
        });
    }
    app
}

/// The cells of `area` as lines of text.
fn text_of(buf: &Buffer, area: Rect) -> String {
    let mut out = String::new();
    for y in area.top()..area.bottom() {
        for x in area.left()..area.right() {
            out.push_str(buf[(x, y)].symbol());
        }
        out.push('\n');
    }
    out
}

#[test]
fn radial_profile_of_a_synthetic_snapshot() {
    use crate::metrics::disk::tests::{disk_info, snapshot};
    // Σ₀ = 2, L = 1, R_max = 3 about (1, −1); particles at R = 0.5 (two),
    // 1.5, 2.9 and 7, with densities 2, 4, 1, 3, 9.
    let s = snapshot(&[
        [1.5, -1.0, 0.0, 0.0, 1.0, 2.0],
        [1.0, -0.5, 0.0, 0.0, 1.0, 4.0],
        [2.5, -1.0, 0.0, 0.0, 1.0, 1.0],
        [1.0, 1.9, 0.0, 0.0, 1.0, 3.0],
        [8.0, -1.0, 0.0, 0.0, 1.0, 9.0],
    ]);
    let d = disk_info();
    let p = profile::radial_profile(&s, Field::Density, &d, 4, 4);
    // The axis stops at 2 R_max = 6: four annuli 1.5 wide, the particle at
    // R = 7 drawn (off the axis) but in no annulus.
    assert_eq!(p.outer, 6.0);
    assert_eq!(p.particles.len(), 5);
    assert_eq!(p.particles[4], (7.0, 9.0));
    assert_eq!(p.mean.bins.len(), 2);
    assert_eq!(p.mean.bins[0], (0.75, 3.0, 2.0, 4.0));
    let (r, mean, min, max) = p.mean.bins[1];
    assert_eq!((r, min, max), (2.25, 1.0, 3.0));
    assert!((mean - 2.0).abs() < 1e-15);
    // The reference: Σ₀/cosh R at R = 0, 1, 2, 3.
    let reference = p.reference.unwrap();
    assert_eq!(reference.len(), 4);
    for (k, &(r, sigma)) in reference.iter().enumerate() {
        assert_eq!(r, k as f64);
        assert!((sigma - 2.0 / r.cosh()).abs() < 1e-15);
    }
    // Only the density has a reference; a compact disk's axis reaches
    // 1.1 R_max.
    let inner = snapshot(&[[1.5, -1.0, 0.0, 2.0, 1.0, 2.0]]);
    let p = profile::radial_profile(&inner, Field::Pressure, &d, 40, 100);
    assert!(p.reference.is_none());
    assert!((p.outer - 3.3).abs() < 1e-15);
    let rotation = Field::Rotation { centre: d.centre };
    let p = profile::radial_profile(&inner, rotation, &d, 40, 100);
    assert_eq!(p.particles, vec![(0.5, 2.0)]);
    // In 3D the density is no Σ: no reference.
    let mut thick = inner.clone();
    thick.dimension = 3;
    thick.position = vec![1.5, -1.0, 0.2];
    thick.velocity = vec![0.0, 2.0, 0.0];
    let p = profile::radial_profile(&thick, Field::Density, &d, 40, 100);
    assert!(p.reference.is_none());
    assert_eq!(p.particles, vec![(0.5, 2.0)]);
}

/// The Profile panel of [`disk_app`] at 80×24.
const DISK_PROFILE_80X24: &str = "\
┌ Profile: Σ(R) ─────────────────── R_max 5.00 ┐\n\
│1.09   │⢠                                     │\n\
│       │⠑⠦⡀                                   │\n\
│       │  ⠘⢄⡀                                 │\n\
│       │   ⠈⢆                                 │\n\
│       │    ⠈⢢⡀                               │\n\
│       │     ⠈⢢⡀                              │\n\
│       │       ⢇                              │\n\
│0.528  │        ⢱⡀                            │\n\
│       │         ⠑⡄                           │\n\
│       │          ⠈⢢                          │\n\
│       │            ⠑⢄⡀                       │\n\
│       │              ⠙⠤⡀                     │\n\
│       │                ⠈⠑⠢⣄⣀                 │\n\
│       │                    ⠈⠉⠓⠒⠤⠤⢤⣀⣀⣀⣀⡀⡀     │\n\
│-0.0379│                               ⠈⠉⠉⠁  R│\n\
│       └──────────────────────────────────────│\n\
│       0                2.75              5.50│\n\
└ · particles — mean — Σ₀/cosh(R/L) at t = 0 ──┘\n\
";

#[test]
fn disk_profile_80x24() {
    let app = disk_app(true);
    let buf = render(&app, 80, 24);
    let screen = text(&buf);
    let panel = Rect::new(0, 0, 80 - 32, 24 - 4 - 1);
    assert_eq!(text_of(&buf, panel), DISK_PROFILE_80X24, "{screen}");
    // The reference curve is drawn in the exact solution's colour.
    let reference = buf
        .content()
        .iter()
        .enumerate()
        .filter(|(k, c)| (*k as u16 % 80) < panel.width && c.fg == Color::LightRed)
        .count();
    assert!(reference > 20, "{reference} cells of the reference");
    // The Stats panel has the disk's rows: L_z grew by 0.2 %, all of the
    // mass is inside R_max.
    assert_has(
        &screen,
        &[
            "ΔE/E      ",
            "ΔL_z/L_z  0.0020",
            "M(<R_max) 1.0000 of disk",
            "particles 1260 + 0 wall",
        ],
    );
}

#[test]
fn every_disk_field_has_its_radial_profile() {
    let mut app = disk_app(true);
    for (title, reference) in [
        ("Profile: Σ(R)", true),
        ("Profile: p(R)", false),
        ("Profile: v_φ(R)", false),
        ("Profile: e(R)", false),
    ] {
        let screen = text(&render(&app, 80, 24));
        assert_has(&screen, &[title, "R_max 5.00", " · particles — mean"]);
        assert_eq!(
            screen.contains("Σ₀/cosh(R/L) at t = 0"),
            reference,
            "{screen}"
        );
        assert!(!screen.contains(" L1 "), "{screen}");
        app.update(Action::NextField);
    }
    // v_φ = 2R/(1 + R) · 1.002 reaches 1.64 on the outer ring: the R axis
    // runs to 1.1 R_max, the values to just above that.
    app.field = app.scene.fields()[2];
    let screen = text(&render(&app, 80, 24));
    assert_has(&screen, &["5.50", "1.7"]);
    app.update(Action::ToggleMap);
    assert_has(&text(&render(&app, 80, 24)), &["Map: v_φ(x, y)"]);
}

#[test]
fn a_disk_on_the_smallest_screen_and_without_colour() {
    let app = disk_app(true);
    let screen = text(&render(&app, MIN_WIDTH, MIN_HEIGHT));
    assert_has(
        &screen,
        &["Profile: Σ(R)", "Stats", "t =", "ΔM/M", "PAUSED"],
    );
    let app = disk_app(false);
    let buf = render(&app, 80, 24);
    for cell in buf.content() {
        assert_eq!(cell.fg, Color::Reset, "{cell:?}");
        assert!(cell.modifier.is_empty(), "{cell:?}");
    }
    // Without colour the reference is drawn with dots.
    assert!(text(&buf).contains('•'), "{}", text(&buf));
}

/// A 2D Sedov blast after a few steps, as `watch` would show it.
fn blast_app() -> App {
    let mut scene = sphgas::problem::suite::case("sedov_2d")
        .unwrap()
        .scene(
            sphgas::problem::suite::Tier::Quick,
            Some("energy = \"asymmetric\""),
        )
        .unwrap();
    scene.set_particle_count(1600).unwrap();
    let mut sim = crate::scene::build_sim(&scene, 1).unwrap();
    for _ in 0..30 {
        sim.step_until(scene.t_end).unwrap();
    }
    let mut app = App::new(SceneInfo::of(&scene), None, true);
    app.receive(Outbox {
        frame: Some(crate::app::tests::sim_frame(
            sim.as_ref(),
            crate::metrics::RunStats::default(),
            crate::engine::messages::EngineState::Running,
        )),
        ..Default::default()
    });
    app
}

#[test]
fn a_blast_is_drawn_against_r_with_its_exact_solution() {
    let mut app = blast_app();
    assert!(app.scene.radial.is_some());
    let symbols: Vec<&str> = app.scene.fields().iter().map(|f| f.symbol()).collect();
    assert_eq!(symbols, ["ρ", "p", "v_r", "e"]);
    for symbol in symbols {
        let screen = text(&render(&app, 100, 30));
        assert_has(
            &screen,
            &[&format!("Profile: {symbol}(r)"), "· particles", "— mean"],
        );
        // Each of the four has an exact curve (v_r that of the solution).
        assert_has(&screen, &["— exact"]);
        app.update(Action::NextField);
    }
}

#[test]
fn a_gresho_vortex_is_drawn_against_r_with_its_static_profile() {
    let mut scene = sphgas::problem::suite::case("gresho")
        .unwrap()
        .scene(sphgas::problem::suite::Tier::Quick, None)
        .unwrap();
    scene.set_particle_count(900).unwrap();
    let mut sim = crate::scene::build_sim(&scene, 1).unwrap();
    for _ in 0..5 {
        sim.step_until(scene.t_end).unwrap();
    }
    let mut app = App::new(SceneInfo::of(&scene), None, true);
    app.receive(Outbox {
        frame: Some(crate::app::tests::sim_frame(
            sim.as_ref(),
            crate::metrics::RunStats::default(),
            crate::engine::messages::EngineState::Running,
        )),
        ..Default::default()
    });
    assert!(app.scene.vortex.is_some() && app.scene.radial.is_none());
    let symbols: Vec<&str> = app.scene.fields().iter().map(|f| f.symbol()).collect();
    assert_eq!(symbols, ["ρ", "p", "v_φ", "e"]);
    for symbol in symbols {
        let screen = text(&render(&app, 100, 30));
        assert_has(
            &screen,
            &[&format!("Profile: {symbol}(R)"), "· particles", "— exact"],
        );
        app.update(Action::NextField);
    }
}
