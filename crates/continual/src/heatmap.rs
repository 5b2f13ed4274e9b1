//! The accuracy matrix as a heat map PNG: one cell per (after task i = row, task j =
//! column), coloured from the lowest (dark blue) to the highest (yellow) value of the
//! matrix, with the value written in the cell (a 3x5 pixel font), encoded by the `png` crate.

const CELL_W: usize = 84;
const CELL_H: usize = 40;
const MARGIN: usize = 12;
const SCALE: usize = 3;

/// PNG bytes of the heat map of `rows` (any rectangular matrix).
pub fn heatmap_png(rows: &[Vec<f64>]) -> Vec<u8> {
    let n_rows = rows.len().max(1);
    let n_cols = rows.iter().map(|r| r.len()).max().unwrap_or(1).max(1);
    let (w, h) = (2 * MARGIN + n_cols * CELL_W, 2 * MARGIN + n_rows * CELL_H);
    let mut img = vec![255u8; w * h * 3];
    let finite = rows.iter().flatten().filter(|v| v.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, |a, &b| a.min(b));
    let hi = finite.fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    for (i, row) in rows.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let colour = palette(if v.is_finite() { t } else { 0.0 });
            let (x0, y0) = (MARGIN + j * CELL_W, MARGIN + i * CELL_H);
            for y in y0 + 1..y0 + CELL_H - 1 {
                for x in x0 + 1..x0 + CELL_W - 1 {
                    img[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&colour);
                }
            }
            let text = format!("{v:.1}");
            let ink = if t > 0.6 { [0, 0, 0] } else { [255, 255, 255] };
            let tw = text.len() * 4 * SCALE;
            let tx = x0 + CELL_W.saturating_sub(tw) / 2;
            let ty = y0 + (CELL_H - 5 * SCALE) / 2;
            draw_text(&mut img, w, tx, ty, &text, ink);
        }
    }
    encode_png(w, h, &img)
}

/// Dark blue -> teal -> yellow (after viridis), `t` in [0, 1].
fn palette(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 3] = [
        [68.0, 1.0, 84.0],
        [33.0, 145.0, 140.0],
        [253.0, 231.0, 37.0],
    ];
    let t = t.clamp(0.0, 1.0) * 2.0;
    let k = (t.floor() as usize).min(1);
    let f = t - k as f64;
    let mut c = [0u8; 3];
    for (ch, out) in c.iter_mut().enumerate() {
        *out = (STOPS[k][ch] + f * (STOPS[k + 1][ch] - STOPS[k][ch])).round() as u8;
    }
    c
}

/// 3x5 glyphs, one row per `u8` (bits 2..0 = left..right).
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '-' => [0, 0, 7, 0, 0],
        '.' => [0, 0, 0, 0, 2],
        _ => [0, 5, 2, 5, 0],
    }
}

fn draw_text(img: &mut [u8], w: usize, x0: usize, y0: usize, text: &str, ink: [u8; 3]) {
    for (k, c) in text.chars().enumerate() {
        for (r, bits) in glyph(c).iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) == 0 {
                    continue;
                }
                for dy in 0..SCALE {
                    for dx in 0..SCALE {
                        let x = x0 + (k * 4 + col) * SCALE + dx;
                        let y = y0 + r * SCALE + dy;
                        let p = (y * w + x) * 3;
                        if p + 3 <= img.len() && x < w {
                            img[p..p + 3].copy_from_slice(&ink);
                        }
                    }
                }
            }
        }
    }
}

/// An 8-bit RGB PNG (the `png` crate).
pub fn encode_png(w: usize, h: usize, rgb: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().expect("PNG header into memory");
        writer
            .write_image_data(rgb)
            .expect("PNG data of the declared size into memory");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_has_signature_size_and_end_chunk() {
        let png = heatmap_png(&[vec![1.0, 2.0], vec![3.0, 4.0]]);
        assert_eq!(&png[..8], &[0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A]);
        let w = u32::from_be_bytes(png[16..20].try_into().unwrap()) as usize;
        let h = u32::from_be_bytes(png[20..24].try_into().unwrap()) as usize;
        assert_eq!((w, h), (2 * MARGIN + 2 * CELL_W, 2 * MARGIN + 2 * CELL_H));
        assert_eq!(&png[png.len() - 8..png.len() - 4], b"IEND");
        // decodes back to the declared size
        let decoder = png::Decoder::new(std::io::Cursor::new(&png));
        let reader = decoder.read_info().unwrap();
        assert_eq!(reader.info().width as usize, w);
        assert_eq!(reader.info().height as usize, h);
        // lowest and highest cells get the two ends of the palette
        assert_eq!(palette(0.0), [68, 1, 84]);
        assert_eq!(palette(1.0), [253, 231, 37]);
    }
}
