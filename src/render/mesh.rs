//! CPU-side meshes: the static world of a track and the drone, built once and uploaded once.

use crate::airframe::Airframe;
use crate::track::{ObstacleShape, Track};
use glam::{Quat, Vec3};

/// One vertex of the opaque pipeline (`shaders/world.wgsl`, `VertexIn`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position in model space, m.
    pub position: [f32; 3],
    /// Unit normal in model space.
    pub normal: [f32; 3],
    /// Linear RGB base colour (ignored for ground and gate tags).
    pub color: [f32; 3],
    /// What the shader does with the vertex: see [`Tag`].
    pub tag: u32,
}

/// Vertex tags: the high byte is the kind, the low byte an index. Must match the constants at
/// the top of `shaders/world.wgsl`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tag;

impl Tag {
    /// Lit with the vertex colour.
    pub const PLAIN: u32 = 0x0000;
    /// The ground: procedural grid, arena tint and edge line.
    pub const GROUND: u32 = 0x0100;
    /// Unlit, full-bright vertex colour (gate numbers, the start arrow).
    pub const EMISSIVE: u32 = 0x0200;
    /// Gate frame `i`: colour and emission from the per-frame gate palette.
    pub const fn gate(i: usize) -> u32 {
        0x0300 | (i as u32 & 0xff)
    }
    /// Blade of rotor `r` (0–3): rotated about that rotor's hub by the per-frame blade angle.
    pub const fn rotor(r: usize) -> u32 {
        0x0400 | (r as u32 & 3)
    }
}

/// Triangles with an index list.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Counter-clockwise triangles seen from outside.
    pub indices: Vec<u32>,
}

/// Converts an sRGB colour (0–1 per channel, as designers pick them) to the linear colour the
/// shaders light.
pub fn srgb(r: f32, g: f32, b: f32) -> [f32; 3] {
    let lin = |c: f32| {
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    [lin(r), lin(g), lin(b)]
}

impl MeshData {
    /// A flat polygon (triangle or quad) with the given outward normal; the winding is fixed up
    /// so the front face is the one the normal points out of.
    pub fn polygon(&mut self, corners: &[Vec3], normal: Vec3, color: [f32; 3], tag: u32) {
        let base = self.vertices.len() as u32;
        for c in corners {
            self.vertices.push(Vertex {
                position: c.to_array(),
                normal: normal.to_array(),
                color,
                tag,
            });
        }
        let ccw = (corners[1] - corners[0])
            .cross(corners[2] - corners[0])
            .dot(normal)
            >= 0.0;
        for i in 1..corners.len() as u32 - 1 {
            if ccw {
                self.indices.extend([base, base + i, base + i + 1]);
            } else {
                self.indices.extend([base, base + i + 1, base + i]);
            }
        }
    }

    /// A box: centre, rotation (local → model) and half-extents along its local axes, m.
    pub fn cuboid(&mut self, center: Vec3, rotation: Quat, half: Vec3, color: [f32; 3], tag: u32) {
        for axis in 0..3 {
            for sign in [-1.0f32, 1.0] {
                let mut n = Vec3::ZERO;
                n[axis] = sign;
                let (u, v) = (Vec3::AXES[(axis + 1) % 3], Vec3::AXES[(axis + 2) % 3]);
                let (hn, hu, hv) = (half[axis], half[(axis + 1) % 3], half[(axis + 2) % 3]);
                let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .map(|(a, b)| center + rotation * (n * hn + u * (a * hu) + v * (b * hv)));
                self.polygon(&corners, rotation * n, color, tag);
            }
        }
    }

    /// A vertical cylinder (axis along model z) from its centre, radius and full height, m.
    pub fn cylinder(
        &mut self,
        center: Vec3,
        radius_m: f32,
        height_m: f32,
        segments: u32,
        color: [f32; 3],
        tag: u32,
    ) {
        let h = height_m / 2.0;
        let ring = |i: u32| {
            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
            Vec3::new(a.cos(), a.sin(), 0.0)
        };
        for i in 0..segments {
            let (d0, d1) = (ring(i), ring(i + 1));
            let n = (d0 + d1).normalize();
            let corners = [
                center + d0 * radius_m - Vec3::Z * h,
                center + d1 * radius_m - Vec3::Z * h,
                center + d1 * radius_m + Vec3::Z * h,
                center + d0 * radius_m + Vec3::Z * h,
            ];
            self.polygon(&corners, n, color, tag);
        }
        for sign in [-1.0f32, 1.0] {
            let cap: Vec<Vec3> = (0..segments)
                .map(|i| center + ring(i) * radius_m + Vec3::Z * (h * sign))
                .collect();
            self.polygon(&cap, Vec3::Z * sign, color, tag);
        }
    }

    /// Seven-segment digits of `text` (digits and spaces) on a plane: `origin` is the text's
    /// bottom-left corner, `right` and `up` are unit axes of the plane and the text faces
    /// `right × up`. Each character cell is `height_m × 0.6` wide.
    pub fn digits(
        &mut self,
        text: &str,
        origin: Vec3,
        right: Vec3,
        up: Vec3,
        height_m: f32,
        color: [f32; 3],
    ) {
        let (w, h, t) = (height_m * 0.6, height_m, height_m * 0.14);
        let normal = right.cross(up).normalize();
        // Segment rectangles (u0, v0, u1, v1) in a cell: a b c d e f g.
        let seg = [
            (0.0, h - t, w, h),
            (w - t, h / 2.0, w, h),
            (w - t, 0.0, w, h / 2.0),
            (0.0, 0.0, w, t),
            (0.0, 0.0, t, h / 2.0),
            (0.0, h / 2.0, t, h),
            (0.0, (h - t) / 2.0, w, (h + t) / 2.0),
        ];
        const MASKS: [u8; 10] = [
            0b0111111, 0b0000110, 0b1011011, 0b1001111, 0b1100110, 0b1101101, 0b1111101, 0b0000111,
            0b1111111, 0b1101111,
        ];
        for (cell, ch) in text.chars().enumerate() {
            let Some(d) = ch.to_digit(10) else { continue };
            let x0 = cell as f32 * (w + t * 2.0);
            for (s, &(u0, v0, u1, v1)) in seg.iter().enumerate() {
                if MASKS[d as usize] & (1 << s) == 0 {
                    continue;
                }
                let p = |u: f32, v: f32| origin + right * (x0 + u) + up * v + normal * 0.003;
                self.polygon(
                    &[p(u0, v0), p(u1, v0), p(u1, v1), p(u0, v1)],
                    normal,
                    color,
                    Tag::EMISSIVE,
                );
            }
        }
    }

    /// The width of `text` as [`MeshData::digits`] draws it, m.
    pub fn digits_width(text: &str, height_m: f32) -> f32 {
        let n = text.chars().count() as f32;
        n * height_m * 0.6 + (n - 1.0).max(0.0) * height_m * 0.28
    }
}

/// Half-size of the ground plane around the arena's centre, m: far enough to reach the fog.
const GROUND_HALF_M: f32 = 400.0;
/// Height of the gate number digits on the panel above each gate, m.
const DIGIT_HEIGHT_M: f32 = 0.32;
/// Height of the gate numbers painted on the ground (read in the top view), m.
const GROUND_DIGIT_HEIGHT_M: f32 = 0.9;

/// The static world of a track: ground, gate frames (tagged per gate), posts, number panels,
/// obstacles, the start pad and the bounds' corner poles.
pub fn world_mesh(track: &Track) -> MeshData {
    let mut m = MeshData::default();
    let ground_z = track.bounds.ground_z();
    let (bmin, bmax) = (Vec3::from(track.bounds.min), Vec3::from(track.bounds.max));
    let c = (bmin + bmax) / 2.0;
    let g = |x: f32, y: f32| Vec3::new(c.x + x * GROUND_HALF_M, c.y + y * GROUND_HALF_M, ground_z);
    m.polygon(
        &[g(-1.0, -1.0), g(1.0, -1.0), g(1.0, 1.0), g(-1.0, 1.0)],
        Vec3::Z,
        [0.0; 3],
        Tag::GROUND,
    );

    let post = srgb(0.55, 0.55, 0.58);
    let panel = srgb(0.08, 0.08, 0.1);
    let digit = srgb(1.0, 1.0, 1.0);
    for (i, gate) in track.gates.iter().enumerate() {
        let rot = gate.rotation();
        for (center, half) in gate.frame_boxes() {
            m.cuboid(center, rot, half, [1.0; 3], Tag::gate(i));
        }
        for (center, half) in gate.post_boxes(ground_z) {
            m.cuboid(center, rot, half, post, Tag::PLAIN);
        }
        // The gate's position(s) in the flying order, on a panel above the top bar, readable
        // from both sides.
        let label: Vec<String> = track
            .order
            .iter()
            .enumerate()
            .filter(|(_, p)| p.gate_id() == gate.id)
            .map(|(k, _)| (k + 1).to_string())
            .collect();
        let label = label.join(" ");
        let text_w = MeshData::digits_width(&label, DIGIT_HEIGHT_M);
        let half = Vec3::new(0.03, text_w / 2.0 + 0.12, DIGIT_HEIGHT_M / 2.0 + 0.1);
        let panel_c = gate.center() + Vec3::Z * (gate.outer_half_m() + half.z);
        m.cuboid(panel_c, rot, half, panel, Tag::PLAIN);
        for side in [-1.0f32, 1.0] {
            // side −1: the face an approaching drone sees (normal against travel).
            let normal = gate.normal() * side;
            let right = normal.cross(Vec3::Z) * -1.0;
            let origin = panel_c + normal * half.x
                - right * (text_w / 2.0)
                - Vec3::Z * (DIGIT_HEIGHT_M / 2.0);
            m.digits(&label, origin, right, Vec3::Z, DIGIT_HEIGHT_M, digit);
        }
        // A gate-coloured mark on the ground under the gate and its number painted beside it,
        // reading north-up: what the top-down view shows of a gate.
        let under = Vec3::new(gate.center[0], gate.center[1], ground_z + 0.01);
        let mark_half = Vec3::new(0.3, gate.outer_half_m(), 0.005);
        m.cuboid(under, rot, mark_half, [1.0; 3], Tag::gate(i));
        let w = MeshData::digits_width(&label, GROUND_DIGIT_HEIGHT_M);
        let beside = under + gate.lateral() * (gate.outer_half_m() + 0.6 + w / 2.0)
            - Vec3::new(w / 2.0, GROUND_DIGIT_HEIGHT_M / 2.0, 0.0);
        m.digits(
            &label,
            beside,
            Vec3::X,
            Vec3::Y,
            GROUND_DIGIT_HEIGHT_M,
            digit,
        );
    }

    let concrete = srgb(0.62, 0.6, 0.56);
    for o in &track.obstacles {
        let center = Vec3::from(o.center);
        match o.shape {
            ObstacleShape::Box { size_m } => {
                let rot = Quat::from_rotation_z(o.heading_deg.to_radians());
                m.cuboid(center, rot, Vec3::from(size_m) / 2.0, concrete, Tag::PLAIN);
            }
            ObstacleShape::Pillar { radius_m, height_m } => {
                m.cylinder(center, radius_m, height_m, 32, concrete, Tag::PLAIN);
            }
        }
    }

    // Start pad with an arrow along the start heading.
    let start = track.start_position();
    let pad_z = ground_z + 0.01;
    let heading = track.start.heading_deg.to_radians();
    let rot = Quat::from_rotation_z(heading);
    m.cuboid(
        Vec3::new(start.x, start.y, pad_z),
        rot,
        Vec3::new(0.5, 0.5, 0.01),
        srgb(0.2, 0.2, 0.24),
        Tag::PLAIN,
    );
    let a =
        |x: f32, y: f32| Vec3::new(start.x, start.y, pad_z + 0.012) + rot * Vec3::new(x, y, 0.0);
    let arrow = srgb(0.2, 0.9, 1.0);
    m.polygon(
        &[a(-0.3, -0.06), a(0.1, -0.06), a(0.1, 0.06), a(-0.3, 0.06)],
        Vec3::Z,
        arrow,
        Tag::EMISSIVE,
    );
    m.polygon(
        &[a(0.1, -0.18), a(0.38, 0.0), a(0.1, 0.18)],
        Vec3::Z,
        arrow,
        Tag::EMISSIVE,
    );

    // Corner poles of the arena's bounds.
    let pole = srgb(0.95, 0.45, 0.1);
    let height = bmax.z - ground_z;
    for (x, y) in [
        (bmin.x, bmin.y),
        (bmax.x, bmin.y),
        (bmax.x, bmax.y),
        (bmin.x, bmax.y),
    ] {
        let center = Vec3::new(x, y, ground_z + height / 2.0);
        m.cuboid(
            center,
            Quat::IDENTITY,
            Vec3::new(0.06, 0.06, height / 2.0),
            pole,
            Tag::EMISSIVE,
        );
    }
    m
}

/// The drone in its body frame (x forward, y left, z up): a body, four arms (red at the front,
/// grey at the back, as on real airframes), motors and two-blade propellers tagged per rotor.
pub fn drone_mesh(airframe: &Airframe) -> MeshData {
    let mut m = MeshData::default();
    let body = Vec3::from(airframe.body_size_m);
    let shell = srgb(0.15, 0.16, 0.18);
    m.cuboid(
        Vec3::ZERO,
        Quat::IDENTITY,
        Vec3::new(body.x * 0.22, body.y * 0.14, body.z * 0.35),
        shell,
        Tag::PLAIN,
    );
    m.cuboid(
        Vec3::new(body.x * 0.22, 0.0, body.z * 0.1),
        Quat::IDENTITY,
        Vec3::new(0.015, 0.02, 0.02),
        srgb(0.02, 0.02, 0.02),
        Tag::PLAIN,
    );
    for (r, hub) in airframe.rotor_positions().into_iter().enumerate() {
        let arm_color = if hub.x > 0.0 {
            srgb(0.85, 0.12, 0.1)
        } else {
            srgb(0.7, 0.7, 0.72)
        };
        let flat = Vec3::new(hub.x, hub.y, 0.0);
        let len = flat.length();
        let yaw = Quat::from_rotation_z(hub.y.atan2(hub.x));
        m.cuboid(
            flat / 2.0,
            yaw,
            Vec3::new(len / 2.0, 0.012, 0.008),
            arm_color,
            Tag::PLAIN,
        );
        m.cylinder(hub, 0.02, 0.03, 12, srgb(0.3, 0.3, 0.32), Tag::PLAIN);
        let blade = Vec3::new(airframe.prop_radius_m, 0.014, 0.003);
        m.cuboid(
            hub + Vec3::Z * 0.02,
            Quat::IDENTITY,
            blade,
            srgb(0.05, 0.05, 0.06),
            Tag::rotor(r),
        );
    }
    m
}
