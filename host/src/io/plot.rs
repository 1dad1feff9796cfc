//! SVG plots of results (plotters).

use plotters::coord::combinators::{BindKeyPoints, IntoLogRange};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A labelled series.
pub struct Series<'a> {
    pub label: &'a str,
    pub points: &'a [(f64, f64)],
    pub color: RGBColor,
}

/// One panel of a figure.
pub struct Panel<'a> {
    pub y_label: &'a str,
    pub series: Vec<Series<'a>>,
}

fn range(points: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in points.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Ticks at the multiples of a 1-2-5 step in `[lo, hi]`, at most about `max` of them;
/// `whole` keeps the step at least 1 (a count's axis: no tick between two counts).
/// Returns the ticks and the decimals that print them exactly.
fn ticks(lo: f64, hi: f64, max: usize, whole: bool) -> (Vec<f64>, usize) {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (vec![lo], 0);
    }
    let rough = span / max.max(1) as f64;
    let decade = 10f64.powf(rough.log10().floor());
    let mut step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= rough)
        .unwrap_or(10.0 * decade);
    if whole {
        step = step.max(1.0).round();
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    ((first..=last).map(|k| k as f64 * step).collect(), decimals)
}

/// A linear axis over `lo..hi` whose ticks are given ([`ticks`]): plotters' own choice
/// can put ticks between two whole counts.
struct Ticked {
    linear: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ticked {
    fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        Self {
            linear: (lo..hi).into(),
            ticks,
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }
    fn key_points<H: KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        self.ticks.clone()
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.linear.range()
    }
}

/// Panels stacked vertically over a shared x axis; returns the SVG text.
pub fn stacked(title: &str, x_label: &str, panels: &[Panel<'_>]) -> anyhow::Result<String> {
    stacked_on(title, x_label, false, panels)
}

/// [`stacked`] over a count (evaluations, revisions): x ticks at whole numbers only.
pub fn stacked_over_counts(
    title: &str,
    x_label: &str,
    panels: &[Panel<'_>],
) -> anyhow::Result<String> {
    stacked_on(title, x_label, true, panels)
}

fn stacked_on(
    title: &str,
    x_label: &str,
    whole_x: bool,
    panels: &[Panel<'_>],
) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let height = 320 * panels.len() as u32 + 40;
        let root = SVGBackend::with_string(&mut svg, (820, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let root = root
            .titled(title, ("sans-serif", 20))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let areas = root.split_evenly((panels.len(), 1));
        let all_x = || {
            panels
                .iter()
                .flat_map(|p| p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)))
        };
        let (x0, x1) = range(all_x());
        let (x_ticks, x_decimals) = ticks(x0, x1, 10, whole_x);
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let (y0, y1) = range(
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|q| q.1)),
            );
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(64)
                .build_cartesian_2d(Ticked::new(x0, x1, x_ticks.clone()), y0..y1)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            chart
                .configure_mesh()
                .x_label_formatter(&|v| format!("{v:.x_decimals$}"))
                .x_desc(x_label)
                .y_desc(panel.y_label)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            for s in &panel.series {
                let color = s.color;
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| anyhow::anyhow!("{e}"))?
                    .label(s.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| anyhow::anyhow!("{e}"))?;
        }
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(svg)
}

/// A scatter plot of `points`; `reference` draws a line through two points (the 1:1 line
/// of a parity plot, the zero line of a residual plot). Returns the SVG text.
pub fn scatter(
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64)],
    reference: Option<[(f64, f64); 2]>,
) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("{e}");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let refs = reference.iter().flatten();
        let (x0, x1) = range(points.iter().map(|p| p.0).chain(refs.clone().map(|p| p.0)));
        let (y0, y1) = range(points.iter().map(|p| p.1).chain(refs.map(|p| p.1)));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        if let Some(line) = reference {
            chart
                .draw_series(LineSeries::new(line, BLACK.mix(0.5).stroke_width(1)))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(
                points
                    .iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .map(|&p| Circle::new(p, 4, BLUE.filled())),
            )
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// A line with markers over integer x (revisions), e.g. the error per model revision, each
/// point labelled (the model's effects).
pub fn revisions(
    title: &str,
    y_label: &str,
    values: &[f64],
    labels: &[String],
) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("{e}");
    let points: Vec<(f64, f64)> = values
        .iter()
        .enumerate()
        .map(|(i, &v)| ((i + 1) as f64, v))
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (x0, x1) = (0.5, values.len().max(1) as f64 + 0.5);
        let (_, y1) = range(values.iter().copied());
        let (x_ticks, _) = ticks(x0, x1, 20, true);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(Ticked::new(x0, x1, x_ticks), 0.0..y1.max(1e-9))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("model revision (ledger line)")
            .y_desc(y_label)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(points.clone(), BLUE.stroke_width(2)))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 5, BLUE.filled())))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                points.iter().zip(labels).map(|(&(x, y), l)| {
                    Text::new(l.clone(), (x, y), ("sans-serif", 12).into_font())
                }),
            )
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Colours of the crack kinds, the paper's (Figs. 11-16: green tensile, red shear).
const TENSILE_GREEN: RGBColor = RGBColor(20, 150, 40);
const SHEAR_RED: RGBColor = RGBColor(210, 30, 30);

/// One crack on a [`crack_map`]: its midpoint and the direction of its plane (mm, unit).
pub struct CrackMark {
    pub at_mm: (f64, f64),
    pub along: (f64, f64),
    pub shear: bool,
}

/// The specimen (`size_mm`: width x height, equal scales) with the joint profile and one
/// short stroke per crack along its plane, shear red and tensile green as in the paper's
/// Figs. 11-16. Returns the SVG text.
pub fn crack_map(
    title: &str,
    size_mm: (f64, f64),
    profile_mm: &[(f64, f64)],
    cracks: &[CrackMark],
) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("{e}");
    let (w, h) = size_mm;
    if !(w > 0.0 && h > 0.0 && w.is_finite() && h.is_finite()) {
        anyhow::bail!("crack map of a {w} x {h} mm specimen");
    }
    let plot_w = 800.0;
    let (margin, x_area, y_area) = (12, 40, 50);
    let height = (plot_w * h / w) as u32 + 2 * margin + x_area + 30;
    let width = plot_w as u32 + 2 * margin + y_area;
    // Stroke half-length: 0.6 % of the width (about a disc at the paper's resolution).
    let half = 0.006 * w;
    let (tensile, shear) = (TENSILE_GREEN, SHEAR_RED);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(margin)
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(0.0..w, 0.0..h)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (mm)")
            .y_desc("y (mm)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(
                profile_mm.iter().copied(),
                BLACK.mix(0.6).stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        for (is_shear, color, label) in [(false, tensile, "tensile"), (true, shear, "shear")] {
            let marks: Vec<_> = cracks
                .iter()
                .filter(|c| c.shear == is_shear)
                .filter(|c| c.at_mm.0.is_finite() && c.at_mm.1.is_finite())
                .collect();
            let count = marks.len();
            chart
                .draw_series(marks.into_iter().map(|c| {
                    let (x, y) = c.at_mm;
                    let (dx, dy) = (c.along.0 * half, c.along.1 * half);
                    PathElement::new(
                        vec![(x - dx, y - dy), (x + dx, y + dy)],
                        color.stroke_width(2),
                    )
                }))
                .map_err(|e| err(&e))?
                .label(format!("{label} ({count})"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// A rose diagram of crack plane angles (`counts[k] = [tensile, shear]` in bin `k` of
/// `180 / counts.len()` degrees from the horizontal, counter-clockwise), each bin drawn
/// at its angle and at the opposite one, its radius proportional to its count, shear
/// stacked on tensile (red on green, as the crack map). Returns the SVG text.
pub fn rose(title: &str, counts: &[[u64; 2]]) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("{e}");
    if counts.is_empty() {
        anyhow::bail!("a rose diagram needs at least one bin");
    }
    let (tensile, shear) = (TENSILE_GREEN, SHEAR_RED);
    let most = counts.iter().map(|c| c[0] + c[1]).max().unwrap_or(0).max(1);
    // Reference rings at whole counts, the outermost at or just beyond the largest bin:
    // the unit radius.
    let ring_step = most.div_ceil(4);
    let rings = most.div_ceil(ring_step);
    let largest = (ring_step * rings) as f64;
    let width_deg = 180.0 / counts.len() as f64;
    // The outline of an annular sector between radii r0 < r1 (unit = the largest bin).
    let sector = |from_deg: f64, r0: f64, r1: f64| -> Vec<(f64, f64)> {
        let steps = 8;
        let at = |r: f64, j: usize| {
            let a = (from_deg + width_deg * j as f64 / steps as f64).to_radians();
            (r * a.cos(), r * a.sin())
        };
        let mut v: Vec<_> = (0..=steps).map(|j| at(r1, j)).collect();
        v.extend((0..=steps).rev().map(|j| at(r0, j)));
        v
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(16)
            .build_cartesian_2d(-1.25..1.25, -1.25..1.25)
            .map_err(|e| err(&e))?;
        for (k, c) in counts.iter().enumerate() {
            let (rt, rs) = (c[0] as f64 / largest, (c[0] + c[1]) as f64 / largest);
            for from in [k as f64 * width_deg, k as f64 * width_deg + 180.0] {
                if c[0] > 0 {
                    chart
                        .draw_series([Polygon::new(sector(from, 0.0, rt), tensile.filled())])
                        .map_err(|e| err(&e))?;
                }
                if c[1] > 0 {
                    chart
                        .draw_series([Polygon::new(sector(from, rt, rs), shear.filled())])
                        .map_err(|e| err(&e))?;
                }
            }
        }
        // Reference circles (over the wedges).
        for q in (1..=rings).map(|k| (k * ring_step) as f64 / largest) {
            let ring = (0..=72).map(|j| {
                let a = (5.0 * j as f64).to_radians();
                (q * a.cos(), q * a.sin())
            });
            chart
                .draw_series(LineSeries::new(ring, BLACK.mix(0.25)))
                .map_err(|e| err(&e))?;
            chart
                .draw_series([Text::new(
                    format!("{:.0}", q * largest),
                    (q * 0.72, q * 0.72),
                    ("sans-serif", 11).into_font(),
                )])
                .map_err(|e| err(&e))?;
        }
        for (label, x, y) in [("0", 1.03, 0.02), ("90", -0.04, 1.08), ("180", -1.22, 0.02)] {
            chart
                .draw_series([Text::new(label, (x, y), ("sans-serif", 12).into_font())])
                .map_err(|e| err(&e))?;
        }
        let totals = counts
            .iter()
            .fold([0, 0], |t, c| [t[0] + c[0], t[1] + c[1]]);
        chart
            .draw_series([Text::new(
                format!(
                    "crack plane angle from the shear direction (deg); \
                     tensile (green) {}, shear (red) {}",
                    totals[0], totals[1]
                ),
                (-1.2, -1.2),
                ("sans-serif", 13).into_font(),
            )])
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// One set of [`ratio_bars`]: per category, `(ratio, its error bar's half-height)`, or
/// none.
pub struct RatioSet<'a> {
    pub label: &'a str,
    pub values: &'a [Option<(f64, f64)>],
    pub color: RGBColor,
}

/// Ratios near 1 with error bars over categories (`labels`), one marker series per set,
/// side by side in each category; `None` leaves a set's marker out. A line marks 1.
pub fn ratio_bars(title: &str, labels: &[String], sets: &[RatioSet<'_>]) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("{e}");
    let mut svg = String::new();
    {
        // Below the chart: the sets' key (not over the markers), then the categories.
        let height = 380 + 22 + 18 * labels.len() as u32;
        let whole = SVGBackend::with_string(&mut svg, (820, height)).into_drawing_area();
        whole.fill(&WHITE).map_err(|e| err(&e))?;
        let (root, legend) = whole.split_vertically(370);
        let all = sets
            .iter()
            .flat_map(|s| s.values.iter().flatten())
            .flat_map(|&(m, sd)| [m - sd, m + sd])
            .chain([1.0]);
        let (y0, y1) = range(all);
        let n = labels.len().max(1) as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.5..n - 0.5, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(labels.len().max(1))
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    format!("{}", i as usize + 1)
                } else {
                    String::new()
                }
            })
            .x_desc("target (numbered as listed below)")
            .y_desc("ratio")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(
                [(-0.5, 1.0), (n - 0.5, 1.0)],
                BLACK.mix(0.5).stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        let k = sets.len().max(1) as f64;
        for (j, set) in sets.iter().enumerate() {
            let (name, values, color) = (set.label, set.values, set.color);
            let dx = (j as f64 - (k - 1.0) / 2.0) * 0.15;
            let pts: Vec<(f64, f64, f64)> = values
                .iter()
                .enumerate()
                .filter_map(|(i, v)| v.map(|(m, sd)| (i as f64 + dx, m, sd)))
                .filter(|p| p.1.is_finite() && p.2.is_finite())
                .collect();
            chart
                .draw_series(pts.iter().map(|&(x, m, sd)| {
                    ErrorBar::new_vertical(x, m - sd, m, m + sd, color.stroke_width(2), 8)
                }))
                .map_err(|e| err(&e))?;
            let key_x = 86 + 220 * j as i32;
            legend
                .draw(&Circle::new((key_x, 7), 4, color.filled()))
                .map_err(|e| err(&e))?;
            legend
                .draw(&Text::new(name, (key_x + 10, 0), ("sans-serif", 13)))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|&(x, m, _)| Circle::new((x, m), 4, color.filled())),
                )
                .map_err(|e| err(&e))?;
        }
        for (i, l) in labels.iter().enumerate() {
            legend
                .draw(&Text::new(
                    format!("{}: {l}", i + 1),
                    (80, 22 + 18 * i as i32),
                    ("sans-serif", 13),
                ))
                .map_err(|e| err(&e))?;
        }
        whole.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// One column of a [`cases`] panel: one set of specimens (the lab's, the DEM's packings),
/// each value a point, their mean a bar with the standard deviation as an error bar; `mean`
/// stands alone where the values are not known (a laboratory mean without its specimens).
pub struct CaseColumn<'a> {
    pub label: &'a str,
    pub values: &'a [f64],
    pub mean: Option<f64>,
    /// Lines printed over the column (the mean, its error, the failure mode).
    pub notes: Vec<String>,
    pub color: RGBColor,
}

/// One case of [`cases`] (one angle and normal stress), its own panel and y axis.
pub struct CasePanel<'a> {
    pub title: String,
    pub columns: Vec<CaseColumn<'a>>,
    /// A band shaded across the panel (a tolerance about the lab mean), low and high.
    pub band: Option<(f64, f64)>,
}

/// Mean and sample standard deviation of the finite values (sd 0 for one).
fn mean_sd(values: &[f64]) -> Option<(f64, f64)> {
    let v: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    Some((mean, var.sqrt()))
}

/// Cases side by side, each in its own panel with its own y axis (the cases differ in
/// normal stress, so no line joins them): in each, a column per set of specimens with its
/// points, mean and spread, and its notes over it. Returns the SVG text.
pub fn cases(title: &str, y_label: &str, panels: &[CasePanel<'_>]) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("{e}");
    if panels.is_empty() {
        anyhow::bail!("a case plot needs at least one case");
    }
    let lines = panels
        .iter()
        .flat_map(|p| p.columns.iter().map(|c| c.notes.len()))
        .max()
        .unwrap_or(0);
    let mut svg = String::new();
    {
        let width = 330 * panels.len() as u32 + 40;
        let whole = SVGBackend::with_string(&mut svg, (width, 480)).into_drawing_area();
        whole.fill(&WHITE).map_err(|e| err(&e))?;
        let whole = whole
            .titled(title, ("sans-serif", 18))
            .map_err(|e| err(&e))?;
        let areas = whole.split_evenly((1, panels.len()));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let columns = panel.columns.len().max(1);
            let stats: Vec<Option<(f64, f64)>> = panel
                .columns
                .iter()
                .map(|c| mean_sd(c.values).or(c.mean.map(|m| (m, 0.0))))
                .collect();
            let (lo, hi) = range(
                panel
                    .columns
                    .iter()
                    .flat_map(|c| c.values.iter().copied().chain(c.mean))
                    .chain(panel.band.into_iter().flat_map(|(a, b)| [a, b]))
                    .chain(stats.iter().flatten().flat_map(|&(m, sd)| [m - sd, m + sd])),
            );
            // Head room for the notes, 7 % of the data's span per line.
            let y1 = hi + 0.07 * (hi - lo) * lines as f64 + 0.05 * (hi - lo);
            let (y_ticks, y_decimals) = ticks(lo, hi, 6, false);
            let n = columns as f64;
            let x_ticks: Vec<f64> = (0..columns).map(|i| i as f64).collect();
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 15))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(56)
                .build_cartesian_2d(
                    Ticked::new(-0.6, n - 0.4, x_ticks),
                    Ticked::new(lo, y1, y_ticks),
                )
                .map_err(|e| err(&e))?;
            let names: Vec<&str> = panel.columns.iter().map(|c| c.label).collect();
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_label_formatter(&|x| {
                    let i = x.round();
                    if i >= 0.0 && (i as usize) < names.len() {
                        names[i as usize].to_string()
                    } else {
                        String::new()
                    }
                })
                .y_label_formatter(&|v| format!("{v:.y_decimals$}"))
                .y_desc(y_label)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| err(&e))?;
            if let Some((a, b)) = panel.band {
                chart
                    .draw_series([Rectangle::new(
                        [(-0.6, a), (n - 0.4, b)],
                        RGBColor(120, 120, 120).mix(0.15).filled(),
                    )])
                    .map_err(|e| err(&e))?;
            }
            for (i, (column, stat)) in panel.columns.iter().zip(&stats).enumerate() {
                let (x, color) = (i as f64, column.color);
                let k = column.values.len();
                // The points spread across the column in their order, clear of the bar.
                let spread = |j: usize| {
                    if k > 1 {
                        -0.25 + 0.5 * j as f64 / (k - 1) as f64
                    } else {
                        0.0
                    }
                };
                chart
                    .draw_series(
                        column
                            .values
                            .iter()
                            .enumerate()
                            .filter(|(_, v)| v.is_finite())
                            .map(|(j, &v)| {
                                Circle::new((x + spread(j), v), 4, color.mix(0.7).stroke_width(1))
                            }),
                    )
                    .map_err(|e| err(&e))?;
                if let Some((m, sd)) = *stat {
                    chart
                        .draw_series(LineSeries::new(
                            [(x - 0.32, m), (x + 0.32, m)],
                            color.stroke_width(3),
                        ))
                        .map_err(|e| err(&e))?;
                    if sd > 0.0 {
                        chart
                            .draw_series([ErrorBar::new_vertical(
                                x + 0.36,
                                m - sd,
                                m,
                                m + sd,
                                color.stroke_width(2),
                                8,
                            )])
                            .map_err(|e| err(&e))?;
                    }
                }
                let step = 0.07 * (hi - lo);
                for (l, note) in column.notes.iter().enumerate() {
                    let at = (x - 0.45, y1 - 0.02 * (hi - lo) - step * l as f64);
                    chart
                        .draw_series([Text::new(note.clone(), at, ("sans-serif", 12).into_font())])
                        .map_err(|e| err(&e))?;
                }
            }
        }
        whole.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// One series of [`cycle_series`]: `(N, mean, sd)` per count (`N = 0`: the direct test),
/// and a count to mark on the x axis (the lab's `N*`).
pub struct CycleSeries<'a> {
    pub label: &'a str,
    pub points: &'a [(u32, f64, f64)],
    pub color: RGBColor,
    pub mark: Option<u32>,
}

/// One panel of [`cycle_series`].
pub struct CyclePanel<'a> {
    pub y_label: &'a str,
    pub series: Vec<CycleSeries<'a>>,
    /// A count (cracks): whole-number ticks, and the axis and the error bars stop at 0.
    pub count: bool,
}

/// Quantities against the number of cycles on a log axis, the direct test (`N = 0`) at
/// its left end: a marker at each count with its standard deviation as an error bar
/// (none where it is 0), lines between, each series' mark as a vertical line, and the
/// series' key below the panels, clear of the data. Returns the SVG text.
pub fn cycle_series(title: &str, panels: &[CyclePanel<'_>]) -> anyhow::Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow::anyhow!("{e}");
    let keys: Vec<(&str, RGBColor)> = panels
        .first()
        .map(|p| p.series.iter().map(|s| (s.label, s.color)).collect())
        .unwrap_or_default();
    let counts = || {
        panels.iter().flat_map(|p| {
            p.series
                .iter()
                .flat_map(|s| s.points.iter().map(|q| q.0).chain(s.mark))
        })
    };
    let n_max = f64::from(counts().max().unwrap_or(1).max(2));
    let n_min = f64::from(counts().filter(|&n| n > 0).min().unwrap_or(1));
    // The direct test sits half a decade left of the smallest count.
    let direct_at = n_min / 10f64.sqrt();
    let x = |n: u32| if n == 0 { direct_at } else { f64::from(n) };
    let mut x_ticks = vec![direct_at];
    x_ticks.extend(
        [
            1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0,
        ]
        .into_iter()
        .filter(|&t| t >= n_min && t <= n_max * 1.05),
    );
    let mut svg = String::new();
    {
        let chart_h = 300 * panels.len() as u32;
        let height = 40 + chart_h + 26 + 20 * keys.len().div_ceil(2) as u32;
        let whole = SVGBackend::with_string(&mut svg, (820, height)).into_drawing_area();
        whole.fill(&WHITE).map_err(|e| err(&e))?;
        let whole = whole
            .titled(title, ("sans-serif", 20))
            .map_err(|e| err(&e))?;
        let (charts, legend) = whole.split_vertically(chart_h);
        let areas = charts.split_evenly((panels.len(), 1));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let floor = |v: f64| if panel.count { v.max(0.0) } else { v };
            let (y0, y1) = range(panel.series.iter().flat_map(|s| {
                s.points
                    .iter()
                    .flat_map(|&(_, m, sd)| [floor(m - sd.max(0.0)), m + sd.max(0.0)])
            }));
            let y0 = floor(y0);
            let (y_ticks, y_decimals) = ticks(y0, y1, 8, panel.count);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(64)
                .build_cartesian_2d(
                    (direct_at / 1.4..n_max * 1.4)
                        .log_scale()
                        .with_key_points(x_ticks.clone()),
                    Ticked::new(y0, y1, y_ticks),
                )
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_label_formatter(&|v| {
                    if (*v - direct_at).abs() < 1e-9 * direct_at {
                        "direct".into()
                    } else {
                        format!("{v:.0}")
                    }
                })
                .y_label_formatter(&|v| format!("{v:.y_decimals$}"))
                .x_desc("cycles N (log; the direct test at the left)")
                .y_desc(panel.y_label)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(|e| err(&e))?;
            for s in &panel.series {
                let color = s.color;
                if let Some(n) = s.mark {
                    chart
                        .draw_series(LineSeries::new(
                            [(x(n), y0), (x(n), y1)],
                            color.mix(0.45).stroke_width(1),
                        ))
                        .map_err(|e| err(&e))?;
                }
                let pts: Vec<(f64, f64, f64)> = s
                    .points
                    .iter()
                    .filter(|p| p.1.is_finite())
                    .map(|&(n, m, sd)| (x(n), m, if sd.is_finite() { sd } else { 0.0 }))
                    .collect();
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().map(|&(x, m, _)| (x, m)),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(pts.iter().filter(|p| p.2 > 0.0).map(|&(x, m, sd)| {
                        ErrorBar::new_vertical(
                            x,
                            floor(m - sd),
                            m,
                            m + sd,
                            color.stroke_width(1),
                            8,
                        )
                    }))
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(
                        pts.iter()
                            .map(|&(x, m, _)| Circle::new((x, m), 4, color.filled())),
                    )
                    .map_err(|e| err(&e))?;
            }
        }
        for (j, (label, color)) in keys.iter().enumerate() {
            let (kx, ky) = (86 + 360 * (j % 2) as i32, 8 + 20 * (j / 2) as i32);
            legend
                .draw(&Circle::new((kx, ky + 7), 4, color.filled()))
                .map_err(|e| err(&e))?;
            legend
                .draw(&Text::new(*label, (kx + 10, ky), ("sans-serif", 13)))
                .map_err(|e| err(&e))?;
        }
        whole.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mark(x: f64, shear: bool) -> CrackMark {
        CrackMark {
            at_mm: (x, 60.0),
            along: (0.0, 1.0),
            shear,
        }
    }

    #[test]
    fn a_crack_map_draws_one_stroke_per_crack_in_its_kind_colour() {
        let profile = [(0.0, 55.0), (20.0, 65.0), (40.0, 55.0)];
        let cracks = [mark(10.0, false), mark(12.0, false), mark(30.0, true)];
        let svg = crack_map("t", (40.0, 120.0), &profile, &cracks).expect("map");
        // Each kind: its strokes plus one legend sample.
        let strokes = |colour: &str| svg.matches(&format!("stroke=\"{colour}\"")).count();
        assert_eq!(strokes("#149628"), 2 + 1, "{svg}");
        assert_eq!(strokes("#D21E1E"), 1 + 1, "{svg}");
        assert!(svg.contains("tensile (2)") && svg.contains("shear (1)"));
    }

    #[test]
    fn a_rose_draws_each_bin_twice_shear_stacked_on_tensile() {
        let counts = [[3, 0], [0, 0], [2, 1]];
        let svg = rose("t", &counts).expect("rose");
        // Bins 0 and 2 tensile, bin 2 shear: three sectors, each at its angle and the
        // opposite one.
        assert_eq!(svg.matches("<polygon").count(), 3 * 2, "{svg}");
        assert!(svg.contains("tensile (green) 5, shear (red) 1"));
        assert!(rose("t", &[]).is_err());
    }

    #[test]
    fn a_cycle_series_draws_a_marker_per_count_and_an_error_bar_where_there_is_scatter() {
        let a = [(0, 1.0, 0.1), (20, 1.2, 0.0), (500, 0.9, 0.2)];
        let b = [(0, 3.0, 0.0), (50, 3.1, 0.3)];
        let panel = CyclePanel {
            y_label: "peak (MPa)",
            series: vec![
                CycleSeries {
                    label: "case A, lab N* = 20",
                    points: &a,
                    color: RGBColor(200, 40, 40),
                    mark: Some(20),
                },
                CycleSeries {
                    label: "case B",
                    points: &b,
                    color: RGBColor(30, 90, 200),
                    mark: None,
                },
            ],
            count: false,
        };
        let svg = cycle_series("t", &[panel]).expect("plot");
        // Five markers and two legend dots (filled), three error bars (each with an open
        // circle at its mean); the ticks say "direct" and whole counts.
        let circles: Vec<&str> = svg.split("<circle").skip(1).collect();
        let open = circles
            .iter()
            .filter(|c| {
                c.split('>')
                    .next()
                    .is_some_and(|tag| tag.contains("fill=\"none\""))
            })
            .count();
        assert_eq!(circles.len() - open, 5 + 2, "{svg}");
        assert_eq!(open, 3, "{svg}");
        let label = |t: &str| svg.contains(&format!(">\n{t}\n</text>"));
        assert!(label("direct") && label("20") && label("500"), "{svg}");
        assert!(!label("500.0") && !label("20.0"), "decimals on the axis");
        assert!(svg.contains("case A, lab N* = 20"));
    }

    #[test]
    fn whole_ticks_never_fall_between_two_counts() {
        for (lo, hi) in [(0.0, 1.2), (0.0, 3.7), (0.0, 47.0), (2.0, 9.0)] {
            let (t, decimals) = ticks(lo, hi, 8, true);
            assert_eq!(decimals, 0);
            assert!(!t.is_empty() && t.len() <= 9, "{t:?}");
            assert!(
                t.iter().all(|v| v.fract() == 0.0 && *v >= lo && *v <= hi),
                "{t:?}"
            );
        }
        // A quantity's axis keeps its 1-2-5 steps below 1.
        let (t, decimals) = ticks(0.0, 1.2, 8, false);
        assert_eq!((t[1], decimals), (0.2, 1), "{t:?}");
    }

    #[test]
    fn a_count_panel_prints_whole_numbers_only() {
        let cracks = [(0, 0.0, 0.0), (20, 0.33, 0.5), (500, 1.33, 0.6)];
        let panel = CyclePanel {
            y_label: "cracks",
            series: vec![CycleSeries {
                label: "case",
                points: &cracks,
                color: RGBColor(200, 40, 40),
                mark: None,
            }],
            count: true,
        };
        let svg = cycle_series("t", &[panel]).expect("plot");
        let labels: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| t.split('>').nth(1))
            .map(|t| t.trim_start_matches('\n').split('\n').next().unwrap_or(""))
            .collect();
        assert!(labels.contains(&"0") && labels.contains(&"1"), "{labels:?}");
        assert!(
            !labels
                .iter()
                .any(|l| l.contains('.') && l.parse::<f64>().is_ok()),
            "a fractional count on the axis: {labels:?}"
        );
    }

    #[test]
    fn a_case_plot_draws_every_specimen_each_mean_and_its_notes_in_its_own_panel() {
        let lab = [1.18, 0.97, 1.05];
        let dem = [0.9, 1.1];
        let lab_b = [4.0];
        let panels = [
            CasePanel {
                title: "15 deg / 1 MPa".into(),
                columns: vec![
                    CaseColumn {
                        label: "lab",
                        values: &lab,
                        mean: None,
                        notes: vec!["mean 1.07".into(), "climbing".into()],
                        color: RGBColor(30, 90, 200),
                    },
                    CaseColumn {
                        label: "DEM",
                        values: &dem,
                        mean: None,
                        notes: vec!["gnawing".into()],
                        color: RGBColor(200, 40, 40),
                    },
                ],
                band: Some((0.95, 1.2)),
            },
            CasePanel {
                title: "30 deg / 2 MPa".into(),
                columns: vec![CaseColumn {
                    label: "lab",
                    values: &lab_b,
                    mean: None,
                    notes: vec![],
                    color: RGBColor(30, 90, 200),
                }],
                band: None,
            },
        ];
        let svg = cases("t", "peak (MPa)", &panels).expect("plot");
        // Each specimen a faint open circle; each column of more than one specimen an error
        // bar (with its circle at the mean).
        assert_eq!(svg.matches("opacity=\"0.7\"").count(), 3 + 2 + 1, "{svg}");
        assert_eq!(svg.matches("<circle").count(), 6 + 2, "{svg}");
        assert_eq!(svg.matches("opacity=\"0.15\"").count(), 1, "one band");
        for text in [
            "15 deg / 1 MPa",
            "30 deg / 2 MPa",
            "mean 1.07",
            "climbing",
            "gnawing",
        ] {
            assert!(svg.contains(text), "{text}");
        }
        assert!(cases("t", "y", &[]).is_err());
    }

    #[test]
    fn a_crack_map_of_no_specimen_is_an_error() {
        assert!(crack_map("t", (0.0, 120.0), &[], &[]).is_err());
        assert!(crack_map("t", (160.0, f64::NAN), &[], &[]).is_err());
    }
}
