//! Cameras: FPV (on the drone, with up-tilt), chase, and top-down (the paper's trajectory view).
//! Pure math, no GPU: tests use [`Camera::project`] to know where a world point must appear.

use crate::control::DroneState;
use crate::track::Track;
use glam::camera::rh::{proj::directx, view::look_to_mat4};
use glam::{Mat4, UVec2, Vec2, Vec3};
use std::str::FromStr;

/// Which view to render.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum CameraKind {
    /// First-person view from the drone's nose camera.
    #[default]
    Fpv,
    /// Behind and above the drone, following its heading.
    Chase,
    /// Straight down over the whole arena, north (+y) up, orthographic.
    Top,
}

impl CameraKind {
    /// The next camera in the cycle FPV → chase → top → FPV.
    pub fn next(self) -> Self {
        match self {
            Self::Fpv => Self::Chase,
            Self::Chase => Self::Top,
            Self::Top => Self::Fpv,
        }
    }

    /// A short name for menus and the HUD.
    pub fn label(self) -> &'static str {
        match self {
            Self::Fpv => "FPV",
            Self::Chase => "chase",
            Self::Top => "top-down",
        }
    }
}

/// A camera name that is not one of [`CameraKind`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown camera `{0}` (fpv, chase, top)")]
pub struct UnknownCamera(pub String);

impl FromStr for CameraKind {
    type Err = UnknownCamera;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "fpv" => Ok(Self::Fpv),
            "chase" => Ok(Self::Chase),
            "top" => Ok(Self::Top),
            _ => Err(UnknownCamera(s.to_owned())),
        }
    }
}

/// Camera settings a pilot can change.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct CameraSettings {
    /// FPV camera up-tilt above the body's x axis, degrees (racing pilots fly 20–40°).
    pub fpv_uptilt_deg: f32,
    /// FPV horizontal field of view, degrees.
    pub fpv_fov_deg: f32,
    /// Chase camera distance behind the drone, m.
    pub chase_distance_m: f32,
    /// Chase camera height above the drone, m.
    pub chase_height_m: f32,
    /// Chase camera horizontal field of view, degrees.
    pub chase_fov_deg: f32,
}

impl Default for CameraSettings {
    fn default() -> Self {
        Self {
            fpv_uptilt_deg: 15.0,
            fpv_fov_deg: 110.0,
            chase_distance_m: 3.5,
            chase_height_m: 1.2,
            chase_fov_deg: 80.0,
        }
    }
}

/// FPV camera mount in the body frame (nose, slightly above the centre of mass), m.
const FPV_MOUNT_M: Vec3 = Vec3::new(0.12, 0.0, 0.04);
/// Near and far planes of the perspective cameras, m.
const NEAR_M: f32 = 0.05;
const FAR_M: f32 = 600.0;
/// Margin around the arena in the top view (fraction of its size).
const TOP_MARGIN: f32 = 0.04;
/// Height of the top camera above the arena's ceiling, m.
const TOP_HEIGHT_M: f32 = 20.0;

/// A camera for one frame: where it is, its view and projection, and the image size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position, m (for the top view: its position above the arena).
    pub eye: Vec3,
    /// World → view.
    pub view: Mat4,
    /// View → clip, wgpu depth range 0..1.
    pub proj: Mat4,
    /// Image size, px.
    pub size_px: UVec2,
    /// Which view this is.
    pub kind: CameraKind,
    /// Size of one pixel at 1 m distance (perspective) or everywhere (orthographic), m.
    pixel_m: f32,
}

impl Camera {
    /// The camera of `kind` for a drone in `state` over `track`.
    pub fn new(
        kind: CameraKind,
        state: &DroneState,
        track: &Track,
        settings: &CameraSettings,
        size_px: UVec2,
    ) -> Self {
        match kind {
            CameraKind::Fpv => Self::fpv(state, settings, size_px),
            CameraKind::Chase => Self::chase(state, track, settings, size_px),
            CameraKind::Top => Self::top(track, size_px),
        }
    }

    /// The drone's FPV camera: mounted on the nose, tilted up by the setting, rolling and
    /// pitching with the airframe as a real FPV camera does.
    pub fn fpv(state: &DroneState, settings: &CameraSettings, size_px: UVec2) -> Self {
        let tilt = settings.fpv_uptilt_deg.to_radians();
        let forward = state.attitude * Vec3::new(tilt.cos(), 0.0, tilt.sin());
        let up = state.attitude * Vec3::new(-tilt.sin(), 0.0, tilt.cos());
        let eye = state.position + state.attitude * FPV_MOUNT_M;
        Self::perspective(
            CameraKind::Fpv,
            eye,
            forward,
            up,
            settings.fpv_fov_deg,
            size_px,
        )
    }

    /// A chase camera behind and above the drone along its heading (yaw only, so it does not
    /// roll), kept above the ground.
    pub fn chase(
        state: &DroneState,
        track: &Track,
        settings: &CameraSettings,
        size_px: UVec2,
    ) -> Self {
        let yaw = state.yaw();
        let heading = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
        let mut eye = state.position - heading * settings.chase_distance_m
            + Vec3::Z * settings.chase_height_m;
        eye.z = eye.z.max(track.bounds.ground_z() + 0.3);
        let target = state.position + heading * 1.5;
        Self::perspective(
            CameraKind::Chase,
            eye,
            target - eye,
            Vec3::Z,
            settings.chase_fov_deg,
            size_px,
        )
    }

    /// The top-down orthographic view of the whole arena (its bounds plus a margin), +x to the
    /// right and +y up in the image.
    pub fn top(track: &Track, size_px: UVec2) -> Self {
        let (min, max) = (Vec3::from(track.bounds.min), Vec3::from(track.bounds.max));
        let center = (min + max) / 2.0;
        let aspect = aspect(size_px);
        let extent = (max - min).truncate() * (0.5 + TOP_MARGIN);
        let (half_w, half_h) = if extent.x / extent.y > aspect {
            (extent.x, extent.x / aspect)
        } else {
            (extent.y * aspect, extent.y)
        };
        let eye = Vec3::new(center.x, center.y, max.z + TOP_HEIGHT_M);
        let view = look_to_mat4(eye, -Vec3::Z, Vec3::Y);
        let depth = max.z - min.z + 2.0 * TOP_HEIGHT_M;
        let proj = directx::orthographic(-half_w, half_w, -half_h, half_h, 0.1, depth);
        Self {
            eye,
            view,
            proj,
            size_px,
            kind: CameraKind::Top,
            pixel_m: 2.0 * half_h / size_px.y.max(1) as f32,
        }
    }

    fn perspective(
        kind: CameraKind,
        eye: Vec3,
        forward: Vec3,
        up: Vec3,
        hfov_deg: f32,
        size_px: UVec2,
    ) -> Self {
        let aspect = aspect(size_px);
        let half_h = (hfov_deg.clamp(10.0, 170.0).to_radians() / 2.0).tan() / aspect;
        let vfov = 2.0 * half_h.atan();
        Self {
            eye,
            view: look_to_mat4(eye, forward.normalize(), up),
            proj: directx::perspective(vfov, aspect, NEAR_M, FAR_M),
            size_px,
            kind,
            pixel_m: 2.0 * half_h / size_px.y.max(1) as f32,
        }
    }

    /// True for the orthographic top view.
    pub fn orthographic(&self) -> bool {
        self.kind == CameraKind::Top
    }

    /// World → clip.
    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }

    /// Where a world point lands in the image, px (x right, y down, origin top-left), or `None`
    /// when it is behind the camera or outside the depth range. Points outside the image are
    /// returned (with coordinates beyond the size) so callers can decide.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        let clip = self.view_proj() * p.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        if !(0.0..=1.0).contains(&ndc.z) {
            return None;
        }
        let size = self.size_px.as_vec2();
        Some(Vec2::new(
            (ndc.x + 1.0) / 2.0 * size.x,
            (1.0 - ndc.y) / 2.0 * size.y,
        ))
    }

    /// The width of one pixel at world point `p`, m: used to keep lines a few pixels wide.
    pub fn pixel_size_at(&self, p: Vec3) -> f32 {
        if self.orthographic() {
            self.pixel_m
        } else {
            self.pixel_m * (p - self.eye).length()
        }
    }
}

fn aspect(size_px: UVec2) -> f32 {
    size_px.x.max(1) as f32 / size_px.y.max(1) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    fn hover(position: Vec3, yaw_deg: f32) -> DroneState {
        DroneState {
            position,
            velocity: Vec3::ZERO,
            attitude: Quat::from_rotation_z(yaw_deg.to_radians()),
            body_rates: Vec3::ZERO,
            height_m: position.z,
            on_ground: false,
        }
    }

    #[test]
    fn fpv_projects_a_point_ahead_to_the_centre_column_and_below_the_middle() {
        let s = CameraSettings::default();
        let cam = Camera::fpv(
            &hover(Vec3::new(0.0, 0.0, 2.0), 90.0),
            &s,
            UVec2::new(640, 480),
        );
        // 10 m ahead (+y at yaw 90°) at the camera's height: centred horizontally; the up-tilt
        // puts it below the image centre.
        let p = cam.project(Vec3::new(0.0, 10.0, 2.04)).unwrap();
        assert!((p.x - 320.0).abs() < 0.5, "{p}");
        assert!(p.y > 240.0, "{p}");
        // A point to the drone's left (−x at yaw 90°) lands left of centre.
        assert!(cam.project(Vec3::new(-3.0, 10.0, 2.0)).unwrap().x < 320.0);
        assert!(cam.project(Vec3::new(0.0, -10.0, 2.0)).is_none(), "behind");
    }

    #[test]
    fn top_view_keeps_north_up_and_fits_the_bounds() {
        let track = Track::from_ron_str(
            r#"Track(name: "t", bounds: (min: (0.0, 0.0, 0.0), max: (40.0, 20.0, 8.0)),
               start: (position: (1.0, 1.0, 0.0)), gates: [(id: "a", center: (20.0, 10.0, 2.0))],
               order: [Forward("a")])"#,
            std::path::Path::new("t.ron"),
            0.5,
        )
        .unwrap();
        let cam = Camera::top(&track, UVec2::new(800, 400));
        let sw = cam.project(Vec3::new(0.0, 0.0, 0.0)).unwrap();
        let ne = cam.project(Vec3::new(40.0, 20.0, 0.0)).unwrap();
        assert!(sw.x > 0.0 && sw.y < 400.0 && ne.x < 800.0 && ne.y > 0.0);
        assert!(ne.x > sw.x && ne.y < sw.y, "x right, y up");
        let c = cam.project(Vec3::new(20.0, 10.0, 5.0)).unwrap();
        assert!((c - Vec2::new(400.0, 200.0)).length() < 0.5, "{c}");
    }
}
