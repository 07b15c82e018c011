//! SVG plots for the harness: a column of panels sharing the time axis, each with one or more
//! named series. SVG needs no fonts or system libraries, so plots work on any machine.
//!
//! Owns only drawing; the data come in as slices in plot units (degrees, bar, mm), converted
//! by the caller.

use plotters::prelude::*;

/// One curve.
pub struct Series<'a> {
    pub name: &'a str,
    pub x: &'a [f64],
    pub y: &'a [f64],
}

/// One curve per blade, named "blade 1" … "blade 3".
pub fn per_blade<'a>(x: &'a [f64], ys: &'a [Vec<f64>]) -> Vec<Series<'a>> {
    const NAMES: [&str; 3] = ["blade 1", "blade 2", "blade 3"];
    ys.iter()
        .zip(NAMES)
        .map(|(y, name)| Series { name, x, y })
        .collect()
}

/// Actual pitch per blade ("blade 1" … "blade 3") followed by its command ("command 1" …).
pub fn pitch_and_commands<'a>(
    x: &'a [f64],
    actual: &'a [Vec<f64>],
    command: &'a [Vec<f64>],
) -> Vec<Series<'a>> {
    const NAMES: [&str; 3] = ["command 1", "command 2", "command 3"];
    let mut v = per_blade(x, actual);
    v.extend(
        command
            .iter()
            .zip(NAMES)
            .map(|(y, name)| Series { name, x, y }),
    );
    v
}

/// One panel: y-axis label and its curves.
pub struct Panel<'a> {
    pub y_label: &'a str,
    pub series: Vec<Series<'a>>,
}

/// The series colours, in order (also the campaign's bar charts, `campaign::figures`).
pub(crate) const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

fn range(it: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in it.filter(|v| v.is_finite()) {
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

/// A plot could not be drawn or written: the file and the drawing library's message.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotError {
    pub path: std::path::PathBuf,
    pub message: String,
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot '{}': {}", self.path.display(), self.message)
    }
}

impl std::error::Error for PlotError {}

/// Width of the column right of the data that holds each panel's legend (px).
pub(crate) const LEGEND_W: u32 = 200;

/// Draw `panels` stacked vertically into an SVG file.
pub fn panels(
    path: &std::path::Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
) -> Result<(), PlotError> {
    panels_marked(path, title, x_label, panels, &[])
}

/// [`panels`] with a dashed vertical line on every panel at each time of `onsets_s` (the
/// fault onsets), named "fault onset" in the legend. The legends sit in a column right of the
/// data, so they cover no curve.
pub fn panels_marked(
    path: &std::path::Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
    onsets_s: &[f64],
) -> Result<(), PlotError> {
    let h = 260 * panels.len() as u32 + 40;
    let root = SVGBackend::new(path, (900 + LEGEND_W, h)).into_drawing_area();
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, p) in areas.iter().zip(panels) {
        let (area, key_area) = area.split_horizontally(900);
        let (x0, x1) = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
        let (y0, y1) = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
        let mut chart = ChartBuilder::on(&area)
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(p.y_label)
            .draw()
            .map_err(|e| err(&e))?;
        let mut keys: Vec<(String, Key)> = Vec::new();
        for (i, s) in p.series.iter().enumerate() {
            let c = COLOURS[i % COLOURS.len()];
            // Thin long series so the SVG stays small: at most ~2000 points per curve.
            let stride = (s.x.len() / 2000).max(1);
            let pts = s.x.iter().zip(s.y).step_by(stride).map(|(&x, &y)| (x, y));
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| err(&e))?;
            keys.push((s.name.to_string(), Key::Line(c)));
        }
        let shown: Vec<f64> = onsets_s
            .iter()
            .copied()
            .filter(|t| t.is_finite() && *t >= x0 && *t <= x1)
            .collect();
        for &t in &shown {
            // Dashes of a tenth of the y range, drawn as short segments.
            let n = 20;
            let dy = (y1 - y0) / f64::from(n);
            let dashes = (0..n).step_by(2).map(|k| {
                let ya = y0 + dy * f64::from(k);
                PathElement::new(vec![(t, ya), (t, ya + dy)], BLACK.stroke_width(1))
            });
            chart.draw_series(dashes).map_err(|e| err(&e))?;
        }
        if !shown.is_empty() {
            keys.push(("fault onset".to_string(), Key::Dashed));
        }
        draw_keys(&key_area, &keys).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// What a legend entry shows beside its name.
#[derive(Clone, Copy)]
pub(crate) enum Key {
    /// A line in the series' colour.
    Line(RGBColor),
    /// A filled box (bar charts).
    Box(RGBColor),
    /// A dashed black line (the fault onset).
    Dashed,
}

/// A legend in its own drawing area (right of the data): one row per entry, from the top.
pub(crate) fn draw_keys<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    keys: &[(String, Key)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x, mut y) = (6i32, 18i32);
    for (name, key) in keys {
        match *key {
            Key::Line(c) => area.draw(&PathElement::new(
                vec![(x, y), (x + 22, y)],
                c.stroke_width(2),
            ))?,
            Key::Box(c) => area.draw(&Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.filled()))?,
            Key::Dashed => {
                for k in 0..3 {
                    area.draw(&PathElement::new(
                        vec![(x + 8 * k, y), (x + 8 * k + 5, y)],
                        BLACK.stroke_width(1),
                    ))?;
                }
            }
        }
        area.draw(&Text::new(
            name.as_str(),
            (x + 30, y - 7),
            ("sans-serif", 14).into_font(),
        ))?;
        y += 20;
    }
    Ok(())
}

/// The legend of a chart's labelled series drawn inside the chart, on a translucent white
/// ground in a black frame (the calibration figure, whose points leave room for it).
pub(crate) fn legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
) -> Result<(), plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::style::Color;
    chart
        .configure_series_labels()
        .background_style(plotters::style::WHITE.mix(0.8))
        .border_style(plotters::style::BLACK)
        .draw()
}
