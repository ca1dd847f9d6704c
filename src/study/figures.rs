//! The study report's figures as SVG (and PNG through resvg): grouped bars with 95 %
//! confidence whiskers for NASA-TLX and UEQ, and the kept trajectories by interface over the
//! track, like the paper's Fig. 5.

use super::data::{Interface, StudyError};
use crate::track::Track;
use glam::Vec2;
use std::fmt::Write as _;
use std::path::Path;

/// Bars to draw: per name, (mean, 95 % CI half-width) for the remote controller and the eye.
pub(super) type Series = Vec<(String, [(f64, f64); 2])>;

const RC_COLOR: &str = "#3b7dd8";
const EYE_COLOR: &str = "#e8793a";
const FONT: &str = "font-family=\"Ubuntu\" ";

/// Grouped bars (remote controller, eye) with 95 % CI whiskers; `band` draws dashed lines at
/// ±band (the UEQ's neutral zone).
pub(super) fn bars_svg(title: &str, s: &Series, lo: f64, hi: f64, band: Option<f64>) -> String {
    let (w, h, left, top, bottom) = (900.0, 460.0, 70.0, 50.0, 90.0);
    let plot_h = h - top - bottom;
    let y = |v: f64| top + (hi - v.clamp(lo, hi)) / (hi - lo) * plot_h;
    let group_w = (w - left - 20.0) / s.len() as f64;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"28\" {FONT}font-size=\"18\" text-anchor=\"middle\">{title}</text>",
        w / 2.0
    );
    let ticks = if hi - lo > 10.0 { 5 } else { 6 };
    for t in 0..=ticks {
        let v = lo + (hi - lo) * t as f64 / ticks as f64;
        let (x2, yy, tx, ty) = (w - 20.0, y(v), left - 6.0, y(v) + 4.0);
        let _ = writeln!(
            out,
            "<line x1=\"{left}\" x2=\"{x2}\" y1=\"{yy:.1}\" y2=\"{yy:.1}\" stroke=\"#ddd\"/><text x=\"{tx}\" y=\"{ty:.1}\" {FONT}font-size=\"12\" text-anchor=\"end\">{v}</text>"
        );
    }
    if let Some(b) = band {
        for v in [b, -b] {
            let (x2, yy) = (w - 20.0, y(v));
            let _ = writeln!(
                out,
                "<line x1=\"{left}\" x2=\"{x2}\" y1=\"{yy:.1}\" y2=\"{yy:.1}\" stroke=\"#555\" stroke-dasharray=\"6 4\"/>"
            );
        }
    }
    let base = y(lo.max(0.0).min(hi));
    for (g, (name, vals)) in s.iter().enumerate() {
        let x0 = left + g as f64 * group_w + group_w * 0.15;
        let bw = group_w * 0.33;
        for (k, (m, ci)) in vals.iter().enumerate() {
            let color = if k == 0 { RC_COLOR } else { EYE_COLOR };
            let x = x0 + k as f64 * bw;
            let (ya, yb) = (y(*m).min(base), y(*m).max(base));
            let _ = writeln!(
                out,
                "<rect x=\"{x:.1}\" y=\"{ya:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{color}\"/>",
                bw * 0.9,
                yb - ya
            );
            if ci.is_finite() {
                let cx = x + bw * 0.45;
                let _ = writeln!(
                    out,
                    "<line x1=\"{cx:.1}\" x2=\"{cx:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\" stroke-width=\"1.5\"/>",
                    y(m + ci),
                    y(m - ci)
                );
                for v in [m + ci, m - ci] {
                    let (xa, xb, yy) = (cx - 5.0, cx + 5.0, y(v));
                    let _ = writeln!(
                        out,
                        "<line x1=\"{xa:.1}\" x2=\"{xb:.1}\" y1=\"{yy:.1}\" y2=\"{yy:.1}\" stroke=\"black\" stroke-width=\"1.5\"/>"
                    );
                }
            }
        }
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" {FONT}font-size=\"13\" text-anchor=\"middle\">{name}</text>",
            x0 + bw,
            h - bottom + 22.0
        );
    }
    for (k, (label, color)) in [
        ("Remote controller", RC_COLOR),
        ("Eye-tracking interface", EYE_COLOR),
    ]
    .iter()
    .enumerate()
    {
        let x = left + 10.0 + k as f64 * 220.0;
        let _ = writeln!(
            out,
            "<rect x=\"{x}\" y=\"{}\" width=\"14\" height=\"14\" fill=\"{color}\"/><text x=\"{}\" y=\"{}\" {FONT}font-size=\"13\">{label}</text>",
            h - 34.0,
            x + 20.0,
            h - 22.0
        );
    }
    out += "</svg>\n";
    out
}

/// The paper's Fig. 5: every kept flight from above, one panel per interface.
pub(super) fn trajectory_svg(track: &Track, trajectories: &[(Interface, Vec<Vec2>)]) -> String {
    let (min, max) = (
        Vec2::new(track.bounds.min[0], track.bounds.min[1]),
        Vec2::new(track.bounds.max[0], track.bounds.max[1]),
    );
    let ext = max - min;
    let panel_w = 440.0f32;
    let scale = panel_w / ext.x.max(ext.y);
    let panel_h = ext.y * scale;
    let (w, h) = (panel_w * 2.0 + 60.0, panel_h + 70.0);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    for (k, iface) in [Interface::RemoteController, Interface::Eye]
        .iter()
        .enumerate()
    {
        let ox = 20.0 + k as f32 * (panel_w + 20.0);
        let oy = 40.0;
        let to = |p: Vec2| Vec2::new(ox + (p.x - min.x) * scale, oy + (max.y - p.y) * scale);
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"26\" {FONT}font-size=\"16\" text-anchor=\"middle\">{}</text>",
            ox + panel_w / 2.0,
            iface.label()
        );
        let _ = writeln!(
            out,
            "<rect x=\"{ox}\" y=\"{oy}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#f6f6f2\" stroke=\"#e8793a\"/>",
            ext.x * scale,
            panel_h
        );
        let color = if *iface == Interface::Eye {
            EYE_COLOR
        } else {
            RC_COLOR
        };
        for (i, pts) in trajectories.iter().filter(|(i, _)| i == iface) {
            let _ = i;
            let step = pts.len().div_ceil(1200).max(1);
            let path: Vec<String> = pts
                .iter()
                .step_by(step)
                .map(|p| {
                    let q = to(*p);
                    format!("{:.1},{:.1}", q.x, q.y)
                })
                .collect();
            if path.len() > 1 {
                let _ = writeln!(
                    out,
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{color}\" stroke-opacity=\"0.55\" stroke-width=\"1.2\"/>",
                    path.join(" ")
                );
            }
        }
        for (n, pass) in track.order.iter().enumerate() {
            let Some(g) = track.gate_index(pass.gate_id()) else {
                continue;
            };
            let gate = &track.gates[g];
            let c = Vec2::new(gate.center[0], gate.center[1]);
            let l = gate.lateral().truncate() * (gate.opening_m / 2.0);
            let (a, b) = (to(c - l), to(c + l));
            let _ = writeln!(
                out,
                "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\" stroke-width=\"3\"/><text x=\"{:.1}\" y=\"{:.1}\" {FONT}font-size=\"12\">{}</text>",
                a.x,
                a.y,
                b.x,
                b.y,
                b.x + 4.0,
                b.y - 4.0,
                n + 1
            );
        }
        let s = to(Vec2::new(track.start.position[0], track.start.position[1]));
        let _ = writeln!(
            out,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"5\" fill=\"#2a2\"/>",
            s.x, s.y
        );
    }
    out += "</svg>\n";
    out
}

/// Rasterises an SVG to PNG with the font built into the program (no system fonts needed);
/// the figure's own error, as a study error.
pub(super) fn svg_to_png(svg: &str, path: &Path) -> Result<(), StudyError> {
    Ok(crate::figure::svg_to_png(svg, path)?)
}
