//! The window shell: winit's event loop around the [`App`], with the [`Gfx`] set up once.
//! Each frame reads as the wgpu examples do:
//!
//! 1. **update** — the devices and the attempt ([`App::update`]);
//! 2. **prepare** — a new track for the renderer if one was chosen, the scene's draw data into
//!    the renderer, the camera picture as an egui texture, then the screens run (they return
//!    [`Intent`]s) and egui tessellates;
//! 3. **encode** — the scene (or a clear) and the UI;
//! 4. **submit** and **present** (→ the screenshot of a scripted run's last frame);
//! 5. the frame's intents go to [`App::apply`].
//!
//! Keys and gamepad buttons become the same intents; F11 (fullscreen) stays here.

use super::app::{App, Scene};
use super::gfx::Gfx;
use super::intent::Intent;
use super::options::{GameError, PlayOptions};
use super::screens;
use crate::input::key_action;
use crate::render::{Camera, CameraKind, Frame};
use crate::scene::DronePose;
use std::path::Path;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Fullscreen, WindowId};

/// Opens the window and runs the game until it is closed (or a scripted run ends).
pub fn play(opts: PlayOptions) -> Result<(), GameError> {
    let event_loop = EventLoop::new().map_err(|e| GameError::Window(e.to_string()))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut shell = Shell {
        app: App::new(opts),
        gfx: None,
        last_frame: Instant::now(),
        fps: 0.0,
        frames: 0,
        started: Instant::now(),
        picture: None,
        screenshot_done: false,
    };
    event_loop
        .run_app(&mut shell)
        .map_err(|e| GameError::Window(e.to_string()))?;
    shell.app.into_result()
}

/// The game in its window.
struct Shell {
    app: App,
    gfx: Option<Gfx>,
    last_frame: Instant,
    /// Frames per second, smoothed.
    fps: f64,
    /// Frames drawn since the window opened, and when it opened: the frame rate a scripted
    /// run reports at its end.
    frames: u64,
    started: Instant,
    /// The camera picture as an egui texture, once there was one.
    picture: Option<egui::TextureHandle>,
    screenshot_done: bool,
}

impl Shell {
    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f64();
        self.last_frame = now;
        if dt > 0.0 {
            self.fps = if self.fps == 0.0 {
                1.0 / dt
            } else {
                self.fps * 0.95 + 0.05 / dt
            };
        }
        self.app.update(dt);
        self.app.expire_notices();
        let script = self.app.script_result();
        let shot = match &self.app.options().screenshot {
            Some(path) if script.is_some() && !self.screenshot_done => Some(path.clone()),
            _ => None,
        };
        match self.draw(shot.as_deref()) {
            Ok(intents) => {
                for i in intents {
                    self.app.apply(i);
                }
            }
            Err(e) => {
                self.app.stop(Err(e));
                event_loop.exit();
                return;
            }
        }
        self.frames += 1;
        if let Some(r) = script {
            if let Err(e) = &r {
                eprintln!("gazerace: {e}");
            }
            let wall_s = self.started.elapsed().as_secs_f64();
            eprintln!(
                "gazerace: {} frames in {wall_s:.1} s ({:.1} frames/s){}",
                self.frames,
                self.frames as f64 / wall_s.max(1e-9),
                self.app.eye_latency_summary().unwrap_or_default()
            );
            self.app.close(r);
            event_loop.exit();
            return;
        }
        let s = self.app.settings();
        if s.max_fps > 0 && !s.vsync {
            let frame = Duration::from_secs_f64(1.0 / s.max_fps as f64);
            if let Some(left) = frame.checked_sub(now.elapsed()) {
                std::thread::sleep(left);
            }
        }
    }

    /// Prepares, encodes, submits and presents one frame (and writes it to `shot` as PNG when
    /// given and there is a scene); returns what the screens asked for.
    fn draw(&mut self, shot: Option<&Path>) -> Result<Vec<Intent>, GameError> {
        let Some(gfx) = self.gfx.as_mut() else {
            return Ok(Vec::new());
        };
        if let Some(track) = self.app.take_scene_track()
            && let Err(e) = gfx.renderer.set_track(&gfx.gpu, &track)
        {
            self.app.show_problem(e.to_string());
        }
        if self.app.take_settings_change() {
            gfx.follow_settings(self.app.settings());
        }
        let Some(texture) = gfx.acquire() else {
            return Ok(Vec::new());
        };

        // Prepare: the scene, the camera picture, the screens.
        let scene = prepare_scene(gfx, &self.app);
        let picture = upload_picture(&gfx.egui_ctx, &mut self.picture, &mut self.app);
        let raw = gfx.egui_state.take_egui_input(&gfx.window);
        let nav = self.app.nav_frame();
        let view = self.app.view(self.fps, picture, &nav);
        let mut intents = Vec::new();
        let full = gfx.egui_ctx.run_ui(raw, |ui| {
            screens::show(ui.ctx(), &view, self.app.screen(), &mut intents)
        });
        self.app.end_nav_frame(nav);
        // egui may run a second pass (to size a new grid): its repeats are dropped.
        let intents = unique(intents);
        let ui = gfx.paint_ui(full);

        // Encode, submit, present.
        let frame_view = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let buffers = gfx.encode(&frame_view, scene, &ui);
        gfx.gpu.queue.submit(buffers);
        gfx.window.pre_present_notify();
        gfx.gpu.queue.present(texture);

        let written = match shot {
            Some(path) if scene => gfx.screenshot(path, &ui).map(|()| true),
            _ => Ok(false),
        };
        gfx.free_textures(&ui);
        self.screenshot_done |= written?;
        Ok(intents)
    }

    fn key(&mut self, code: KeyCode, pressed: bool, repeat: bool) {
        self.app.key(code, pressed);
        if !pressed || repeat {
            return;
        }
        if code == KeyCode::F11 {
            if let Some(g) = &self.gfx {
                let full = g.window.fullscreen().is_some();
                g.window
                    .set_fullscreen((!full).then_some(Fullscreen::Borderless(None)));
            }
        } else if let Some(a) = key_action(code) {
            self.app.apply(Intent::from(a));
        }
    }
}

/// Writes this frame's scene into the renderer: the attempt on screen, or the selected
/// track's backdrop from above. False when there is nothing to draw.
fn prepare_scene(gfx: &mut Gfx, app: &App) -> bool {
    let size = gfx.size();
    let cameras = &app.settings().camera_settings;
    match app.scene() {
        Scene::Race(race) => {
            let state = race.session.interpolated_state();
            let track = race.session.run().track();
            let camera = Camera::new(race.camera, &state, track, cameras, size);
            let drone = (race.camera != CameraKind::Fpv).then_some(DronePose {
                position: state.position,
                attitude: state.attitude,
                rotor_angles_rad: race.session.rotor_angles_rad(),
            });
            let frame = Frame {
                camera: &camera,
                drone,
                gates: race.session.gate_looks(),
                trail: race.session.trail(),
                ghost: &race.ghost,
            };
            gfx.renderer.prepare(&gfx.gpu.queue, &frame);
            true
        }
        Scene::Backdrop(track, moment) => {
            let camera = Camera::new(CameraKind::Top, &moment.state, track, cameras, size);
            let frame = Frame {
                camera: &camera,
                drone: None,
                gates: &[],
                trail: &[],
                ghost: &[],
            };
            gfx.renderer.prepare(&gfx.gpu.queue, &frame);
            true
        }
        Scene::Nothing => false,
    }
}

/// Uploads the eye camera's new picture, if there is one, and returns the texture to show.
fn upload_picture(
    ctx: &egui::Context,
    handle: &mut Option<egui::TextureHandle>,
    app: &mut App,
) -> Option<(egui::TextureId, egui::Vec2)> {
    if let Some(p) = app.eye_mut().take_new_picture() {
        let image = egui::ColorImage::from_rgba_unmultiplied(p.size, p.rgba);
        match handle.as_mut() {
            Some(h) => h.set(image, egui::TextureOptions::LINEAR),
            None => *handle = Some(ctx.load_texture("camera", image, egui::TextureOptions::LINEAR)),
        }
    }
    let h = handle.as_ref()?;
    Some((h.id(), h.size_vec2()))
}

/// `intents` without repeats, in order.
fn unique(intents: Vec<Intent>) -> Vec<Intent> {
    let mut out: Vec<Intent> = Vec::with_capacity(intents.len());
    for i in intents {
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out
}

impl ApplicationHandler for Shell {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        let app = &self.app;
        match Gfx::open(
            event_loop,
            app.options(),
            app.settings(),
            &app.first_scene_track(),
            app.airframe(),
        ) {
            Ok(g) => {
                self.gfx = Some(g);
                self.app.begin();
            }
            Err(e) => {
                eprintln!("gazerace: {e}");
                self.app.stop(Err(e));
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        let consumed = gfx.egui_state.on_window_event(&gfx.window, &event).consumed;
        match event {
            WindowEvent::CloseRequested => {
                self.app.close(Ok(()));
                event_loop.exit();
            }
            WindowEvent::Resized(size) => gfx.resize(size.width, size.height),
            WindowEvent::Focused(false) => self.app.release_keys(),
            WindowEvent::KeyboardInput { event, .. } => {
                if let PhysicalKey::Code(code) = event.physical_key {
                    let pressed = event.state == ElementState::Pressed;
                    // Text fields keep their keys; releases always reach the sticks.
                    if !consumed || !pressed {
                        self.key(code, pressed, event.repeat);
                    }
                }
            }
            WindowEvent::RedrawRequested => {
                self.frame(event_loop);
                if self.app.exit_requested() {
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.app.close(Ok(()));
    }
}
