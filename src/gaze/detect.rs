//! BlazeFace short-range decoding: SSD anchors, box and keypoint regression, sigmoid scores
//! and weighted non-maximum suppression, as MediaPipe's face_detection_short_range graph does.

use glam::Vec2;

/// Score below which a candidate is dropped.
pub const MIN_SCORE: f32 = 0.5;
/// Overlap (IoU) above which candidates are merged.
const NMS_IOU: f32 = 0.3;
/// Input side, px.
const INPUT: f32 = 128.0;

/// A detected face, in frame pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Confidence, 0..1.
    pub score: f32,
    /// Box centre, px.
    pub center: Vec2,
    /// Box size, px.
    pub size: Vec2,
    /// Six keypoints, px: the subject's right eye, left eye, nose tip, mouth, right ear, left ear.
    pub keypoints: [Vec2; 6],
}

/// The 896 anchor centres (0..1) of the short-range model: a 16×16 grid with 2 anchors per
/// cell (stride 8), then an 8×8 grid with 6 (three layers of stride 16), all of size 1.
pub fn anchors() -> Vec<Vec2> {
    let mut out = Vec::with_capacity(896);
    for (grid, per_cell) in [(16usize, 2usize), (8, 6)] {
        for y in 0..grid {
            for x in 0..grid {
                let c = Vec2::new(
                    (x as f32 + 0.5) / grid as f32,
                    (y as f32 + 0.5) / grid as f32,
                );
                out.extend(std::iter::repeat_n(c, per_cell));
            }
        }
    }
    out
}

/// Decodes the model's raw outputs (`regressors` 896×16, `classificators` 896) into faces, in
/// the 0..1 coordinates of the square the detector saw. Best first.
pub fn decode(anchors: &[Vec2], regressors: &[f32], scores: &[f32]) -> Vec<Detection> {
    let mut candidates = Vec::new();
    for (i, a) in anchors.iter().enumerate() {
        let Some(&raw) = scores.get(i) else { break };
        let score = 1.0 / (1.0 + (-raw.clamp(-100.0, 100.0)).exp());
        if score < MIN_SCORE {
            continue;
        }
        let r = &regressors[i * 16..i * 16 + 16];
        let p = |k: usize| *a + Vec2::new(r[k], r[k + 1]) / INPUT;
        candidates.push(Detection {
            score,
            center: p(0),
            size: Vec2::new(r[2], r[3]) / INPUT,
            keypoints: [p(4), p(6), p(8), p(10), p(12), p(14)],
        });
    }
    weighted_nms(candidates)
}

fn iou(a: &Detection, b: &Detection) -> f32 {
    let (a0, a1) = (a.center - a.size / 2.0, a.center + a.size / 2.0);
    let (b0, b1) = (b.center - b.size / 2.0, b.center + b.size / 2.0);
    let inter = (a1.min(b1) - a0.max(b0)).max(Vec2::ZERO);
    let i = inter.x * inter.y;
    let u = a.size.x * a.size.y + b.size.x * b.size.y - i;
    if u <= 0.0 { 0.0 } else { i / u }
}

/// MediaPipe's WEIGHTED suppression: each cluster of overlapping candidates becomes one
/// detection whose box and keypoints are the score-weighted mean, with the best score.
fn weighted_nms(mut c: Vec<Detection>) -> Vec<Detection> {
    c.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut out = Vec::new();
    while let Some(best) = c.first().copied() {
        let (cluster, rest): (Vec<Detection>, Vec<Detection>) =
            c.into_iter().partition(|d| iou(&best, d) > NMS_IOU);
        c = rest;
        let total: f32 = cluster.iter().map(|d| d.score).sum();
        let mean = |f: &dyn Fn(&Detection) -> Vec2| {
            cluster.iter().map(|d| f(d) * d.score).sum::<Vec2>() / total
        };
        let mut merged = best;
        merged.center = mean(&|d| d.center);
        merged.size = mean(&|d| d.size);
        for k in 0..6 {
            merged.keypoints[k] = mean(&|d| d.keypoints[k]);
        }
        out.push(merged);
    }
    out
}

impl Detection {
    /// Maps a detection from the detector's 0..1 square (`origin` = its top-left corner in the
    /// frame, `side` = its size, px) to frame pixels.
    pub fn to_frame(mut self, origin: Vec2, side: f32) -> Self {
        self.center = origin + self.center * side;
        self.size *= side;
        for k in &mut self.keypoints {
            *k = origin + *k * side;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn there_are_896_anchors_in_the_models_order() {
        let a = anchors();
        assert_eq!(a.len(), 896);
        assert_eq!(a[0], Vec2::splat(1.0 / 32.0));
        assert_eq!(a[1], a[0]);
        assert_eq!(
            a[512],
            Vec2::splat(1.0 / 16.0),
            "first cell of the 8×8 grid"
        );
        assert_eq!(a[895], Vec2::splat(15.0 / 16.0));
    }

    #[test]
    fn overlapping_candidates_merge_into_one_weighted_face() {
        let a = vec![Vec2::splat(0.5); 3];
        let mut reg = vec![0.0; 48];
        for (i, dx) in [0.0f32, 4.0, 60.0].iter().enumerate() {
            reg[i * 16] = *dx;
            reg[i * 16 + 2] = 32.0;
            reg[i * 16 + 3] = 32.0;
        }
        let dets = decode(&a, &reg, &[3.0, 3.0, 2.0]);
        assert_eq!(dets.len(), 2, "two near boxes merge; the far one stays");
        assert!((dets[0].center.x - (0.5 + 2.0 / 128.0)).abs() < 1e-6);
        assert!(
            decode(&a, &reg, &[-3.0, -3.0, -3.0]).is_empty(),
            "scores below 0.5"
        );
    }
}
