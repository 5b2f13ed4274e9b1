//! Every figure of cropcrl, drawn with plotters: PNG where a bitmap is wanted (real text in
//! the embedded DejaVu Sans, so no system font is needed) and SVG beside it.
//!
//! - [`curve`]: a run's learning curve (`curve.png`, `curve.svg`).
//! - [`heatmap`]: the accuracy matrix R of a continual-learning sequence.
//! - experiment report figures: `crate::experiment::plots` (SVG bars), and the N-response
//!   demo's plot: they call [`register_font`] and draw SVG directly.

pub mod curve;
pub mod heatmap;

use anyhow::{Context, Result};
use plotters::backend::{BitMapBackend, SVGBackend};
use plotters::drawing::DrawingArea;
use plotters::prelude::IntoDrawingArea;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// The font of every figure (DejaVu Sans, Bitstream Vera licence: assets/fonts/).
const FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name figures ask for.
pub const FONT: &str = "sans-serif";

/// Makes the embedded font the figures' `sans-serif` (once per process); every figure calls
/// it before it draws (plotters measures text with it, on every backend).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font(FONT, FontStyle::Normal, FONT_TTF).is_err() {
            // the bytes are a valid TTF compiled in; tests draw every figure
            unreachable!("the embedded font does not parse");
        }
    });
}

/// PNG bytes of a `width` x `height` figure drawn by `draw`.
pub fn png_bytes<F>(width: u32, height: u32, draw: F) -> Result<Vec<u8>>
where
    F: Fn(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<()>,
{
    register_font();
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    {
        let area = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&area)?;
        area.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// SVG text of a `width` x `height` figure drawn by `draw`.
pub fn svg_text<F>(width: u32, height: u32, draw: F) -> Result<String>
where
    F: Fn(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<()>,
{
    register_font();
    let mut text = String::new();
    {
        let area = SVGBackend::with_string(&mut text, (width, height)).into_drawing_area();
        draw(&area)?;
        area.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(text)
}

/// Writes a figure atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    cropcrl_files::write_atomic(path, bytes).with_context(|| format!("drawing {}", path.display()))
}

/// A plotters error as anyhow's.
pub(crate) fn plot_err<E: std::error::Error + Send + Sync>(
    e: plotters::drawing::DrawingAreaErrorKind<E>,
) -> anyhow::Error {
    anyhow::anyhow!("drawing: {e}")
}
