//! `gazerace rates`: a pilot's acro rates as a table and as the curve picture.

use super::CliError;
use gazerace::control::AcroRates;
use gazerace::files::DataDir;
use gazerace::settings::Settings;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// `gazerace rates` options.
#[derive(clap::Args)]
pub struct RatesArgs {
    /// The data folder whose `settings.ron` holds the rates (default: the user's settings).
    #[arg(long)]
    data_dir: Option<PathBuf>,
    /// Write the three curves (rate against stick) here as PNG.
    #[arg(long)]
    png: Option<PathBuf>,
}

/// Prints the rate each axis gives at 0, ¼, ½, ¾ and full stick, and draws the curves.
pub fn run(args: RatesArgs) -> Result<ExitCode, CliError> {
    let dir = args
        .data_dir
        .as_deref()
        .map(DataDir::at)
        .unwrap_or_else(DataDir::for_user);
    let (settings, problem) = Settings::load_or_default(&dir.settings_file);
    if let Some(p) = problem {
        eprintln!("{p}");
    }
    let a = settings.acro;
    println!(
        "acro rates of {} ({}), deg/s; air mode {}",
        settings.pilot_name,
        dir.settings_file.display(),
        if a.air_mode { "on" } else { "off" }
    );
    println!("axis    centre    max  expo |  stick 0.25   0.50   0.75   1.00");
    for (name, r) in [("roll", a.roll), ("pitch", a.pitch), ("yaw", a.yaw)] {
        println!(
            "{name:<6} {:>7.0} {:>6.0} {:>5.2} |       {:>5.0}  {:>5.0}  {:>5.0}  {:>5.0}",
            r.center_dps,
            r.max_dps,
            r.expo,
            r.rate_dps(0.25),
            r.rate_dps(0.5),
            r.rate_dps(0.75),
            r.rate_dps(1.0)
        );
    }
    if let Some(png) = &args.png {
        gazerace::figure::svg_to_png(&curves_svg(&a), png)?;
        println!("curves: {}", png.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The three rate curves (deg/s against stick 0..1) as an SVG figure.
fn curves_svg(a: &AcroRates) -> String {
    let (w, h, m) = (520.0f32, 340.0f32, 50.0f32);
    let axes = [
        ("roll", a.roll, "#e05a50"),
        ("pitch", a.pitch, "#5ab45a"),
        ("yaw", a.yaw, "#5a8ce6"),
    ];
    let top = axes
        .iter()
        .map(|(_, r, _)| r.rate_dps(1.0))
        .fold(200.0f32, f32::max);
    let top = (top / 200.0).ceil() * 200.0;
    let x = |s: f32| m + s * (w - 2.0 * m);
    let y = |r: f32| h - m - r / top * (h - 2.0 * m);
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="{}" font-size="12"><rect width="100%" height="100%" fill="white"/>"#,
        gazerace::figure::FONT_FAMILY
    );
    let mut tick = 0.0;
    while tick <= top {
        let _ = write!(
            svg,
            r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#ddd"/><text x="{}" y="{}" text-anchor="end">{tick:.0}</text>"##,
            x(0.0),
            x(1.0),
            x(0.0) - 6.0,
            y(tick) + 4.0,
            y = y(tick)
        );
        tick += 200.0;
    }
    for s in [0.0, 0.25, 0.5, 0.75, 1.0] {
        let _ = write!(
            svg,
            r#"<text x="{}" y="{}" text-anchor="middle">{s}</text>"#,
            x(s),
            h - m + 16.0
        );
    }
    let _ = write!(
        svg,
        r#"<text x="{}" y="{}" text-anchor="middle">stick deflection</text><text x="14" y="{}" transform="rotate(-90 14 {})" text-anchor="middle">rate, deg/s</text>"#,
        w / 2.0,
        h - 12.0,
        h / 2.0,
        h / 2.0
    );
    for (i, (name, r, colour)) in axes.iter().enumerate() {
        let points: Vec<String> = (0..=100)
            .map(|k| {
                let s = k as f32 / 100.0;
                format!("{:.1},{:.1}", x(s), y(r.rate_dps(s)))
            })
            .collect();
        let _ = write!(
            svg,
            r#"<polyline fill="none" stroke="{colour}" stroke-width="2" points="{}"/><text x="{}" y="{}" fill="{colour}">{name}: {:.0} / {:.0} deg/s, expo {:.2}</text>"#,
            points.join(" "),
            m + 10.0,
            m + 4.0 + 16.0 * i as f32,
            r.center_dps,
            r.max_dps,
            r.expo
        );
    }
    svg.push_str(&format!(
        r#"<text x="{}" y="24" text-anchor="middle" font-size="14">Acro rates (Betaflight actual rates), air mode {}</text></svg>"#,
        w / 2.0,
        if a.air_mode { "on" } else { "off" }
    ));
    svg
}
