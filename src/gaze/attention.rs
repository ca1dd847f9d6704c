//! MediaPipe's face mesh with attention (`face_landmark_with_attention.tflite`, the model of its
//! Face Mesh solution with `refine_landmarks`): one pass over the 192 px face crop gives the
//! 468-point mesh and, from 16 × 16 crops of an inner 48 × 48 feature map, both eyes' 71-point
//! contours, their 5-point irises and the lips. In LiteRT it costs about 0.6× the face mesh and
//! iris models run one after the other (README, "Speed"), because the eyes are refined on
//! features the mesh already computed instead of on a fresh 64 px crop.
//!
//! The model holds three custom operations, version 2, that LiteRT does not ship; they are
//! written here as MediaPipe defines them (`mediapipe/util/tflite/operations/`), on plain
//! slices, so that the LiteRT engine can run them as custom kernels ([`super::litert`]):
//! - `Landmarks2TransformMatrix`: the 4 × 4 matrix that maps a 16 × 16 crop to feature-map
//!   positions, from a box around some landmarks, turned by the line through two of them;
//! - `TransformTensorBilinear`: that crop, sampled bilinearly (zero outside);
//! - `TransformLandmarks`: crop points mapped back by the matrix.

/// The model, as the mediapipe 0.10.21 wheel ships it (`assets/models/`, Apache-2.0).
pub const MODEL: &[u8] = include_bytes!("../../assets/models/face_landmark_with_attention.tflite");
/// Its file name, for messages.
pub const FILE_NAME: &str = "face_landmark_with_attention.tflite";

/// The operation names, as the model's operator codes spell them.
pub const LANDMARKS_TO_MATRIX: &str = "Landmarks2TransformMatrix";
/// See [`LANDMARKS_TO_MATRIX`].
pub const TRANSFORM_TENSOR: &str = "TransformTensorBilinear";
/// See [`LANDMARKS_TO_MATRIX`].
pub const TRANSFORM_LANDMARKS: &str = "TransformLandmarks";

/// The largest crop side an option may ask for, cells (the model's are 16).
const MAX_CROP: usize = 1024;

/// A 4 × 4 matrix, row-major (the operations' tensor layout).
pub type Matrix = [f32; 16];

/// The options of one `Landmarks2TransformMatrix` node (its flexbuffer map).
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixOptions {
    /// The landmarks whose rotated bounding box is the crop (each index once or more).
    pub subset: Vec<usize>,
    /// The crop's rotation is that of the line from this landmark…
    pub left_rotation_idx: usize,
    /// …to this one.
    pub right_rotation_idx: usize,
    /// The angle that line should have in the crop, rad.
    pub target_rotation_rad: f32,
    /// Crop size, feature-map cells.
    pub output_width: usize,
    /// See [`MatrixOptions::output_width`].
    pub output_height: usize,
    /// The box scaled by this across…
    pub scale_x: f32,
    /// …and down.
    pub scale_y: f32,
}

impl MatrixOptions {
    /// Reads a node's custom options; an error names what is missing or wrong.
    pub fn parse(bytes: &[u8]) -> Result<Self, String> {
        let root = flexbuffers::Reader::get_root(bytes).map_err(|e| e.to_string())?;
        let map = root.get_map().map_err(|e| e.to_string())?;
        let int = |key: &str| -> Result<i64, String> {
            map.index(key)
                .map_err(|e| format!("{key}: {e}"))
                .map(|r| r.as_i64())
        };
        let index = |key: &str| -> Result<usize, String> {
            usize::try_from(int(key)?).map_err(|_| format!("{key}: negative"))
        };
        let float = |key: &str| -> Result<f32, String> {
            map.index(key)
                .map_err(|e| format!("{key}: {e}"))
                .map(|r| r.as_f64() as f32)
        };
        let subset = map
            .index("subset_idxs")
            .map_err(|e| format!("subset_idxs: {e}"))?
            .as_vector()
            .iter()
            .map(|r| usize::try_from(r.as_i64()).map_err(|_| "subset_idxs: negative".to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        let o = Self {
            subset,
            left_rotation_idx: index("left_rotation_idx")?,
            right_rotation_idx: index("right_rotation_idx")?,
            target_rotation_rad: float("target_rotation_radians")?,
            output_width: index("output_width")?,
            output_height: index("output_height")?,
            scale_x: float("scale_x")?,
            scale_y: float("scale_y")?,
        };
        if o.subset.is_empty()
            || !(1..=MAX_CROP).contains(&o.output_width)
            || !(1..=MAX_CROP).contains(&o.output_height)
        {
            return Err("an empty subset, or a crop of no or too many cells".into());
        }
        if !(o.scale_x > 0.0 && o.scale_y > 0.0) {
            return Err("a scale that is not positive".into());
        }
        Ok(o)
    }
}

/// The crop size (width, height) of a `TransformTensorBilinear` node's options.
pub fn crop_size(bytes: &[u8]) -> Result<(usize, usize), String> {
    let root = flexbuffers::Reader::get_root(bytes).map_err(|e| e.to_string())?;
    let map = root.get_map().map_err(|e| e.to_string())?;
    let get = |key: &str| -> Result<usize, String> {
        let v = map.index(key).map_err(|e| format!("{key}: {e}"))?.as_i64();
        usize::try_from(v)
            .ok()
            .filter(|v| (1..=MAX_CROP).contains(v))
            .ok_or(format!("{key}: {v}"))
    };
    Ok((get("output_width")?, get("output_height")?))
}

/// `a · b`, 4 × 4, summed in MediaPipe's order.
fn mul(a: &Matrix, b: &Matrix) -> Matrix {
    let mut out = [0.0; 16];
    for r in 0..4 {
        for c in 0..4 {
            let mut sum = 0.0;
            for k in 0..4 {
                sum += a[r * 4 + k] * b[k * 4 + c];
            }
            out[r * 4 + c] = sum;
        }
    }
    out
}

/// `Landmarks2TransformMatrix` (version 2) on `landmarks` (x, y, z per point, feature-map
/// cells; the model's input is 468 such points): the box around `subset`, in the frame turned
/// so that the rotation line lies at the target angle, scaled, as the matrix from crop cells to
/// feature-map cells.
pub fn landmarks_to_matrix(o: &MatrixOptions, landmarks: &[f32]) -> Result<Matrix, String> {
    let point = |i: usize| -> Result<(f32, f32), String> {
        i.checked_mul(3)
            .and_then(|at| landmarks.get(at..at + 2))
            .map(|p| (p[0], p[1]))
            .ok_or(format!("landmark {i} of {}", landmarks.len() / 3))
    };
    let (l, r) = (point(o.left_rotation_idx)?, point(o.right_rotation_idx)?);
    let rotation = o.target_rotation_rad - (r.1 - l.1).atan2(r.0 - l.0);
    let (s, c) = rotation.sin_cos();
    let (mut lo, mut hi) = ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN));
    for &i in &o.subset {
        let (x, y) = point(i)?;
        let (rx, ry) = (c * x - s * y, s * x + c * y);
        lo = (lo.0.min(rx), lo.1.min(ry));
        hi = (hi.0.max(rx), hi.1.max(ry));
    }
    let (width, height) = (hi.0 - lo.0, hi.1 - lo.1);
    let middle = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    // Back through the inverse rotation.
    let (si, ci) = (-rotation).sin_cos();
    let center = (ci * middle.0 - si * middle.1, si * middle.0 + ci * middle.1);
    let shift = |x: f32, y: f32| -> Matrix {
        [
            1.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, y, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]
    };
    let (sr, cr) = (-rotation).sin_cos();
    let rotate: Matrix = [
        cr, -sr, 0.0, 0.0, sr, cr, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    let (out_w, out_h) = (o.output_width as f32, o.output_height as f32);
    let (sx, sy) = (o.scale_x * width / out_w, o.scale_y * height / out_h);
    let scale: Matrix = [
        sx, 0.0, 0.0, 0.0, 0.0, sy, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    let t = mul(&shift(center.0, center.1), &rotate);
    let t = mul(&t, &scale);
    Ok(mul(&t, &shift(-out_w / 2.0, -out_h / 2.0)))
}

/// `TransformTensorBilinear` (version 2): the `out_w × out_h` crop of `input` (NHWC, batch 1,
/// `h × w × c`) that `m` maps to, sampled at cell centres, bilinearly; a cell whose position
/// falls outside the map is zero. `out` holds `out_h × out_w × c` values.
pub fn transform_tensor(
    input: &[f32],
    (h, w, c): (usize, usize, usize),
    m: &Matrix,
    (out_w, out_h): (usize, usize),
    out: &mut [f32],
) -> Result<(), String> {
    let fits = |a: usize, b: usize, n: usize| a.checked_mul(b).and_then(|ab| ab.checked_mul(n));
    let (need_in, need_out) = (fits(h, w, c), fits(out_h, out_w, c));
    if h == 0
        || w == 0
        || need_in.is_none_or(|n| input.len() < n)
        || need_out.is_none_or(|n| out.len() < n)
    {
        return Err(format!(
            "{} input and {} output values for {h}×{w}×{c} → {out_h}×{out_w}",
            input.len(),
            out.len()
        ));
    }
    // Align corners: the matrix works on cell centres.
    let x_row = [m[0], m[1], m[3] + m[0] * 0.5 + m[1] * 0.5 - 0.5];
    let y_row = [m[4], m[5], m[7] + m[4] * 0.5 + m[5] * 0.5 - 0.5];
    let (max_x, max_y) = ((w - 1) as f32, (h - 1) as f32);
    let read = |y: i64, x: i64, k: usize| -> f32 {
        if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
            0.0
        } else {
            input[(y as usize * w + x as usize) * c + k]
        }
    };
    for oy in 0..out_h {
        for ox in 0..out_w {
            let (fx, fy) = (ox as f32, oy as f32);
            let tx = x_row[0] * fx + x_row[1] * fy + x_row[2];
            let ty = y_row[0] * fx + y_row[1] * fy + y_row[2];
            let cell = &mut out[(oy * out_w + ox) * c..][..c];
            if !(tx >= 0.0 && tx <= max_x && ty >= 0.0 && ty <= max_y) {
                cell.fill(0.0);
                continue;
            }
            let (x0, y0) = (tx.floor(), ty.floor());
            let (right, lower) = (tx - x0, ty - y0);
            let (x0, y0) = (x0 as i64, y0 as i64);
            for (k, v) in cell.iter_mut().enumerate() {
                let upper = (1.0 - right) * read(y0, x0, k) + right * read(y0, x0 + 1, k);
                let below = (1.0 - right) * read(y0 + 1, x0, k) + right * read(y0 + 1, x0 + 1, k);
                *v = lower * below + (1.0 - lower) * upper;
            }
        }
    }
    Ok(())
}

/// `TransformLandmarks` (version 2): each point of `landmarks` (`dims` = 2 or 3 values, the
/// third kept as it is) mapped by `m`'s first two rows. `out` has `landmarks`' length.
pub fn transform_landmarks(
    landmarks: &[f32],
    dims: usize,
    m: &Matrix,
    out: &mut [f32],
) -> Result<(), String> {
    if !(dims == 2 || dims == 3) || out.len() < landmarks.len() {
        return Err(format!(
            "{dims} values a point, {} in, {} out",
            landmarks.len(),
            out.len()
        ));
    }
    for (p, q) in landmarks.chunks_exact(dims).zip(out.chunks_exact_mut(dims)) {
        q[0] = m[0] * p[0] + m[1] * p[1] + m[3];
        q[1] = m[4] * p[0] + m[5] * p[1] + m[7];
        if dims == 3 {
            q[2] = p[2];
        }
    }
    Ok(())
}

/// The model bytes with its three custom operations' version set to 1. MediaPipe registers
/// them as version 2, which the model's operator codes name; LiteRT 2.3 registers a custom
/// kernel at version 1 only, and would otherwise find no kernel for them. Only those three
/// operator codes' version fields change (in place: a flatbuffer field of the same size).
pub fn custom_ops_at_version_1(model: &[u8]) -> Result<Vec<u8>, String> {
    let mut bytes = model.to_vec();
    let fb = Flatbuffer(model);
    let root = fb.u32(0)? as usize;
    let codes = fb
        .field(root, 1)?
        .ok_or("no operator codes")
        .and_then(|at| fb.deref(at).map_err(|_| "operator codes"))?;
    let mut patched = 0;
    for i in 0..fb.u32(codes)? as usize {
        let code = fb.deref(codes + 4 + 4 * i)?;
        let Some(name_at) = fb.field(code, 1)? else {
            continue;
        };
        let name = fb.string(fb.deref(name_at)?)?;
        if ![LANDMARKS_TO_MATRIX, TRANSFORM_TENSOR, TRANSFORM_LANDMARKS].contains(&name) {
            continue;
        }
        let version_at = fb
            .field(code, 2)?
            .ok_or("a custom operation with no version")?;
        if fb.u32(version_at)? == 2 {
            bytes[version_at..version_at + 4].copy_from_slice(&1u32.to_le_bytes());
            patched += 1;
        }
    }
    if patched != 3 {
        return Err(format!(
            "found {patched} of the three custom operations at version 2"
        ));
    }
    Ok(bytes)
}

/// Just enough of a flatbuffer reader for [`custom_ops_at_version_1`]: every read is checked.
struct Flatbuffer<'a>(&'a [u8]);

impl Flatbuffer<'_> {
    /// `n` bytes at `at`, or an error when they pass the end (or the address space).
    fn bytes(&self, at: usize, n: usize) -> Result<&[u8], String> {
        at.checked_add(n)
            .and_then(|end| self.0.get(at..end))
            .ok_or(format!("offset {at} past the model's end"))
    }

    fn u32(&self, at: usize) -> Result<u32, String> {
        let b = self.bytes(at, 4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u16(&self, at: usize) -> Result<u16, String> {
        let b = self.bytes(at, 2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    /// The position an offset stored at `at` points to.
    fn deref(&self, at: usize) -> Result<usize, String> {
        at.checked_add(self.u32(at)? as usize)
            .ok_or(format!("an offset at {at} past the address space"))
    }

    /// Where field `index` of the table at `table` is stored, if present.
    fn field(&self, table: usize, index: usize) -> Result<Option<usize>, String> {
        // The table starts with a signed offset back to its vtable.
        let back = i64::from(self.u32(table)? as i32);
        let vtable = usize::try_from(table as i64 - back)
            .map_err(|_| format!("a vtable before the model's start at {table}"))?;
        let vtable_len = self.u16(vtable)? as usize;
        let slot = 4 + 2 * index;
        if slot + 2 > vtable_len {
            return Ok(None);
        }
        let offset = self.u16(vtable + slot)? as usize;
        Ok((offset != 0).then_some(table + offset))
    }

    fn string(&self, at: usize) -> Result<&str, String> {
        let len = self.u32(at)? as usize;
        std::str::from_utf8(self.bytes(at + 4, len)?).map_err(|_| format!("a bad string at {at}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_is_patched_to_version_1_in_its_three_custom_operations_only() {
        let patched = custom_ops_at_version_1(MODEL).expect("the shipped model");
        assert_eq!(patched.len(), MODEL.len());
        let changed = MODEL.iter().zip(&patched).filter(|(a, b)| a != b).count();
        assert_eq!(changed, 3, "one byte per version field (2 → 1)");
        assert!(
            custom_ops_at_version_1(&patched).is_err(),
            "no second patch"
        );
        assert!(custom_ops_at_version_1(&MODEL[..1000]).is_err());
        // A damaged file is an error, never a panic: every offset is checked.
        let mut seed = 7u32;
        for _ in 0..300 {
            let mut bad = MODEL[..MODEL.len().min(40_000)].to_vec();
            for _ in 0..8 {
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let at = (seed >> 8) as usize % 64;
                bad[at] = (seed >> 3) as u8;
            }
            let _ = custom_ops_at_version_1(&bad);
        }
        assert!(custom_ops_at_version_1(&[0xff; 16]).is_err());
        assert!(custom_ops_at_version_1(&[]).is_err());
    }

    #[test]
    fn an_upright_box_maps_the_crop_onto_the_landmarks_box() {
        // Four corners of a 8 × 4 box centred on (20, 10); the rotation line is its top edge.
        let landmarks = [
            16.0, 8.0, 0.0, 24.0, 8.0, 0.0, 24.0, 12.0, 0.0, 16.0, 12.0, 0.0,
        ];
        let o = MatrixOptions {
            subset: vec![0, 1, 2, 3],
            left_rotation_idx: 0,
            right_rotation_idx: 1,
            target_rotation_rad: 0.0,
            output_width: 16,
            output_height: 16,
            scale_x: 1.0,
            scale_y: 1.0,
        };
        let m = landmarks_to_matrix(&o, &landmarks).unwrap();
        let at = |x: f32, y: f32| (m[0] * x + m[1] * y + m[3], m[4] * x + m[5] * y + m[7]);
        let near =
            |a: (f32, f32), b: (f32, f32)| (a.0 - b.0).abs() < 1e-4 && (a.1 - b.1).abs() < 1e-4;
        assert!(near(at(8.0, 8.0), (20.0, 10.0)), "{:?}", at(8.0, 8.0));
        assert!(near(at(0.0, 0.0), (16.0, 8.0)), "{:?}", at(0.0, 0.0));
        assert!(near(at(16.0, 16.0), (24.0, 12.0)), "{:?}", at(16.0, 16.0));
        // Turned by 90°: the line now runs down the frame, the crop turns with it.
        let turned: Vec<f32> = landmarks
            .chunks(3)
            .flat_map(|p| [40.0 - p[1], p[0], 0.0])
            .collect();
        let m = landmarks_to_matrix(&o, &turned).unwrap();
        let at = |x: f32, y: f32| (m[0] * x + m[1] * y + m[3], m[4] * x + m[5] * y + m[7]);
        assert!(near(at(8.0, 8.0), (30.0, 20.0)), "{:?}", at(8.0, 8.0));
        assert!(near(at(0.0, 0.0), (32.0, 16.0)), "{:?}", at(0.0, 0.0));
        let mut back = [0.0; 4];
        transform_landmarks(&[0.0, 0.0, 16.0, 16.0], 2, &m, &mut back).unwrap();
        assert!(near((back[0], back[1]), (32.0, 16.0)) && near((back[2], back[3]), (28.0, 24.0)));
    }

    #[test]
    fn the_tensor_crop_samples_cell_centres_and_is_zero_outside() {
        // A 4 × 4 map, two channels: x and y of each cell.
        let input: Vec<f32> = (0..16)
            .flat_map(|i| [(i % 4) as f32, (i / 4) as f32])
            .collect();
        // Identity at half scale: crop cell (i, j) covers map cells (i/2, j/2).
        let m: Matrix = [
            0.5, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ];
        let mut out = vec![9.0; 8 * 8 * 2];
        transform_tensor(&input, (4, 4, 2), &m, (8, 8), &mut out).unwrap();
        // Crop cell 3's centre, 3.5 crop cells, is 1.75 map cells: 1.25 from cell 0's centre.
        assert!(
            (out[(3 * 8 + 3) * 2] - 1.25).abs() < 1e-6,
            "{}",
            out[(3 * 8 + 3) * 2]
        );
        assert!((out[(5 * 8 + 1) * 2 + 1] - 2.25).abs() < 1e-6);
        // Cell 0's centre maps to −0.25: outside, zero (both channels).
        assert_eq!(&out[..2], &[0.0, 0.0]);
        assert!(transform_tensor(&input, (4, 4, 2), &m, (9, 9), &mut out).is_err());
    }
}
