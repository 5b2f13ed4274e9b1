//! The learning curve of a run directory as a PNG (`curve.png`): the return of every
//! training episode (light dots), its moving average, the greedy evaluation at each
//! checkpoint (eval.csv) and horizontal reference lines (baselines on the evaluation seed).
//!
//! Drawn on a small RGB raster with a built-in 5x7 pixel font (no system fonts needed), then
//! encoded with the `png` crate.

use anyhow::{bail, Context, Result};
use std::path::Path;

/// Episodes of the moving average.
pub const MOVING_AVERAGE: usize = 100;

const WIDTH: usize = 960;
const HEIGHT: usize = 560;
const LEFT: usize = 90;
const RIGHT: usize = 24;
const TOP: usize = 48;
const BOTTOM: usize = 60;

type Rgb = [u8; 3];
const WHITE: Rgb = [255, 255, 255];
const BLACK: Rgb = [0, 0, 0];
const GRID: Rgb = [225, 225, 225];
const DOTS: Rgb = [170, 200, 235];
const AVERAGE: Rgb = [20, 80, 200];
const EVAL: Rgb = [220, 40, 30];
/// Colours of the reference lines, in order.
pub const REFERENCE_COLOURS: [Rgb; 4] =
    [[0, 150, 60], [230, 140, 0], [120, 120, 120], [150, 0, 150]];

/// A horizontal line with a name, e.g. ("oracle", 654.3).
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    pub name: String,
    pub value: f64,
}

/// What the plot shows.
#[derive(Debug, Clone, Default)]
pub struct Curve {
    pub title: String,
    /// (episode, return) of each training episode.
    pub training: Vec<(f64, f64)>,
    /// (episode, mean greedy reward) of each evaluation.
    pub eval: Vec<(f64, f64)>,
    pub references: Vec<Reference>,
}

/// Reads (first column, `column`) pairs of a CSV file with a header.
pub fn read_pairs(path: &Path, column: &str) -> Result<Vec<(f64, f64)>> {
    let mut reader =
        csv::Reader::from_path(path).with_context(|| format!("reading {}", path.display()))?;
    let header = reader
        .headers()
        .with_context(|| format!("reading {}", path.display()))?;
    let Some(col) = header.iter().position(|h| h == column) else {
        bail!("{}: line 1: no column `{column}`", path.display());
    };
    let mut out = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("reading {}", path.display()))?;
        let num = |k: usize, name: &str| -> Result<f64> {
            record
                .get(k)
                .and_then(|f| f.parse::<f64>().ok())
                .with_context(|| format!("{}: line {}: bad {name} field", path.display(), i + 2))
        };
        out.push((num(0, "episode")?, num(col, column)?));
    }
    Ok(out)
}

/// The moving average over the last `window` values (fewer at the start).
pub fn moving_average(points: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(points.len());
    for (i, &(x, y)) in points.iter().enumerate() {
        sum += y;
        if i >= window {
            sum -= points[i - window].1;
        }
        out.push((x, sum / (i + 1).min(window) as f64));
    }
    out
}

/// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks.
fn tick_step(span: f64, target: f64) -> f64 {
    let raw = (span / target).max(f64::MIN_POSITIVE);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// The y range: everything evaluated and the references, the moving average of the second
/// half of training (early random-exploration returns would flatten the rest), padded 5 %.
fn y_range(curve: &Curve, average: &[(f64, f64)]) -> (f64, f64) {
    let mut ys: Vec<f64> = curve.eval.iter().map(|p| p.1).collect();
    ys.extend(curve.references.iter().map(|r| r.value));
    ys.extend(average[average.len() / 2..].iter().map(|p| p.1));
    if ys.is_empty() {
        ys.extend(curve.training.iter().map(|p| p.1));
    }
    let ys: Vec<f64> = ys.into_iter().filter(|y| y.is_finite()).collect();
    let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1.0);
    (lo - pad, hi + pad)
}

/// Draws the curve as RGB pixels, `WIDTH` x `HEIGHT`, row-major.
pub fn render(curve: &Curve) -> Vec<u8> {
    let mut c = Canvas::new(WIDTH, HEIGHT);
    let average = moving_average(&curve.training, MOVING_AVERAGE);
    let x_max = curve
        .training
        .iter()
        .chain(&curve.eval)
        .map(|p| p.0)
        .fold(1.0, f64::max);
    let (y_lo, y_hi) = y_range(curve, &average);
    let plot = Frame {
        x0: LEFT as f64,
        x1: (WIDTH - RIGHT) as f64,
        y0: (HEIGHT - BOTTOM) as f64,
        y1: TOP as f64,
        x_max,
        y_lo,
        y_hi,
    };
    // grid and tick labels
    let xs = tick_step(x_max, 8.0);
    let mut x = 0.0;
    while x <= x_max + 1e-9 {
        let px = plot.px(x);
        c.line(px, plot.y0, px, plot.y1, GRID, 1);
        let label = format!("{x}");
        c.text(px - 6.0 * label.len() as f64, plot.y0 + 10.0, &label, BLACK);
        x += xs;
    }
    let ys = tick_step(y_hi - y_lo, 6.0);
    let mut y = (y_lo / ys).ceil() * ys;
    while y <= y_hi {
        let py = plot.py(y);
        c.line(plot.x0, py, plot.x1, py, GRID, 1);
        let label = format!("{y}");
        c.text(
            plot.x0 - 8.0 - 12.0 * label.len() as f64,
            py - 7.0,
            &label,
            BLACK,
        );
        y += ys;
    }
    c.rect(plot.x0, plot.y1, plot.x1, plot.y0, BLACK);
    c.text(plot.x0, 12.0, &curve.title, BLACK);
    c.text(
        (plot.x0 + plot.x1) / 2.0 - 42.0,
        HEIGHT as f64 - 24.0,
        "EPISODE",
        BLACK,
    );
    c.text(8.0, TOP as f64 - 22.0, "RETURN", BLACK);
    // data
    for &(x, y) in &curve.training {
        if plot.inside(y) {
            c.dot(plot.px(x), plot.py(y), DOTS, 1);
        }
    }
    for (i, r) in curve.references.iter().enumerate() {
        if plot.inside(r.value) {
            let py = plot.py(r.value);
            let colour = REFERENCE_COLOURS[i % REFERENCE_COLOURS.len()];
            c.dashed(plot.x0, plot.x1, py, colour);
        }
    }
    c.polyline(&plot, &average, AVERAGE, 2);
    c.polyline(&plot, &curve.eval, EVAL, 2);
    for &(x, y) in &curve.eval {
        if plot.inside(y) {
            c.dot(plot.px(x), plot.py(y), EVAL, 3);
        }
    }
    // legend
    let mut entries: Vec<(String, Rgb)> = vec![
        ("TRAINING EPISODES".into(), DOTS),
        (format!("MOVING AVERAGE ({MOVING_AVERAGE})"), AVERAGE),
    ];
    if !curve.eval.is_empty() {
        entries.push(("GREEDY EVALUATION".into(), EVAL));
    }
    for (i, r) in curve.references.iter().enumerate() {
        let colour = REFERENCE_COLOURS[i % REFERENCE_COLOURS.len()];
        entries.push((format!("{} {:.1}", r.name, r.value), colour));
    }
    let widest = entries.iter().map(|e| e.0.len()).max().unwrap_or(0) as f64;
    let (lx1, ly0) = (plot.x1 - 10.0, plot.y0 - 10.0 - 20.0 * entries.len() as f64);
    let lx0 = lx1 - 48.0 - 12.0 * widest;
    c.fill(lx0, ly0 - 6.0, lx1, plot.y0 - 6.0, WHITE);
    c.rect(lx0, ly0 - 6.0, lx1, plot.y0 - 6.0, BLACK);
    for (k, (name, colour)) in entries.iter().enumerate() {
        let y = ly0 + 20.0 * k as f64 + 7.0;
        c.line(lx0 + 8.0, y, lx0 + 36.0, y, *colour, 3);
        c.text(lx0 + 44.0, y - 7.0, name, BLACK);
    }
    c.pixels
}

/// Writes `curve` as a PNG at `path` (via a temporary file, so a reader never sees half a file).
pub fn write_png(curve: &Curve, path: &Path) -> Result<()> {
    let pixels = render(curve);
    let tmp = path.with_extension("png.tmp");
    {
        let file =
            std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), WIDTH as u32, HEIGHT as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&pixels)?;
        writer.finish()?;
    }
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
}

/// Data to pixel coordinates of the plotting frame.
struct Frame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    x_max: f64,
    y_lo: f64,
    y_hi: f64,
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        self.x0 + (self.x1 - self.x0) * x / self.x_max
    }
    fn py(&self, y: f64) -> f64 {
        self.y0 + (self.y1 - self.y0) * (y - self.y_lo) / (self.y_hi - self.y_lo)
    }
    fn inside(&self, y: f64) -> bool {
        y.is_finite() && y >= self.y_lo && y <= self.y_hi
    }
}

/// An RGB raster with the few drawing operations a line chart needs.
struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
}

impl Canvas {
    fn new(width: usize, height: usize) -> Self {
        Canvas {
            width,
            height,
            pixels: vec![255; width * height * 3],
        }
    }

    fn set(&mut self, x: i64, y: i64, colour: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = (y as usize * self.width + x as usize) * 3;
            self.pixels[i..i + 3].copy_from_slice(&colour);
        }
    }

    /// A filled square of side `2 r - 1` centred on (x, y).
    fn dot(&mut self, x: f64, y: f64, colour: Rgb, r: i64) {
        let (cx, cy) = (x.round() as i64, y.round() as i64);
        for dy in 1 - r..r {
            for dx in 1 - r..r {
                self.set(cx + dx, cy + dy, colour);
            }
        }
    }

    fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, colour: Rgb, width: i64) {
        let steps = (x1 - x0).abs().max((y1 - y0).abs()).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            self.dot(x0 + t * (x1 - x0), y0 + t * (y1 - y0), colour, width.max(1));
        }
    }

    fn dashed(&mut self, x0: f64, x1: f64, y: f64, colour: Rgb) {
        let mut x = x0;
        while x < x1 {
            self.line(x, y, (x + 10.0).min(x1), y, colour, 2);
            x += 16.0;
        }
    }

    /// Consecutive points joined; segments leaving the frame's y range are clamped to it.
    fn polyline(&mut self, frame: &Frame, points: &[(f64, f64)], colour: Rgb, width: i64) {
        let clamp = |y: f64| y.clamp(frame.y_lo, frame.y_hi);
        for pair in points.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if a.1.is_finite() && b.1.is_finite() {
                let (ya, yb) = (frame.py(clamp(a.1)), frame.py(clamp(b.1)));
                self.line(frame.px(a.0), ya, frame.px(b.0), yb, colour, width);
            }
        }
    }

    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, colour: Rgb) {
        self.line(x0, y0, x1, y0, colour, 1);
        self.line(x0, y1, x1, y1, colour, 1);
        self.line(x0, y0, x0, y1, colour, 1);
        self.line(x1, y0, x1, y1, colour, 1);
    }

    fn fill(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, colour: Rgb) {
        for y in y0.round() as i64..=y1.round() as i64 {
            for x in x0.round() as i64..=x1.round() as i64 {
                self.set(x, y, colour);
            }
        }
    }

    /// Text in the 5x7 font at twice its size (12 px per character), top-left at (x, y).
    fn text(&mut self, x: f64, y: f64, text: &str, colour: Rgb) {
        let (x, y) = (x.round() as i64, y.round() as i64);
        for (k, ch) in text.chars().enumerate() {
            let rows = glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0b10000 >> col) != 0 {
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let px = x + 12 * k as i64 + 2 * col + dx;
                            self.set(px, y + 2 * r as i64 + dy, colour);
                        }
                    }
                }
            }
        }
    }
}

/// Rows (5 bits, leftmost = 0b10000) of a character of the 5x7 font; lower case is drawn as
/// upper case, unknown characters as '?'.
fn glyph(ch: char) -> [u8; 7] {
    match ch.to_ascii_uppercase() {
        'A' => [14, 17, 17, 31, 17, 17, 17],
        'B' => [30, 17, 17, 30, 17, 17, 30],
        'C' => [14, 17, 16, 16, 16, 17, 14],
        'D' => [30, 17, 17, 17, 17, 17, 30],
        'E' => [31, 16, 16, 30, 16, 16, 31],
        'F' => [31, 16, 16, 30, 16, 16, 16],
        'G' => [14, 17, 16, 23, 17, 17, 15],
        'H' => [17, 17, 17, 31, 17, 17, 17],
        'I' => [14, 4, 4, 4, 4, 4, 14],
        'J' => [7, 2, 2, 2, 2, 18, 12],
        'K' => [17, 18, 20, 24, 20, 18, 17],
        'L' => [16, 16, 16, 16, 16, 16, 31],
        'M' => [17, 27, 21, 21, 17, 17, 17],
        'N' => [17, 17, 25, 21, 19, 17, 17],
        'O' => [14, 17, 17, 17, 17, 17, 14],
        'P' => [30, 17, 17, 30, 16, 16, 16],
        'Q' => [14, 17, 17, 17, 21, 18, 13],
        'R' => [30, 17, 17, 30, 20, 18, 17],
        'S' => [15, 16, 16, 14, 1, 1, 30],
        'T' => [31, 4, 4, 4, 4, 4, 4],
        'U' => [17, 17, 17, 17, 17, 17, 14],
        'V' => [17, 17, 17, 17, 17, 10, 4],
        'W' => [17, 17, 17, 21, 21, 21, 10],
        'X' => [17, 17, 10, 4, 10, 17, 17],
        'Y' => [17, 17, 10, 4, 4, 4, 4],
        'Z' => [31, 1, 2, 4, 8, 16, 31],
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [31, 2, 4, 2, 1, 17, 14],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        ' ' => [0; 7],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        '+' => [0, 4, 4, 31, 4, 4, 0],
        '=' => [0, 0, 31, 0, 31, 0, 0],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        ',' => [0, 0, 0, 0, 12, 4, 8],
        ':' => [0, 12, 12, 0, 12, 12, 0],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        '/' => [1, 2, 2, 4, 8, 8, 16],
        '%' => [24, 25, 2, 4, 8, 19, 3],
        '_' => [0, 0, 0, 0, 0, 0, 31],
        _ => [14, 17, 1, 2, 4, 0, 4],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel(pixels: &[u8], x: usize, y: usize) -> Rgb {
        let i = (y * WIDTH + x) * 3;
        [pixels[i], pixels[i + 1], pixels[i + 2]]
    }

    #[test]
    fn moving_average_by_hand() {
        let pts: Vec<(f64, f64)> = [1.0, 3.0, 5.0, 7.0]
            .iter()
            .enumerate()
            .map(|(i, &y)| (i as f64 + 1.0, y))
            .collect();
        let avg = moving_average(&pts, 2);
        assert_eq!(
            avg.iter().map(|p| p.1).collect::<Vec<_>>(),
            vec![1.0, 2.0, 4.0, 6.0]
        );
    }

    #[test]
    fn tick_steps_are_one_two_five() {
        assert_eq!(tick_step(6000.0, 8.0), 1000.0);
        assert_eq!(tick_step(100.0, 6.0), 20.0);
        assert_eq!(tick_step(3.0, 6.0), 0.5);
    }

    #[test]
    fn reference_line_is_drawn_at_its_value_and_written_as_png() {
        let training: Vec<(f64, f64)> = (1..=200).map(|e| (e as f64, e as f64)).collect();
        let curve = Curve {
            title: "test".into(),
            training,
            eval: vec![(100.0, 50.0), (200.0, 150.0)],
            references: vec![Reference {
                name: "ORACLE".into(),
                value: 120.0,
            }],
        };
        let pixels = render(&curve);
        assert_eq!(pixels.len(), WIDTH * HEIGHT * 3);
        let avg = moving_average(&curve.training, MOVING_AVERAGE);
        let (lo, hi) = y_range(&curve, &avg);
        let frame_h = (HEIGHT - BOTTOM - TOP) as f64;
        let y = ((HEIGHT - BOTTOM) as f64 - frame_h * (120.0 - lo) / (hi - lo)).round() as usize;
        // the first dash of the reference starts at the frame's left edge
        let on_line =
            (y - 1..=y + 1).any(|yy| pixel(&pixels, LEFT + 4, yy) == REFERENCE_COLOURS[0]);
        assert!(on_line, "no reference colour near y = {y}");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("curve.png");
        write_png(&curve, &path).unwrap();
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (WIDTH as u32, HEIGHT as u32));
        assert_eq!(&buf[..info.buffer_size()], &pixels[..]);
    }

    #[test]
    fn bad_csv_field_is_reported_with_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("episodes.csv");
        std::fs::write(&path, "episode,env,return\n1,0,5.0\n2,0,abc\n").unwrap();
        let err = read_pairs(&path, "return").unwrap_err().to_string();
        assert!(err.contains("line 3") && err.contains("return"), "{err}");
        assert_eq!(
            read_pairs(&path, "nope").unwrap_err().to_string(),
            format!("{}: line 1: no column `nope`", path.display())
        );
    }
}
