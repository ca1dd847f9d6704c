//! Off-screen rendering on whatever adapter the machine has (lavapipe in CI). With `CI` set a
//! missing adapter fails the test; elsewhere the GPU tests skip with a message.

use gazerace::airframe::Airframe;
use gazerace::pilot::{StickBot, StickBotParams};
use gazerace::render::{
    CameraKind, CameraSettings, Image, PIPELINE_SHADERS, RenderError, Shooter, shader_source,
};
use gazerace::run::RunConfig;
use gazerace::run::film::{film, start_moment};
use gazerace::scene::{GateLook, Moment};
use gazerace::track::Track;
use glam::{UVec2, Vec2, Vec3};
use std::collections::HashSet;
use std::path::Path;

fn gazerace_track(airframe: &Airframe) -> Track {
    Track::load(Path::new("tracks/gazerace.ron"), airframe.span_m()).unwrap()
}

/// A shooter, or `None` (test skipped) when no adapter exists and `CI` is not set.
fn shooter(track: &Track, airframe: &Airframe, size: UVec2) -> Option<Shooter> {
    match Shooter::new(track, airframe, size, None) {
        Ok(s) => Some(s),
        Err(e @ RenderError::NoAdapter { .. }) => {
            if std::env::var_os("CI").is_some() {
                panic!("CI is set but off-screen rendering is unavailable: {e}");
            }
            eprintln!("skipping GPU test: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// One frame of `moment` through the camera of `kind`, read back.
fn snap(
    shooter: &mut Shooter,
    kind: CameraKind,
    moment: &Moment,
    trail: &[Vec3],
) -> (gazerace::render::Camera, Image) {
    let cam = shooter.camera(kind, &CameraSettings::default(), moment);
    let image = shooter
        .shoot(&cam, moment, trail, &[], true)
        .unwrap()
        .unwrap()
        .clone();
    (cam, image)
}

/// Fails on a blank, black or flat frame: a rendered scene has many colours and contrast.
fn assert_not_blank(image: &Image) {
    let mut colors = HashSet::new();
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for px in image.rgba.chunks_exact(4) {
        colors.insert([px[0], px[1], px[2]]);
        let l = 0.2126 * px[0] as f64 + 0.7152 * px[1] as f64 + 0.0722 * px[2] as f64;
        sum += l;
        sum2 += l * l;
    }
    let n = (image.rgba.len() / 4) as f64;
    let mean = sum / n;
    let sd = (sum2 / n - mean * mean).max(0.0).sqrt();
    assert!(colors.len() > 50, "only {} distinct colours", colors.len());
    assert!(mean > 30.0 && mean < 240.0, "mean luminance {mean:.1}");
    assert!(sd > 10.0, "luminance deviation {sd:.1}: a flat frame");
}

fn is_look(px: [u8; 4], look: GateLook) -> bool {
    let [r, g, b, _] = px.map(i32::from);
    match look {
        // Bright yellow.
        GateLook::Next => r > 180 && g > 150 && b < 110 && r - b > 120,
        // Orange: red well above green, little blue.
        GateLook::Upcoming => r > 150 && g < 150 && g > 40 && b < 80 && r - g > 60,
        // Green dominant.
        GateLook::Passed => g > 110 && g > r + 30 && g > b + 30,
        GateLook::Missed => r > 150 && g < 60 && b < 60,
    }
}

/// How many pixels of the (2r+1)² square around `p` have the look's colour.
fn count_look(image: &Image, p: Vec2, r: i32, look: GateLook) -> usize {
    let (cx, cy) = (p.x.floor() as i32, p.y.floor() as i32);
    let mut n = 0;
    for dy in -r..=r {
        for dx in -r..=r {
            let (x, y) = (cx + dx, cy + dy);
            if x >= 0
                && y >= 0
                && image
                    .pixel(x as u32, y as u32)
                    .is_some_and(|px| is_look(px, look))
            {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn every_shader_parses_and_validates_with_naga() {
    for name in PIPELINE_SHADERS {
        let source = shader_source(name).unwrap();
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(&source)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    }
    assert!(
        shader_source("globals.wgsl").is_none(),
        "globals alone is not a pipeline"
    );
}

#[test]
fn fpv_frame_from_the_start_shows_the_first_gate_where_the_camera_projects_it() {
    let airframe = Airframe::default_iris();
    let track = gazerace_track(&airframe);
    let size = UVec2::new(640, 480);
    let Some(mut shooter) = shooter(&track, &airframe, size) else {
        return;
    };
    let moment = start_moment(&track, &airframe);
    let (cam, image) = snap(&mut shooter, CameraKind::Fpv, &moment, &[]);
    assert_eq!((image.width, image.height), (640, 480));
    assert_not_blank(&image);

    let g1 = &track.gates[0];
    let (c, up, left) = (g1.center(), Vec3::Z, g1.lateral());
    let bar = g1.opening_m / 2.0 + g1.frame_m / 2.0;
    // The middle of each of the four bars is drawn in the "next gate" colour...
    for (name, p) in [
        ("top", c + up * bar),
        ("bottom", c - up * bar),
        ("left", c + left * bar),
        ("right", c - left * bar),
    ] {
        let px = cam
            .project(p)
            .unwrap_or_else(|| panic!("{name} bar behind the camera"));
        assert!(
            px.x > 0.0 && px.x < 640.0 && px.y > 0.0 && px.y < 480.0,
            "{name} bar off screen: {px}"
        );
        let n = count_look(&image, px, 1, GateLook::Next);
        assert!(
            n >= 5,
            "{name} bar at {px}: {n}/9 pixels in the next-gate colour"
        );
    }
    // ...and the opening shows what lies behind it, not the frame.
    let centre = cam.project(c).unwrap();
    assert_eq!(
        count_look(&image, centre, 2, GateLook::Next),
        0,
        "opening at {centre}"
    );
    // The second gate, further on, is drawn in the upcoming colour.
    let g2 = &track.gates[1];
    let top2 = cam.project(g2.center() + up * bar).unwrap();
    assert!(
        count_look(&image, top2, 1, GateLook::Upcoming) >= 3,
        "gate 2 top bar at {top2}"
    );
}

#[test]
fn top_down_frame_shows_all_seven_gates() {
    let airframe = Airframe::default_iris();
    let track = gazerace_track(&airframe);
    let size = UVec2::new(800, 720);
    let Some(mut shooter) = shooter(&track, &airframe, size) else {
        return;
    };
    let moment = start_moment(&track, &airframe);
    let (cam, image) = snap(&mut shooter, CameraKind::Top, &moment, &[]);
    assert_not_blank(&image);
    assert_eq!(track.gates.len(), 7);
    for (i, gate) in track.gates.iter().enumerate() {
        let p = cam.project(gate.center()).unwrap();
        let look = moment.gates[i];
        let n = count_look(&image, p, 2, look);
        assert!(
            n >= 8,
            "gate {} at {p}: {n}/25 pixels look {look:?}",
            gate.id
        );
    }
    // Open ground away from every gate has no gate colour (the check above can fail).
    let empty = cam.project(Vec3::new(-4.0, 22.0, 0.0)).unwrap();
    for look in [GateLook::Next, GateLook::Upcoming] {
        assert_eq!(count_look(&image, empty, 2, look), 0);
    }
}

#[test]
fn after_a_lap_the_top_view_shows_the_trail_and_every_gate_passed() {
    let airframe = Airframe::default_iris();
    let track = gazerace_track(&airframe);
    let size = UVec2::new(800, 720);
    let Some(mut shooter) = shooter(&track, &airframe, size) else {
        return;
    };
    let mut pilot = StickBot::new(&track, &airframe, StickBotParams::default(), 1);
    let f = film(
        &track,
        &airframe,
        &mut pilot,
        RunConfig::default(),
        400,
        None,
    );
    assert!(f.outcome.all_laps_completed(1));
    let last = f.moments.last().unwrap();
    assert!(
        last.gates.iter().all(|&g| g == GateLook::Passed),
        "{:?}",
        last.gates
    );
    let (cam, image) = snap(&mut shooter, CameraKind::Top, last, &f.trail);
    assert_not_blank(&image);
    for gate in &track.gates {
        let p = cam.project(gate.center()).unwrap();
        assert!(
            count_look(&image, p, 3, GateLook::Passed) >= 8,
            "gate {} at {p}",
            gate.id
        );
    }
    // The trail (cyan) is drawn where the drone flew, halfway through the lap.
    let mid = f.trail[f.trail.len() / 2];
    let p = cam.project(mid).unwrap();
    let cyan = |px: [u8; 4]| px[2] > 150 && px[1] > 120 && px[0] < 120;
    let hits = (-2..=2)
        .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
        .filter(|&(dx, dy)| {
            image
                .pixel((p.x as i32 + dx) as u32, (p.y as i32 + dy) as u32)
                .is_some_and(cyan)
        })
        .count();
    assert!(hits >= 3, "trail at {p}: {hits}/25 cyan pixels");
}

#[test]
fn chase_view_draws_the_drone_in_the_middle() {
    let airframe = Airframe::default_iris();
    let track = gazerace_track(&airframe);
    let size = UVec2::new(640, 480);
    let Some(mut shooter) = shooter(&track, &airframe, size) else {
        return;
    };
    let moment = Moment::hovering(
        &start_moment(&track, &airframe),
        &track,
        Vec3::new(2.0, 0.0, 1.5),
        0.0,
    );
    let (cam, image) = snap(&mut shooter, CameraKind::Chase, &moment, &[]);
    assert_not_blank(&image);
    let p = cam.project(moment.state.position).unwrap();
    let px = image.pixel(p.x as u32, p.y as u32).unwrap();
    let luma = (px[0] as u32 + px[1] as u32 + px[2] as u32) / 3;
    assert!(
        luma < 70,
        "the drone's dark body should cover {p}, found {px:?}"
    );
    // From the FPV camera (turned to open sky and ground) the airframe is not drawn over the view.
    let away = Moment::hovering(
        &start_moment(&track, &airframe),
        &track,
        Vec3::new(2.0, 0.0, 1.5),
        180.0,
    );
    let fpv = shooter.camera(CameraKind::Fpv, &CameraSettings::default(), &away);
    let image = shooter.shoot(&fpv, &away, &[], &[], true).unwrap().unwrap();
    let centre = image.pixel(320, 240).unwrap();
    assert!(
        centre.iter().take(3).map(|&c| c as u32).sum::<u32>() / 3 > 70,
        "{centre:?}"
    );
}
