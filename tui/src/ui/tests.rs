//! Rendering tests with ratatui's TestBackend: the panels, titles and numbers
//! that must be on screen at 80×24 and 120×40, the too-small message, the
//! help, the map, NO_COLOR and a failed run.

use super::*;
use crate::app::tests::stepped_app;
use crate::app::{Action, App, Field, SceneInfo};
use crate::worker::{Frame as EngineFrame, Level, Message, Outbox};
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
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
        format!("K         {}", sig(0.3, 3)),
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
    for (key, _) in crate::app::KEYS {
        assert!(screen.contains(&format!(" {key}")), "{key}\n{screen}");
    }
}

#[test]
fn before_the_first_frame() {
    let scene = crate::app::tests::small_scene(100);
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
    frame.state = crate::worker::EngineState::Failed;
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
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes/sod_seed_2d.toml");
    let scene = crate::run::SceneSource::File(path)
        .load(Some(n), None)
        .unwrap();
    let exact = crate::run::exact_solution(&scene).unwrap();
    let mut sim = crate::run::build_sim(&scene, 1).unwrap();
    let mut app = App::new(SceneInfo::of(&scene), exact, color);
    let mut stats = crate::run::RunStats::default();
    let info = sim.step().unwrap();
    stats.record(&info);
    app.receive(Outbox {
        frame: Some(EngineFrame {
            run: 0,
            snapshot: sim.snapshot(),
            totals: sim.totals(),
            wall_count: sim.wall_count(),
            steps: sim.steps(),
            time: sim.time(),
            state: crate::worker::EngineState::Paused,
            stats,
            created: 0,
            removed: 0,
        }),
        dts: vec![info.dt],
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
