//! Rendering a picture into memory: with plotters' bitmap backend, encoded as PNG, or with
//! its SVG backend as text.

use plotters::backend::{BitMapBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, IntoDrawingArea};
use plotters::style::WHITE;

use super::error::ArtifactError;
use super::font::ensure_font;

/// A drawing area of the bitmap backend.
pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// A drawing area of the SVG backend.
pub(crate) type SvgArea<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Draws a `size` picture on white with `draw` and returns the SVG text. `picture` names the
/// file in errors.
pub(crate) fn render_svg(
    picture: &str,
    size: (u32, u32),
    draw: impl FnOnce(&SvgArea) -> Result<(), String>,
) -> Result<String, ArtifactError> {
    ensure_font();
    let plot_err = |reason: String| ArtifactError::Plot {
        picture: picture.to_string(),
        reason,
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(e.to_string()))?;
        draw(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
    }
    Ok(svg)
}

/// Draws `width × height` pixels on white with `draw` and returns the PNG file's bytes (8-bit
/// RGB). `picture` names the file in errors.
pub(crate) fn render_png(
    picture: &str,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), String>,
) -> Result<Vec<u8>, ArtifactError> {
    ensure_font();
    let plot_err = |reason: String| ArtifactError::Plot {
        picture: picture.to_string(),
        reason,
    };
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(e.to_string()))?;
        draw(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(e.to_string()))?;
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| plot_err(format!("PNG: {e}")))?;
        w.write_image_data(&rgb)
            .map_err(|e| plot_err(format!("PNG: {e}")))?;
        w.finish().map_err(|e| plot_err(format!("PNG: {e}")))?;
    }
    Ok(bytes)
}

/// Turns any displayable plotting error into the `String` [`render_png`]'s closure returns.
pub(crate) fn pe<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}
