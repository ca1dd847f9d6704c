//! Figures as SVG text turned into PNG (resvg, with the Ubuntu font egui ships, so text renders
//! the same on every machine): the study report's and the gaze evaluation's.

use std::path::{Path, PathBuf};

/// The font family every figure's SVG names.
pub const FONT_FAMILY: &str = "Ubuntu";

/// A figure could not be drawn or written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct FigureError {
    /// The PNG it was meant for.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// Renders `svg` and writes it as a PNG at `path`.
pub fn svg_to_png(svg: &str, path: &Path) -> Result<(), FigureError> {
    let err = |message: String| FigureError {
        path: path.to_owned(),
        message,
    };
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut()
        .load_font_data(epaint_default_fonts::UBUNTU_LIGHT.to_vec());
    opt.font_family = FONT_FAMILY.into();
    let tree = resvg::usvg::Tree::from_str(svg, &opt).map_err(|e| err(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| err("empty figure".into()))?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    pixmap.save_png(path).map_err(|e| err(e.to_string()))
}
