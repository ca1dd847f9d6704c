//! Draws what the pipeline sees onto a frame: the face mesh, the eye crop, the iris and its
//! contour, the eq. (1) edge points, and gauges of the ratios (horizontal and vertical iris
//! position, openness, brow height) along the bottom.

use super::crop::RgbFrame;
use super::face::Face;
use super::features::{Features, idx};
use glam::Vec2;

fn put(f: &mut RgbFrame, x: i32, y: i32, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < f.width && (y as u32) < f.height {
        let i = ((y as u32 * f.width + x as u32) * 3) as usize;
        f.data[i..i + 3].copy_from_slice(&c);
    }
}

fn dot(f: &mut RgbFrame, p: Vec2, r: i32, c: [u8; 3]) {
    for dy in -r..=r {
        for dx in -r..=r {
            if dx * dx + dy * dy <= r * r {
                put(f, p.x.round() as i32 + dx, p.y.round() as i32 + dy, c);
            }
        }
    }
}

fn line(f: &mut RgbFrame, a: Vec2, b: Vec2, c: [u8; 3]) {
    let n = (b - a).length().ceil().max(1.0) as i32;
    for k in 0..=n {
        let p = a + (b - a) * (k as f32 / n as f32);
        put(f, p.x.round() as i32, p.y.round() as i32, c);
    }
}

fn rect(f: &mut RgbFrame, x0: i32, y0: i32, x1: i32, y1: i32, c: [u8; 3]) {
    for y in y0..y1 {
        for x in x0..x1 {
            put(f, x, y, c);
        }
    }
}

/// Draws the face (if any) and the ratio gauges onto `frame`.
pub fn draw(frame: &mut RgbFrame, face: Option<&Face>, features: Option<&Features>) {
    let Some(face) = face else {
        // "No face": a red frame border.
        let (w, h) = (frame.width as i32, frame.height as i32);
        for (x0, y0, x1, y1) in [
            (0, 0, w, 4),
            (0, h - 4, w, h),
            (0, 0, 4, h),
            (w - 4, 0, w, h),
        ] {
            rect(frame, x0, y0, x1, y1, [220, 30, 30]);
        }
        return;
    };
    for p in &face.landmarks {
        put(frame, p.x.round() as i32, p.y.round() as i32, [60, 220, 90]);
    }
    let roi = face.right_eye.roi;
    let corners = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y].map(|c| roi.to_frame(c));
    for k in 0..4 {
        line(frame, corners[k], corners[(k + 1) % 4], [90, 160, 255]);
    }
    for eye in std::iter::once(&face.right_eye).chain(face.left_eye.as_ref()) {
        for k in 0..4 {
            line(
                frame,
                eye.iris_contour[k],
                eye.iris_contour[(k + 1) % 4],
                [40, 230, 240],
            );
        }
        dot(frame, eye.iris_center, 1, [255, 40, 40]);
    }
    for i in [idx::OUTER, idx::INNER] {
        dot(frame, face.point(i), 2, [255, 220, 40]);
    }
    for i in [idx::UPPER_LID, idx::LOWER_LID] {
        dot(frame, face.point(i), 2, [240, 60, 240]);
    }
    dot(frame, face.point(idx::BROW), 2, [255, 140, 0]);
    let Some(f) = features else { return };
    // Gauges: a bar per ratio along the bottom, the marker at the value (0..1 across).
    let (w, h) = (frame.width as i32, frame.height as i32);
    let gauges = [
        (f.horizontal, [255, 220, 40]),
        ((f.vertical * 4.0 + 0.5), [40, 230, 240]),
        (f.openness * 2.0, [240, 60, 240]),
        (f.brow, [255, 140, 0]),
    ];
    for (k, (v, c)) in gauges.into_iter().enumerate() {
        let y0 = h - 12 * (k as i32 + 1);
        rect(frame, 8, y0, w / 3, y0 + 8, [30, 30, 30]);
        let x = 8 + ((w / 3 - 8) as f32 * v.clamp(0.0, 1.0)) as i32;
        rect(frame, x - 2, y0, x + 2, y0 + 8, c);
    }
}
