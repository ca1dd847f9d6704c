//! What `gazerace gaze eval` prints and writes: accuracy, per-action recall and precision, and
//! false raises, raw per frame and filtered, frontal and with pose; and the confusion matrices
//! as a picture.

use super::eval::{Evaluation, FrameRecord, Scores};
use crate::control::{Confusion, GazeAction};
use std::fmt::Write as _;

/// The evaluation as text tables (Markdown). Raw accuracy is over frames with a reading (a
/// blink or a lost face gives none); filtered accuracy is over every held frame, no reading
/// counting as a miss.
pub fn table(e: &Evaluation) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "virtual pilots: {} persons (seeds {:?})\n",
        e.persons.len(),
        e.persons
    );
    s += "| frames | n | raw per frame | filtered | no reading (no face, eyes closed) | false raise (raw frames / filtered onsets) |\n|---|---|---|---|---|---|\n";
    for (name, sc) in [
        ("frontal head", &e.frontal),
        ("head pose within ±10°", &e.posed),
        ("all", &e.all()),
    ] {
        let _ = writeln!(
            s,
            "| {name} | {} | {:.1} % | {:.1} % | {:.1} % | {} / {} |",
            sc.frames,
            100.0 * sc.raw.accuracy(),
            100.0 * sc.filtered.hit_rate(),
            100.0 * sc.raw.none.iter().sum::<u64>() as f64 / sc.frames.max(1) as f64,
            sc.raw_false_raises,
            sc.filtered_false_raises
        );
    }
    s += "\n| action | raw recall | raw precision | filtered recall | filtered precision |\n|---|---|---|---|---|\n";
    let all = e.all();
    for a in GazeAction::ALL {
        let _ = writeln!(
            s,
            "| {} | {:.0} % | {:.0} % | {:.0} % | {:.0} % |",
            a.name(),
            100.0 * all.raw.recall(a),
            100.0 * all.raw.precision(a),
            100.0 * all.filtered.recall(a),
            100.0 * all.filtered.precision(a)
        );
    }
    s
}

/// The four confusion matrices (raw and filtered, frontal and posed) side by side, as SVG.
pub fn matrices_svg(e: &Evaluation) -> String {
    let cell = 30.0;
    let (left, top) = (90.0, 60.0);
    let one = left + cell * 10.0 + 30.0;
    let (w, h) = (one * 4.0, top + cell * 10.0 + 80.0);
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="{}"><rect width="100%" height="100%" fill="white"/>"#,
        crate::figure::FONT_FAMILY
    );
    let panels: [(&str, &Scores, bool); 4] = [
        ("raw, frontal", &e.frontal, false),
        ("filtered, frontal", &e.frontal, true),
        ("raw, with pose", &e.posed, false),
        ("filtered, with pose", &e.posed, true),
    ];
    for (k, (title, sc, filtered)) in panels.iter().enumerate() {
        let c = if *filtered { &sc.filtered } else { &sc.raw };
        let x0 = k as f64 * one + left;
        let _ = write!(
            s,
            r#"<text x="{}" y="24" font-size="16" text-anchor="middle">{title}: {:.1} %</text>"#,
            x0 + cell * 5.0,
            100.0
                * if *filtered {
                    c.hit_rate()
                } else {
                    c.accuracy()
                }
        );
        panel(&mut s, c, x0, top, cell);
    }
    s += "</svg>";
    s
}

fn panel(s: &mut String, c: &Confusion, x0: f64, y0: f64, cell: f64) {
    for (i, a) in GazeAction::ALL.iter().enumerate() {
        let row: u64 = c.counts[i].iter().sum::<u64>().max(1);
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" font-size="11" text-anchor="end">{}</text>"#,
            x0 - 4.0,
            y0 + cell * (i as f64 + 0.65),
            a.name()
        );
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" font-size="11" transform="rotate(60 {} {})">{}</text>"#,
            x0 + cell * (i as f64 + 0.3),
            y0 + cell * 10.0 + 12.0,
            x0 + cell * (i as f64 + 0.3),
            y0 + cell * 10.0 + 12.0,
            a.name()
        );
        for j in 0..10 {
            let p = c.counts[i][j] as f64 / row as f64;
            let shade = (255.0 * (1.0 - p)).round() as u8;
            let (r, g) = if i == j { (shade, 255) } else { (255, shade) };
            let _ = write!(
                s,
                r#"<rect x="{}" y="{}" width="{cell}" height="{cell}" fill="rgb({r},{g},{shade})" stroke="rgb(204,204,204)"/>"#,
                x0 + cell * j as f64,
                y0 + cell * i as f64
            );
            if c.counts[i][j] > 0 {
                let _ = write!(
                    s,
                    r#"<text x="{}" y="{}" font-size="9" text-anchor="middle">{:.0}</text>"#,
                    x0 + cell * (j as f64 + 0.5),
                    y0 + cell * (i as f64 + 0.62),
                    100.0 * p
                );
            }
        }
    }
}

/// Every scored frame as CSV, one row per frame with a header: who, when, what was meant, the
/// truth the frame was rendered from (eye rotation and head pose, deg; lids; brow; distance,
/// m; light; noise), the features the pipeline measured (empty without a face), the raw
/// reading (action, distance in sd, rejection) and the filtered action. The eye view's
/// `horizontal` and `vertical` (`Features::eye_gaze`) follow the face scale.
pub fn frames_csv(frames: &[FrameRecord]) -> String {
    let mut s = String::from(
        "person,block,phase,t_s,intent,gaze_right_deg,gaze_up_deg,upper_lid,lower_lid,brow_lift,\
         head_yaw_deg,head_pitch_deg,head_roll_deg,distance_m,light,noise_sd,\
         horizontal,vertical,openness,brow,head_yaw_rad,head_pitch_rad,head_roll_rad,face_scale_px,\
         eye_horizontal,eye_vertical,raw,raw_distance_sd,rejected,eyes_closed,filtered\n",
    );
    let name = |a: Option<GazeAction>| a.map_or("", GazeAction::name);
    for r in frames {
        let e = &r.expression;
        let _ = write!(
            s,
            "{},{},{},{:.4},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.2},",
            r.person,
            r.block,
            r.phase.name(),
            r.t_s,
            r.intent.name(),
            e.gaze_right_deg,
            e.gaze_up_deg,
            e.upper_lid,
            e.lower_lid,
            e.brow_lift,
            e.head_yaw_deg,
            e.head_pitch_deg,
            e.head_roll_deg,
            e.distance_m,
            r.light,
            r.noise_sd
        );
        match &r.features {
            Some(f) => {
                let _ = write!(
                    s,
                    "{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.2},",
                    f.horizontal,
                    f.vertical,
                    f.openness,
                    f.brow,
                    f.head_yaw,
                    f.head_pitch,
                    f.head_roll,
                    f.face_scale_px
                );
                match f.eye_gaze {
                    Some([h, v]) => {
                        let _ = write!(s, "{h:.5},{v:.5},");
                    }
                    None => s += ",,",
                }
            }
            None => s += ",,,,,,,,,,",
        }
        let (raw, dist, rej) = match r.raw {
            Some((a, d, rej)) => (Some(a), format!("{d:.3}"), rej.map_or("", |x| x.name())),
            None => (None, String::new(), ""),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{}",
            name(raw),
            dist,
            rej,
            r.eyes_closed,
            name(r.filtered)
        );
    }
    s
}
