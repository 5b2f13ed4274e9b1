//! SVG figures of a report (plotters): grouped bars of normalised rewards, as the paper's
//! Fig. 2-5, and bars of relative differences with their 95 % confidence intervals, as a
//! picture of Tables 3-4.

use anyhow::Result;
use plotters::prelude::*;
use std::fmt::Write as _;

/// Text and legend drawn as plain SVG: plotters' SVG backend needs a font engine to place
/// text, which this build leaves out, so labels are added around what plotters draws.
#[derive(Default)]
struct Overlay(String);

impl Overlay {
    fn text(&mut self, (x, y): (i32, i32), anchor: &str, size: u32, content: &str) {
        let escaped = content
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        let _ = write!(
            self.0,
            r#"<text x="{x}" y="{y}" font-family="sans-serif" font-size="{size}" text-anchor="{anchor}">{escaped}</text>"#
        );
    }

    fn swatch(&mut self, (x, y): (i32, i32), color: &RGBAColor, label: &str) {
        let (r, g, b) = (color.0, color.1, color.2);
        let _ = write!(
            self.0,
            r#"<rect x="{x}" y="{}" width="12" height="10" fill="rgb({r},{g},{b})"/>"#,
            y - 9
        );
        self.text((x + 16, y), "start", 13, label);
    }

    fn dot(&mut self, (x, y): (i32, i32), label: &str) {
        let _ = write!(
            self.0,
            r#"<circle cx="{}" cy="{}" r="5" fill="black"/>"#,
            x + 6,
            y - 4
        );
        self.text((x + 16, y), "start", 13, label);
    }

    /// Title, y ticks and axis description.
    fn frame(&mut self, title: &str, y_desc: &str, size: (u32, u32), ticks: &[(f64, (i32, i32))]) {
        self.text((size.0 as i32 / 2, 24), "middle", 17, title);
        for (v, (x, y)) in ticks {
            self.text((x - 6, y + 4), "end", 12, &format!("{v:.2}"));
        }
        let (x, y) = (18, size.1 as i32 / 2);
        let _ = write!(
            self.0,
            r#"<text x="{x}" y="{y}" font-family="sans-serif" font-size="13" text-anchor="middle" transform="rotate(-90 {x} {y})">{y_desc}</text>"#
        );
    }

    fn into_svg(self, svg: String) -> String {
        svg.replace("</svg>", &format!("{}</svg>", self.0))
    }
}

/// About five round tick values between lo and hi.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-9);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(raw);
    let mut v = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while v <= hi + 1e-12 {
        out.push(if v.abs() < 1e-12 { 0.0 } else { v });
        v += step;
    }
    out
}

/// One series of bars: a value (or none) per category, and per category the values of the
/// training seeds (drawn as points over the bar) and their 95 % interval (a whisker).
pub struct Series {
    pub name: String,
    pub values: Vec<Option<f64>>,
    /// Per category, one value per training seed (empty: no points).
    pub points: Vec<Vec<f64>>,
    /// Per category, the interval over seeds (none: no whisker).
    pub intervals: Vec<Option<(f64, f64)>>,
}

/// Axes of a category chart: `n` category slots on x, `y` on y, a horizontal mesh only,
/// `legend_px` on the right for the legend; the text is drawn by [`Overlay`].
fn category_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    n: f64,
    y: std::ops::Range<f64>,
    legend_px: u32,
) -> Result<
    ChartContext<
        'a,
        SVGBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
> {
    let mut chart = ChartBuilder::on(root)
        .margin_top(40)
        .margin_right(legend_px)
        .margin_left(15)
        .margin_bottom(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..n, y)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_labels(0)
        .draw()?;
    Ok(chart)
}

/// Grouped bars: categories along x, one bar per series in each, each seed a point over its
/// bar and the seeds' interval a whisker; a dashed line at `reference`.
pub fn grouped_bars(
    title: &str,
    y_desc: &str,
    categories: &[String],
    series: &[Series],
    reference: Option<f64>,
) -> Result<String> {
    let values = series.iter().flat_map(|s| {
        let whiskers = s.intervals.iter().flatten().flat_map(|(l, h)| [*l, *h]);
        s.values
            .iter()
            .flatten()
            .copied()
            .chain(s.points.iter().flatten().copied())
            .chain(whiskers)
    });
    let (lo, hi) = values
        .chain(reference)
        .filter(|v| v.is_finite())
        .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let pad = 0.08 * (hi - lo).max(1e-6);
    let (y0, y1) = (lo - if lo < 0.0 { pad } else { 0.0 }, hi + pad);
    let n = categories.len().max(1) as f64;
    let size = (900u32, 480u32);
    let mut overlay = Overlay::default();
    let mut svg = String::new();
    {
        crate::figures::register_font();
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = category_chart(&root, n, y0..y1, 170)?;
        let width = 0.8 / series.len().max(1) as f64;
        for (i, s) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart.draw_series(s.values.iter().enumerate().filter_map(|(k, v)| {
                let v = (*v).filter(|v| v.is_finite())?;
                let x = k as f64 + 0.1 + i as f64 * width;
                Some(Rectangle::new(
                    [(x, 0.0), (x + width * 0.92, v)],
                    color.filled(),
                ))
            }))?;
            draw_seeds(&mut chart, s, |k| {
                k as f64 + 0.1 + (i as f64 + 0.46) * width
            })?;
            let legend = (size.0 as i32 - 160, 60 + 20 * i as i32);
            overlay.swatch(legend, &color, &s.name);
        }
        if series
            .iter()
            .any(|s| s.points.iter().any(|p| !p.is_empty()))
        {
            let y = 60 + 20 * series.len() as i32;
            overlay.dot((size.0 as i32 - 160, y), "a training seed");
            overlay.text(
                (size.0 as i32 - 160, y + 20),
                "start",
                12,
                "whisker: 95 % CI",
            );
        }
        if let Some(r) = reference {
            chart.draw_series(DashedLineSeries::new(
                vec![(0.0, r), (n, r)],
                6,
                4,
                BLACK.stroke_width(1),
            ))?;
        }
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (n, 0.0)],
            BLACK.stroke_width(1),
        )))?;
        let at = |x: f64, y: f64| chart.as_coord_spec().translate(&(x, y));
        for (k, c) in categories.iter().enumerate() {
            let (x, y) = at(k as f64 + 0.5, y0);
            overlay.text((x, y + 18), "middle", 13, c);
        }
        let tick_px: Vec<(f64, (i32, i32))> =
            ticks(y0, y1).into_iter().map(|v| (v, at(0.0, v))).collect();
        overlay.frame(title, y_desc, size, &tick_px);
        root.present()?;
    }
    Ok(overlay.into_svg(svg))
}

/// The points of a series' training seeds and its whiskers, at x = `center(category)`.
fn draw_seeds<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    s: &Series,
    center: impl Fn(usize) -> f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let finite = |v: &&f64| v.is_finite();
    chart
        .draw_series(s.points.iter().enumerate().flat_map(|(k, vs)| {
            let x = center(k);
            vs.iter()
                .filter(finite)
                .map(move |v| Circle::new((x, *v), 3, BLACK.filled()))
        }))
        .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
    chart
        .draw_series(s.intervals.iter().enumerate().filter_map(|(k, ci)| {
            let (l, h) = (*ci)?;
            (l.is_finite() && h.is_finite()).then(|| {
                PathElement::new(vec![(center(k), l), (center(k), h)], BLACK.stroke_width(1))
            })
        }))
        .map_err(|e| anyhow::anyhow!("drawing: {e}"))?;
    Ok(())
}

/// One bar per category with a 95 % interval, the paper's values as black dots, and each
/// training seed's value as a hollow point beside the bar's centre.
pub fn bars_with_intervals(
    title: &str,
    y_desc: &str,
    categories: &[String],
    ours: &[Option<(f64, f64, f64)>],
    paper: &[Option<f64>],
    seeds: &[Vec<f64>],
) -> Result<String> {
    let all = ours
        .iter()
        .flatten()
        .flat_map(|(m, l, h)| [*m, *l, *h])
        .chain(paper.iter().flatten().copied())
        .chain(seeds.iter().flatten().copied())
        .filter(|v| v.is_finite());
    let (lo, hi) = all.fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let pad = 0.1 * (hi - lo).max(1e-6);
    let (y0, y1) = (lo - pad, hi + pad);
    let n = categories.len().max(1) as f64;
    let size = (860u32, 440u32);
    let mut overlay = Overlay::default();
    let mut svg = String::new();
    {
        crate::figures::register_font();
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = category_chart(&root, n, y0..y1, 190)?;
        let color = Palette99::pick(0).to_rgba();
        chart.draw_series(ours.iter().enumerate().filter_map(|(k, v)| {
            let (m, _, _) = (*v)?;
            let x = k as f64 + 0.25;
            Some(Rectangle::new([(x, 0.0), (x + 0.5, m)], color.filled()))
        }))?;
        chart.draw_series(ours.iter().enumerate().filter_map(|(k, v)| {
            let (_, l, h) = (*v)?;
            let x = k as f64 + 0.5;
            Some(PathElement::new(
                vec![(x, l), (x, h)],
                BLACK.stroke_width(2),
            ))
        }))?;
        chart.draw_series(
            paper
                .iter()
                .enumerate()
                .filter_map(|(k, v)| Some(Circle::new((k as f64 + 0.5, (*v)?), 5, BLACK.filled()))),
        )?;
        chart.draw_series(seeds.iter().enumerate().flat_map(|(k, vs)| {
            vs.iter()
                .filter(|v| v.is_finite())
                .map(move |v| Circle::new((k as f64 + 0.65, *v), 3, BLACK.stroke_width(1)))
        }))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (n, 0.0)],
            BLACK.stroke_width(1),
        )))?;
        let at = |x: f64, y: f64| chart.as_coord_spec().translate(&(x, y));
        for (k, c) in categories.iter().enumerate() {
            let (x, y) = at(k as f64 + 0.5, y0);
            overlay.text((x, y + 18), "middle", 13, c);
        }
        overlay.swatch((size.0 as i32 - 180, 60), &color, "ours (95 % CI, paired)");
        overlay.dot((size.0 as i32 - 180, 80), "paper");
        if seeds.iter().any(|s| !s.is_empty()) {
            overlay.text(
                (size.0 as i32 - 180, 100),
                "start",
                12,
                "open circles: training seeds",
            );
        }
        let tick_px: Vec<(f64, (i32, i32))> =
            ticks(y0, y1).into_iter().map(|v| (v, at(0.0, v))).collect();
        overlay.frame(title, y_desc, size, &tick_px);
        root.present()?;
    }
    Ok(overlay.into_svg(svg))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_are_drawn_for_every_value_given() {
        let svg = grouped_bars(
            "t",
            "y",
            &["a".into(), "b".into()],
            &[
                Series {
                    name: "p".into(),
                    values: vec![Some(1.0), Some(0.5)],
                    points: vec![Vec::new(), Vec::new()],
                    intervals: vec![None, None],
                },
                Series {
                    name: "q".into(),
                    values: vec![None, Some(0.25)],
                    points: vec![Vec::new(), Vec::new()],
                    intervals: vec![None, None],
                },
            ],
            Some(1.0),
        )
        .unwrap();
        assert!(svg.starts_with("<svg"));
        // background + 3 bars + 2 legend swatches (None draws no bar)
        let rects = svg.matches("<rect").count();
        assert_eq!(rects, 1 + 3 + 2, "{svg}");
        assert_eq!(svg.matches("<circle").count(), 0, "no seeds, no points");
        for label in [">a<", ">b<", ">p<", ">q<", ">t<", ">y<"] {
            assert!(svg.contains(label), "{label} in {svg}");
        }
        assert!(svg.trim_end().ends_with("</svg>"));
    }

    #[test]
    fn every_seed_is_a_point_over_its_bar_with_a_whisker() {
        let series = |points: Vec<Vec<f64>>, intervals| Series {
            name: "p".into(),
            values: vec![Some(1.0), Some(0.5)],
            points,
            intervals,
        };
        let svg = grouped_bars(
            "t",
            "y",
            &["a".into(), "b".into()],
            &[series(
                vec![vec![0.9, 1.0, 1.1], vec![0.4, 2.5, 0.6]],
                vec![Some((0.75, 1.25)), None],
            )],
            Some(1.0),
        )
        .unwrap();
        // six seed points and the legend's dot
        assert_eq!(svg.matches("<circle").count(), 6 + 1, "{svg}");
        assert!(svg.contains(">a training seed<") && svg.contains("95 % CI"));
        // the y axis reaches the highest point (2.5), far above every bar: a tick at 2.00
        assert!(svg.contains(">2.00<"), "{svg}");
        // two bars + one swatch + background: points are circles, not bars
        assert_eq!(svg.matches("<rect").count(), 1 + 2 + 1, "{svg}");
        let lines = |s: &str| s.matches("<polyline").count() + s.matches("<line").count();
        let without = grouped_bars(
            "t",
            "y",
            &["a".into(), "b".into()],
            &[series(
                vec![vec![0.9, 1.0, 1.1], vec![0.4, 2.5, 0.6]],
                vec![None, None],
            )],
            Some(1.0),
        )
        .unwrap();
        assert_eq!(lines(&svg), lines(&without) + 1, "one whisker");
    }

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            ticks(0.0, 1.0),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let t = ticks(-37.0, 12.0);
        assert!(t.first().unwrap() >= &-37.0 && t.last().unwrap() <= &12.0);
        assert!(t.contains(&0.0) && t.len() >= 4, "{t:?}");
    }
}
