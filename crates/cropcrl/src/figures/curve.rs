//! The learning curve of a run directory (`curve.png`, `curve.svg`): the return of every
//! training episode (light dots), its moving average, the greedy evaluation at each
//! checkpoint (eval.csv) and horizontal reference lines (baselines on the evaluation seed).

use super::{plot_err, png_bytes, svg_text, write, FONT};
use anyhow::{bail, Context, Result};
use plotters::prelude::*;
use std::path::Path;

/// Episodes of the moving average.
pub const MOVING_AVERAGE: usize = 100;

/// Size of the figure, pixels.
pub const WIDTH: u32 = 960;
pub const HEIGHT: u32 = 560;

const DOTS: RGBColor = RGBColor(170, 200, 235);
const AVERAGE: RGBColor = RGBColor(20, 80, 200);
const EVAL: RGBColor = RGBColor(220, 40, 30);
/// Colours of the reference lines, in order.
pub const REFERENCE_COLOURS: [RGBColor; 4] = [
    RGBColor(0, 150, 60),
    RGBColor(230, 140, 0),
    RGBColor(120, 120, 120),
    RGBColor(150, 0, 150),
];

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

/// Draws `curve` on any plotters drawing area.
pub fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    curve: &Curve,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    area.fill(&WHITE).map_err(plot_err)?;
    let average = moving_average(&curve.training, MOVING_AVERAGE);
    let x_max = curve
        .training
        .iter()
        .chain(&curve.eval)
        .map(|p| p.0)
        .fold(1.0, f64::max);
    let (y_lo, y_hi) = y_range(curve, &average);
    let mut chart = ChartBuilder::on(area)
        .caption(&curve.title, (FONT, 20))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max, y_lo..y_hi)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("episode")
        .y_desc("return")
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(plot_err)?;
    let inside = |y: f64| (y_lo..=y_hi).contains(&y);
    chart
        .draw_series(
            curve
                .training
                .iter()
                .filter(|p| inside(p.1))
                .map(|&p| Circle::new(p, 2, DOTS.filled())),
        )
        .map_err(plot_err)?
        .label("training episodes")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, DOTS.filled()));
    for (i, r) in curve.references.iter().enumerate() {
        let colour = REFERENCE_COLOURS[i % REFERENCE_COLOURS.len()];
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, r.value), (x_max, r.value)],
                8,
                6,
                colour.stroke_width(2),
            ))
            .map_err(plot_err)?
            .label(format!("{} {:.1}", r.name, r.value))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .draw_series(LineSeries::new(average, AVERAGE.stroke_width(2)))
        .map_err(plot_err)?
        .label(format!("moving average ({MOVING_AVERAGE})"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], AVERAGE.stroke_width(2)));
    if !curve.eval.is_empty() {
        chart
            .draw_series(LineSeries::new(curve.eval.clone(), EVAL.stroke_width(2)))
            .map_err(plot_err)?
            .label("greedy evaluation")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], EVAL.stroke_width(2)));
        chart
            .draw_series(curve.eval.iter().map(|&p| Circle::new(p, 3, EVAL.filled())))
            .map_err(plot_err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// PNG bytes of `curve`.
pub fn png(curve: &Curve) -> Result<Vec<u8>> {
    png_bytes(WIDTH, HEIGHT, |a| draw(a, curve))
}

/// SVG text of `curve`.
pub fn svg(curve: &Curve) -> Result<String> {
    svg_text(WIDTH, HEIGHT, |a| draw(a, curve))
}

/// Writes `curve` as a PNG at `path` and as an SVG beside it, each atomically.
pub fn write_png(curve: &Curve, path: &Path) -> Result<()> {
    write(path, &png(curve)?)?;
    write(&path.with_extension("svg"), svg(curve)?.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn png_and_svg_hold_the_curve_and_its_labels() {
        let training: Vec<(f64, f64)> = (1..=200).map(|e| (e as f64, e as f64)).collect();
        let curve = Curve {
            title: "test run".into(),
            training,
            eval: vec![(100.0, 50.0), (200.0, 150.0)],
            references: vec![Reference {
                name: "ORACLE".into(),
                value: 120.0,
            }],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("curve.png");
        write_png(&curve, &path).unwrap();
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (WIDTH, HEIGHT));
        let pixels = &buf[..info.buffer_size()];
        let has = |c: RGBColor| pixels.chunks(3).any(|p| p == [c.0, c.1, c.2]);
        assert!(has(REFERENCE_COLOURS[0]), "no reference line");
        assert!(has(EVAL), "no evaluation");
        // real text: anti-aliased glyphs leave grey pixels
        assert!(pixels
            .chunks(3)
            .any(|p| p[0] == p[1] && p[1] == p[2] && (60..200).contains(&p[0])));
        let svg = std::fs::read_to_string(path.with_extension("svg")).unwrap();
        for label in [
            "test run",
            "episode",
            "return",
            "ORACLE 120.0",
            "greedy evaluation",
        ] {
            assert!(svg.contains(label), "{label} not in the SVG");
        }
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
