//! The virtual pilot: a synthetic webcam whose rendered face performs eye actions with known
//! ground truth, for the real gaze pipeline to read (MediaPipe's canonical face mesh,
//! textured from a real photo, with eyeballs, lids, brows and a head that move).
//!
//! - [`actor`] — a [`Person`] performing intended actions over time: saccades, jitter,
//!   blinks, head sway.
//! - [`camera`] — a [`VirtualCamera`]: a person in front of a webcam, filmed on a given clock,
//!   each frame with its ground truth.
//! - [`eval`] — virtual calibration and the labelled test set, scored frame by frame.
//! - [`face`] — the face as geometry: mesh, identity, [`Expression`], posing.
//! - [`source`] — the virtual pilot as a frame source (`--input virtual[:SEED]`).
//! - [`eye_bot`] — the closed loop: the gaze bot's decisions performed by the face and read by
//!   the real pipeline (`bench --pilot eye-bot`).
//! - [`live`] — the virtual person flying in the game, in real time, through the gaze link.
//! - [`report`] — the evaluation's tables and confusion-matrix picture.
//! - [`raster`] — the CPU rasteriser: a frame of the posed face through a [`Webcam`], and the
//!   [`Truth`] of where its irises and eye corners are; its photo texture (`texture`), the
//!   lens's blur (`blur`) and the sensor's noise and kept buffers ([`sensor`]) beside it.
//!
//! Outside the core: nothing in `track`, `sim`, `control`, `race`, `pilot` or `run` uses it.

pub mod actor;
mod blur;
pub mod camera;
pub mod eval;
pub mod eye_bot;
pub mod face;
pub mod live;
pub mod raster;
pub mod report;
pub mod sensor;
pub mod source;
mod texture;

pub use actor::{Actor, Person};
pub use camera::{VIRTUAL_FPS, VirtualCamera, VirtualFrame};
pub use face::{Expression, FaceError, FaceRig, Identity};
pub use raster::{Look, Truth, Webcam, render, render_with};
pub use sensor::Sensor;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use glam::Vec2;

    fn frame(e: &Expression) -> (crate::gaze::RgbFrame, Truth) {
        let rig = FaceRig::astronaut().unwrap();
        render(
            &rig,
            e,
            &Webcam::default(),
            &Look::default(),
            &mut Rng::new(1),
        )
    }

    #[test]
    fn the_mesh_loads_with_its_eye_openings_removed() {
        let m = face::FaceMesh::canonical().unwrap();
        assert_eq!(m.vertices_cm.len(), 468);
        assert!(
            m.triangles.len() < 898 && m.triangles.len() > 850,
            "{}",
            m.triangles.len()
        );
    }

    #[test]
    fn the_iris_lands_where_the_eyeball_turns_it() {
        let centre = frame(&Expression::default()).1;
        let right = frame(&Expression {
            gaze_right_deg: 30.0,
            ..Default::default()
        })
        .1;
        let up = frame(&Expression {
            gaze_up_deg: 20.0,
            ..Default::default()
        })
        .1;
        for k in 0..2 {
            // Looking to the pilot's right moves the iris to the image's left; up is up.
            assert!(
                right.iris_px[k].x < centre.iris_px[k].x - 3.0,
                "{right:?} {centre:?}"
            );
            assert!(up.iris_px[k].y < centre.iris_px[k].y - 2.0);
            let [a, b] = centre.corners_px[k];
            let mid = (a + b) / 2.0;
            assert!(centre.iris_px[k].distance(mid) < 0.25 * a.distance(b));
        }
        assert!(centre.face_in_frame);
    }

    #[test]
    fn frames_are_deterministic_and_the_face_is_drawn() {
        let e = Expression::default();
        let (a, t) = frame(&e);
        let (b, _) = frame(&e);
        assert_eq!(a.data, b.data);
        // The iris is darker than the skin beside the eye.
        let px = |p: Vec2| {
            let i = ((p.y as u32 * a.width + p.x as u32) * 3) as usize;
            a.data[i] as u32 + a.data[i + 1] as u32 + a.data[i + 2] as u32
        };
        let [outer, inner] = t.corners_px[0];
        let cheek = (outer + inner) / 2.0 + Vec2::new(0.0, outer.distance(inner) * 0.8);
        assert!(
            px(t.iris_px[0]) + 60 < px(cheek),
            "{} vs {}",
            px(t.iris_px[0]),
            px(cheek)
        );
    }
}
