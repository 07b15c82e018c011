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

/// Draw `panels` stacked vertically into an SVG file.
pub fn panels(
    path: &std::path::Path,
    title: &str,
    x_label: &str,
    panels: &[Panel],
) -> Result<(), PlotError> {
    let h = 260 * panels.len() as u32 + 40;
    let root = SVGBackend::new(path, (900, h)).into_drawing_area();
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
        let (x0, x1) = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
        let (y0, y1) = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
        let mut chart = ChartBuilder::on(area)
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
        for (i, s) in p.series.iter().enumerate() {
            let c = COLOURS[i % COLOURS.len()];
            // Thin long series so the SVG stays small: at most ~2000 points per curve.
            let stride = (s.x.len() / 2000).max(1);
            let pts = s.x.iter().zip(s.y).step_by(stride).map(|(&x, &y)| (x, y));
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(s.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        legend(&mut chart).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The legend of a chart's labelled series, on a translucent white ground in a black frame
/// (the time-series panels and the campaign's bar charts).
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
}
