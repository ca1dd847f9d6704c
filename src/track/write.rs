//! Tracks as readable RON files: a header comment, one line per gate with its distance and
//! climb from the one before, every field written so that the file loads back identical. The
//! editor saves with it and `track generate` writes with it.

use super::{GatePass, ObstacleShape, Track};
use std::fmt::Write as _;

/// The track as a readable RON file headed as made in the editor (see
/// [`to_commented_ron_with`]).
pub fn to_commented_ron(t: &Track) -> String {
    // The name goes into a comment line: no line breaks or other control characters there.
    let title: String = t
        .name
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    to_commented_ron_with(
        t,
        &format!(
            "{title} — made in the GazeRace track editor. Coordinates in m, x east, y north, z up;\n\
             headings in degrees counter-clockwise from +x. Check it: `gazerace track check FILE`."
        ),
    )
}

/// The track as a readable RON file: `header` as comment lines (one `//` per line), one line
/// per gate with its distance and climb from the one before, every field written (so that it
/// loads back identical), and numbers in their shortest exact form.
pub fn to_commented_ron_with(t: &Track, header: &str) -> String {
    let n = |v: f32| format!("{v:?}");
    let v3 = |v: [f32; 3]| format!("({}, {}, {})", n(v[0]), n(v[1]), n(v[2]));
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "// {line}");
    }
    let _ = writeln!(s, "Track(");
    let _ = writeln!(s, "    name: {:?},", t.name);
    let _ = writeln!(s, "    description: {:?},", t.description);
    let _ = writeln!(
        s,
        "    bounds: (min: {}, max: {}),",
        v3(t.bounds.min),
        v3(t.bounds.max)
    );
    let _ = writeln!(
        s,
        "    start: (position: {}, heading_deg: {}),",
        v3(t.start.position),
        n(t.start.heading_deg)
    );
    let _ = writeln!(s, "    gates: [");
    let mut prev = glam::Vec3::from(t.start.position);
    for g in &t.gates {
        let c = g.center();
        let _ = writeln!(
            s,
            "        (id: {:?}, center: {}, heading_deg: {}, opening_m: {}, frame_m: {}, depth_m: {}), // {:.1} m on, {:+.1} m up",
            g.id,
            v3(g.center),
            n(g.heading_deg),
            n(g.opening_m),
            n(g.frame_m),
            n(g.depth_m),
            (c - prev).truncate().length(),
            c.z - prev.z
        );
        prev = c;
    }
    let _ = writeln!(s, "    ],");
    let _ = writeln!(
        s,
        "    // The passes in flying order; a gate may come more than once."
    );
    let _ = writeln!(s, "    order: [");
    for chunk in t.order.chunks(6) {
        let passes: Vec<String> = chunk
            .iter()
            .map(|p| match p {
                GatePass::Forward(id) => format!("Forward({id:?})"),
                GatePass::Reverse(id) => format!("Reverse({id:?})"),
            })
            .collect();
        let _ = writeln!(s, "        {},", passes.join(", "));
    }
    let _ = writeln!(s, "    ],");
    let _ = writeln!(s, "    obstacles: [");
    for o in &t.obstacles {
        let shape = match o.shape {
            ObstacleShape::Pillar { radius_m, height_m } => {
                format!(
                    "Pillar(radius_m: {}, height_m: {})",
                    n(radius_m),
                    n(height_m)
                )
            }
            ObstacleShape::Box { size_m } => format!("Box(size_m: {})", v3(size_m)),
        };
        let _ = writeln!(
            s,
            "        (name: {:?}, center: {}, heading_deg: {}, shape: {shape}),",
            o.name,
            v3(o.center),
            n(o.heading_deg)
        );
    }
    let _ = writeln!(s, "    ],");
    if let Some(w) = &t.wind {
        let _ = writeln!(
            s,
            "    wind: Some((mean_mps: {}, gust_sd_mps: {}, gust_time_s: {})),",
            v3(w.mean_mps),
            n(w.gust_sd_mps),
            n(w.gust_time_s)
        );
    }
    let _ = writeln!(s, ")");
    s
}
