//! Bar charts in the manner of the paper's Figures 10, 14, 16–19: one panel per load case,
//! bars per fault (and magnitude), one bar colour per metric, a whisker of ± one standard
//! deviation over seeds. SVG, written only for metrics the campaign has.

use std::path::Path;

use plotters::prelude::*;

use super::error::CampaignError;
use super::summary::{by_load_case, Group};
use crate::tools::plot::{draw_keys, Key};

/// One colour per metric of a figure (at most three): the plots' first three.
const COLOURS: &[RGBColor] = crate::tools::plot::COLOURS.split_at(3).0;

/// (file, title, y label, [(column, legend)], include the fault-free bar).
type FigureSpec = (
    &'static str,
    &'static str,
    &'static str,
    &'static [(&'static str, &'static str)],
    bool,
);

const FIGURES: &[FigureSpec] = &[
    (
        "fig10-e_iebp.svg",
        "e_IEBP of the faulty blade (eq 22), cf. Figure 10",
        "e_IEBP (rad^2 s)",
        &[("e_iebp", "e_IEBP")],
        true,
    ),
    (
        "fig14-nrms-rotor.svg",
        "NRMS of rotor speed, thrust and power (eq 23), cf. Figure 14",
        "NRMS (-)",
        &[
            ("nrms_RotSpeed", "rotor speed"),
            ("nrms_RotThrust", "thrust"),
            ("nrms_GenPwr", "power"),
        ],
        false,
    ),
    (
        "fig16-blade-root.svg",
        "Blade-root imbalance (eq 24), cf. Figure 16",
        "eq 24 (-)",
        &[
            ("bri_RootMzc", "torsion"),
            ("bri_RootMyc", "flap-wise"),
            ("bri_RootMxc", "edgewise"),
        ],
        false,
    ),
    (
        "fig17-nrms-platform.svg",
        "NRMS of platform roll, pitch, yaw (eq 23), cf. Figure 17",
        "NRMS (-)",
        &[
            ("nrms_PtfmRoll", "roll"),
            ("nrms_PtfmPitch", "pitch"),
            ("nrms_PtfmYaw", "yaw"),
        ],
        false,
    ),
    (
        "fig18-nrms-tower.svg",
        "NRMS of tower-base moments (eq 23), cf. Figure 18",
        "NRMS (-)",
        &[
            ("nrms_TwrBsMzt", "torsion"),
            ("nrms_TwrBsMyt", "fore-aft"),
            ("nrms_TwrBsMxt", "side-side"),
        ],
        false,
    ),
    (
        "fig19a-nem-platform.svg",
        "Normalised expected maxima of platform motions, cf. Figure 19A",
        "NEM (-)",
        &[
            ("nem_PtfmRoll", "roll"),
            ("nem_PtfmPitch", "pitch"),
            ("nem_PtfmYaw", "yaw"),
        ],
        false,
    ),
    (
        "fig19b-nem-tower.svg",
        "Normalised expected maxima of tower-base moments, cf. Figure 19B",
        "NEM (-)",
        &[
            ("nem_TwrBsMzt", "torsion"),
            ("nem_TwrBsMyt", "fore-aft"),
            ("nem_TwrBsMxt", "side-side"),
        ],
        false,
    ),
    (
        "fig-nem-rotor.svg",
        "Normalised expected maxima of rotor speed, thrust and power",
        "NEM (-)",
        &[
            ("nem_RotSpeed", "rotor speed"),
            ("nem_RotThrust", "thrust"),
            ("nem_GenPwr", "power"),
        ],
        false,
    ),
];

/// Write every figure whose metrics exist; returns the files written.
pub fn write_all(groups: &[Group], out: &Path) -> Result<Vec<String>, CampaignError> {
    let mut written = Vec::new();
    for (file, title, ylabel, metrics, with_free) in FIGURES {
        let present: Vec<(&str, &str)> = metrics
            .iter()
            .copied()
            .filter(|(c, _)| groups.iter().any(|g| g.get(c).0.is_some()))
            .collect();
        if present.is_empty() {
            continue;
        }
        let path = out.join(file);
        bars(&path, title, ylabel, &present, groups, *with_free)?;
        written.push(file.to_string());
    }
    Ok(written)
}

fn bars(
    path: &Path,
    title: &str,
    ylabel: &str,
    metrics: &[(&str, &str)],
    groups: &[Group],
    with_free: bool,
) -> Result<(), CampaignError> {
    let err = |e: &dyn std::fmt::Display| CampaignError::Figure {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let lcs = by_load_case(groups);
    let n = lcs.len().max(1);
    let legend_w = crate::tools::plot::LEGEND_W;
    let root = SVGBackend::new(path, (1000 + legend_w, 280 * n as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, ("sans-serif", 18))
        .map_err(|e| err(&e))?;
    let areas = root.split_evenly((n, 1));
    for (area, (lc, (wind, gs))) in areas.iter().zip(&lcs) {
        let (area, key_area) = area.split_horizontally(1000);
        let gs: Vec<&&Group> = gs
            .iter()
            .filter(|g| with_free || g.fault != "none")
            .collect();
        if gs.is_empty() {
            continue;
        }
        let mut hi: f64 = 0.0;
        let mut lo: f64 = 0.0;
        for g in &gs {
            for (c, _) in metrics {
                let (m, s) = g.get(c);
                if let Some(m) = m {
                    hi = hi.max(m + s.unwrap_or(0.0));
                    lo = lo.min(m - s.unwrap_or(0.0));
                }
            }
        }
        // Values spanning two decades or more (e_IEBP: VSL+ beside fault-free) are drawn on a
        // log axis, from a decade below the smallest non-zero bar, so that the small bars stay
        // visible (a zero has no height there).
        let positive: Vec<f64> = gs
            .iter()
            .flat_map(|g| metrics.iter().filter_map(|(c, _)| g.get(c).0))
            .collect();
        let min_pos = positive
            .iter()
            .copied()
            .filter(|&m| m > 0.0)
            .fold(f64::INFINITY, f64::min);
        let log_floor =
            (positive.iter().all(|&m| m >= 0.0) && min_pos.is_finite() && hi / min_pos >= 100.0)
                .then(|| 10f64.powf(min_pos.log10().floor() - 1.0));
        let ty = move |v: f64| match log_floor {
            Some(f) => v.max(f).log10(),
            None => v,
        };
        if let Some(f) = log_floor {
            (lo, hi) = (f.log10(), hi.log10());
        }
        if hi - lo < 1e-12 {
            hi = lo + 1.0;
        }
        let pad = 0.08 * (hi - lo);
        let names: Vec<String> = gs.iter().map(|g| g.fault.clone()).collect();
        let ng = gs.len() as f64;
        let mut chart = ChartBuilder::on(&area)
            .caption(
                format!("LC{lc}: {} m/s", super::matrix::fmt_num(*wind)),
                ("sans-serif", 14),
            )
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(
                0.0..ng,
                (lo - if lo < 0.0 && log_floor.is_none() {
                    pad
                } else {
                    0.0
                })..(hi + pad),
            )
            .map_err(|e| err(&e))?;
        let names2 = names.clone();
        let y_desc = if log_floor.is_some() {
            format!("{ylabel}, log scale")
        } else {
            ylabel.to_string()
        };
        // On the log axis only whole decades are labelled (1e-3, 1e-2, ...).
        let decade = |y: &f64| {
            if (y - y.round()).abs() < 1e-6 {
                format!("{:.0e}", 10f64.powf(y.round()))
            } else {
                String::new()
            }
        };
        let mut mesh = chart.configure_mesh();
        if log_floor.is_some() {
            mesh.y_label_formatter(&decade);
        }
        mesh.disable_x_mesh()
            .x_labels(gs.len() * 2 + 1)
            .x_label_formatter(&move |x: &f64| {
                let i = x.floor() as usize;
                if (x - x.floor() - 0.5).abs() < 0.26 && i < names2.len() {
                    names2[i].clone()
                } else {
                    String::new()
                }
            })
            .y_desc(y_desc)
            .draw()
            .map_err(|e| err(&e))?;
        let w = 0.8 / metrics.len() as f64;
        let mut keys = Vec::new();
        for (k, (col, legend)) in metrics.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let mut rects = Vec::new();
            let mut whiskers = Vec::new();
            for (i, g) in gs.iter().enumerate() {
                let (m, s) = g.get(col);
                let Some(m) = m else { continue };
                let x0 = i as f64 + 0.1 + k as f64 * w;
                rects.push(Rectangle::new(
                    [(x0, ty(0.0)), (x0 + w * 0.9, ty(m))],
                    colour.filled(),
                ));
                if let Some(s) = s {
                    let xc = x0 + w * 0.45;
                    whiskers.push(PathElement::new(
                        vec![(xc, ty(m - s)), (xc, ty(m + s))],
                        BLACK.stroke_width(1),
                    ));
                }
            }
            chart.draw_series(rects).map_err(|e| err(&e))?;
            chart.draw_series(whiskers).map_err(|e| err(&e))?;
            keys.push((legend.to_string(), Key::Box(colour)));
        }
        draw_keys(&key_area, &keys).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
