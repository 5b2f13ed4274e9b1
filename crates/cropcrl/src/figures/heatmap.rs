//! The accuracy matrix R of a continual-learning sequence as a heat map: one cell per (after
//! task i = row, evaluated on task j = column), coloured from the lowest (dark blue) to the
//! highest (yellow) value of the matrix (after viridis), with the value written in the cell.

use super::{plot_err, png_bytes, svg_text, write, FONT};
use anyhow::Result;
use plotters::prelude::*;
use std::path::Path;

const CELL_W: u32 = 110;
const CELL_H: u32 = 44;
const LEFT: u32 = 150;
const TOP: u32 = 70;
const MARGIN: u32 = 16;

/// Dark blue -> teal -> yellow (after viridis), `t` in [0, 1].
pub fn palette(t: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 3] = [
        [68.0, 1.0, 84.0],
        [33.0, 145.0, 140.0],
        [253.0, 231.0, 37.0],
    ];
    let t = t.clamp(0.0, 1.0) * 2.0;
    let k = (t.floor() as usize).min(1);
    let f = t - k as f64;
    let ch = |c: usize| (STOPS[k][c] + f * (STOPS[k + 1][c] - STOPS[k][c])).round() as u8;
    RGBColor(ch(0), ch(1), ch(2))
}

fn size(names: &[String], rows: &[Vec<f64>]) -> (u32, u32) {
    let n_rows = rows.len().max(1) as u32;
    let n_cols = rows
        .iter()
        .map(|r| r.len())
        .max()
        .unwrap_or(1)
        .max(names.len())
        .max(1) as u32;
    (
        LEFT + MARGIN + n_cols * CELL_W,
        TOP + MARGIN + n_rows * CELL_H,
    )
}

/// Draws the heat map of `rows` (any rectangular matrix) with task `names` on both axes.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    names: &[String],
    rows: &[Vec<f64>],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(plot_err)?;
    let finite = rows.iter().flatten().filter(|v| v.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, |a, &b| a.min(b));
    let hi = finite.fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    let name = |j: usize| names.get(j).cloned().unwrap_or_else(|| format!("task {j}"));
    let label = (FONT, 14).into_font();
    area.draw(&Text::new(
        "R: reward on task (column) after training task (row)",
        (MARGIN as i32, 12),
        (FONT, 16).into_font(),
    ))
    .map_err(plot_err)?;
    for (i, row) in rows.iter().enumerate() {
        let y0 = (TOP + i as u32 * CELL_H) as i32;
        area.draw(&Text::new(
            format!("after {}", name(i)),
            (MARGIN as i32, y0 + CELL_H as i32 / 2 - 7),
            label.clone(),
        ))
        .map_err(plot_err)?;
        for (j, &v) in row.iter().enumerate() {
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let colour = palette(if v.is_finite() { t } else { 0.0 });
            let x0 = (LEFT + j as u32 * CELL_W) as i32;
            area.draw(&Rectangle::new(
                [
                    (x0 + 1, y0 + 1),
                    (x0 + CELL_W as i32 - 1, y0 + CELL_H as i32 - 1),
                ],
                colour.filled(),
            ))
            .map_err(plot_err)?;
            let ink = if t > 0.6 { BLACK } else { WHITE };
            area.draw(&Text::new(
                format!("{v:.1}"),
                (x0 + 14, y0 + CELL_H as i32 / 2 - 7),
                label.clone().color(&ink),
            ))
            .map_err(plot_err)?;
        }
    }
    for j in 0..rows.iter().map(|r| r.len()).max().unwrap_or(0) {
        let x0 = (LEFT + j as u32 * CELL_W) as i32;
        area.draw(&Text::new(
            name(j),
            (x0 + 6, TOP as i32 - 22),
            label.clone(),
        ))
        .map_err(plot_err)?;
    }
    Ok(())
}

/// PNG bytes of the heat map.
pub fn png(names: &[String], rows: &[Vec<f64>]) -> Result<Vec<u8>> {
    let (w, h) = size(names, rows);
    png_bytes(w, h, |a| draw(a, names, rows))
}

/// SVG text of the heat map.
pub fn svg(names: &[String], rows: &[Vec<f64>]) -> Result<String> {
    let (w, h) = size(names, rows);
    svg_text(w, h, |a| draw(a, names, rows))
}

/// Writes the heat map as a PNG at `path` and as an SVG beside it, each atomically.
pub fn write_png(names: &[String], rows: &[Vec<f64>], path: &Path) -> Result<()> {
    write(path, &png(names, rows)?)?;
    write(&path.with_extension("svg"), svg(names, rows)?.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_take_the_palette_ends_and_hold_their_values() {
        let names = vec!["1982".to_string(), "1983".to_string()];
        let rows = vec![vec![10.0, 2.0], vec![4.5, 7.25]];
        let bytes = png(&names, &rows).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), size(&names, &rows));
        let at = |x: u32, y: u32| {
            let k = ((y * info.width + x) * 3) as usize;
            RGBColor(buf[k], buf[k + 1], buf[k + 2])
        };
        // the highest value is yellow, the lowest dark blue (cell corners hold no text)
        assert_eq!(at(LEFT + 3, TOP + 3), palette(1.0));
        assert_eq!(at(LEFT + CELL_W + 3, TOP + 3), palette(0.0));
        let svg = svg(&names, &rows).unwrap();
        for text in ["10.0", "2.0", "4.5", "7.2", "after 1982", "1983"] {
            assert!(svg.contains(text), "{text} not in the SVG");
        }
    }
}
