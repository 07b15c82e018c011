//! The three OC3-Hywind mooring lines as quasi-static elastic catenaries with seabed contact:
//! for each line the fairlead's horizontal and vertical tension (H, V) that put its end at the
//! fairlead, found by Newton's method from the previous solution.
//!
//! Owns the lines and their last solution; returns forces at the fairleads; knows nothing of
//! the platform's dynamics (the caller turns the forces into moments).
//!
//! The classic elastic catenary (e.g. Irvine, *Cable Structures*, 1981; the equations MAP++
//! solves, Jonkman 2007, NREL/TP-500-41958 §4.2), for unstretched length L, weight in water per
//! length w, axial stiffness EA and fairlead offsets x_F (horizontal) and z_F (up) from the
//! anchor, with L_B = L − V/w of line lying on a frictionless seabed when positive:
//!   x_F = L_B + (H/w) asinh(V/H) + H L / EA,
//!   z_F = (H/w) (√(1 + (V/H)²) − 1) + V² / (2 EA w);
//! and, fully suspended (V > w L, V_A = V − w L):
//!   x_F = (H/w) (asinh(V/H) − asinh(V_A/H)) + H L / EA,
//!   z_F = (H/w) (√(1 + (V/H)²) − √(1 + (V_A/H)²)) + (V L − w L²/2) / EA.
//! Seabed friction is neglected (the deck's MAP++ coefficient 0.001).
//!
//! Data (Jonkman 2010, NREL/TP-500-47535, Table 3-2, as the deck's MAP++ file has it): depth
//! 320 m, anchors at radius 853.87 m, fairleads at radius 5.2 m and 70 m below SWL, unstretched
//! length 902.2 m, diameter 0.09 m, 77.7066 kg/m in air, EA 384.243e6 N; line 1 downwind
//! (0°), lines 2 and 3 at 120° and 240° (MAP++ numbers the copies of `repeat 240 120` so: its
//! summary of the deck lists line 2's anchor at (−426.9, 739.5) m).

use super::hydro::{RHO_WATER_KGPM3, WATER_DEPTH_M};
use super::platform::G_MPS2;

pub const ANCHOR_RADIUS_M: f64 = 853.87;
pub const FAIRLEAD_RADIUS_M: f64 = 5.2;
pub const FAIRLEAD_Z_M: f64 = -70.0;
pub const LINE_LENGTH_M: f64 = 902.2;
pub const LINE_DIAMETER_M: f64 = 0.09;
pub const LINE_MASS_KGPM: f64 = 77.7066;
pub const LINE_EA_N: f64 = 384.243e6;
/// Line headings (deg), lines 1, 2, 3.
pub const LINE_HEADING_DEG: [f64; 3] = [0.0, 120.0, 240.0];

/// Weight in water per length (N/m): 698.09 for the OC3 line.
pub fn wet_weight_npm() -> f64 {
    let a = std::f64::consts::PI * LINE_DIAMETER_M.powi(2) / 4.0;
    (LINE_MASS_KGPM - RHO_WATER_KGPM3 * a) * G_MPS2
}

/// Line properties.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub length_m: f64,
    pub w_npm: f64,
    pub ea_n: f64,
}

/// Why a catenary has no solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CatenaryError {
    /// The fairlead is farther than the stretched line reaches, or Newton did not converge.
    NoSolution { x_m: f64, z_m: f64 },
}

impl Line {
    pub fn oc3() -> Line {
        Line {
            length_m: LINE_LENGTH_M,
            w_npm: wet_weight_npm(),
            ea_n: LINE_EA_N,
        }
    }

    /// The fairlead offsets (x, z) for tensions (H, V) and their Jacobian ∂(x, z)/∂(H, V).
    pub fn offsets(&self, h: f64, v: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        let (l, w, ea) = (self.length_m, self.w_npm, self.ea_n);
        let r = v / h;
        let sr = (1.0 + r * r).sqrt();
        let lb = l - v / w;
        if lb > 0.0 {
            let x = lb + h / w * r.asinh() + h * l / ea;
            let z = h / w * (sr - 1.0) + v * v / (2.0 * ea * w);
            let dxdh = (r.asinh() - r / sr) / w + l / ea;
            let dxdv = (-1.0 + 1.0 / sr) / w;
            let dzdh = (1.0 / sr - 1.0) / w;
            let dzdv = r / sr / w + v / (ea * w);
            ([x, z], [[dxdh, dxdv], [dzdh, dzdv]])
        } else {
            let ra = (v - w * l) / h;
            let sa = (1.0 + ra * ra).sqrt();
            let x = h / w * (r.asinh() - ra.asinh()) + h * l / ea;
            let z = h / w * (sr - sa) + (v * l - 0.5 * w * l * l) / ea;
            let dxdh = (r.asinh() - ra.asinh() - r / sr + ra / sa) / w + l / ea;
            let dxdv = (1.0 / sr - 1.0 / sa) / w;
            let dzdh = dxdv;
            let dzdv = (r / sr - ra / sa) / w + l / ea;
            ([x, z], [[dxdh, dxdv], [dzdh, dzdv]])
        }
    }

    /// (H, V) at the fairlead for offsets (x_m, z_m) from the anchor, from `guess`.
    pub fn solve(
        &self,
        x_m: f64,
        z_m: f64,
        guess: (f64, f64),
    ) -> Result<(f64, f64), CatenaryError> {
        let (mut h, mut v) = guess;
        if !(h > 0.0 && v.is_finite()) {
            h = 1.0e5;
            v = self.w_npm * z_m.max(1.0);
        }
        for _ in 0..60 {
            let ([x, z], j) = self.offsets(h, v);
            let (fx, fz) = (x - x_m, z - z_m);
            if fx.abs() < 1e-7 && fz.abs() < 1e-7 {
                return Ok((h, v));
            }
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if !(det.is_finite() && det != 0.0) {
                break;
            }
            let mut dh = (j[1][1] * fx - j[0][1] * fz) / det;
            let mut dv = (-j[1][0] * fx + j[0][0] * fz) / det;
            // Keep H positive: at most halve it in one step.
            if dh > 0.5 * h {
                let s = 0.5 * h / dh;
                dh *= s;
                dv *= s;
            }
            h -= dh;
            v -= dv;
        }
        Err(CatenaryError::NoSolution { x_m, z_m })
    }
}

/// The three lines and their last solutions.
#[derive(Clone, Debug, PartialEq)]
pub struct Mooring {
    pub line: Line,
    /// Anchors and fairleads (body axes, undisplaced) (m).
    pub anchors_m: [[f64; 3]; 3],
    pub fairleads_m: [[f64; 3]; 3],
    /// Last (H, V) of each line (N).
    pub last: [(f64, f64); 3],
}

/// Loads of the lines at one configuration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LineLoads {
    /// Force of each line on the platform at its fairlead (N).
    pub force_n: [[f64; 3]; 3],
    /// Fairlead tension √(H² + V²) (N).
    pub tension_n: [f64; 3],
}

impl Mooring {
    pub fn oc3() -> Mooring {
        let at = |r: f64, z: f64, deg: f64| {
            let a = deg.to_radians();
            [r * a.cos(), r * a.sin(), z]
        };
        let anchors_m = LINE_HEADING_DEG.map(|d| at(ANCHOR_RADIUS_M, -WATER_DEPTH_M, d));
        let fairleads_m = LINE_HEADING_DEG.map(|d| at(FAIRLEAD_RADIUS_M, FAIRLEAD_Z_M, d));
        let mut m = Mooring {
            line: Line::oc3(),
            anchors_m,
            fairleads_m,
            last: [(7.0e5, 5.0e5); 3],
        };
        let _ = m.loads(&[[0.0; 3]; 3]);
        m
    }

    /// Line loads for fairleads displaced by `d_m` (global, m). A line with no solution keeps
    /// its previous tensions (reported by `Err` with the line).
    pub fn loads(&mut self, d_m: &[[f64; 3]; 3]) -> Result<LineLoads, (usize, CatenaryError)> {
        let mut out = LineLoads::default();
        let mut err = None;
        for (i, d) in d_m.iter().enumerate() {
            let f = self.fairleads_m[i];
            let p = [f[0] + d[0], f[1] + d[1], f[2] + d[2]];
            let a = self.anchors_m[i];
            let (dx, dy) = (a[0] - p[0], a[1] - p[1]);
            let xh = (dx * dx + dy * dy).sqrt();
            let z = p[2] - a[2];
            match self.line.solve(xh, z, self.last[i]) {
                Ok(s) => self.last[i] = s,
                Err(e) => err = err.or(Some((i, e))),
            }
            let (h, v) = self.last[i];
            out.force_n[i] = [h * dx / xh, h * dy / xh, -v];
            out.tension_n[i] = (h * h + v * v).sqrt();
        }
        match err {
            None => Ok(out),
            Some(e) => Err(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_fairlead_tension_is_the_oc3_value() {
        // MAP++ summary of the OC3 deck: fairlead tension ≈ 911 kN (H 737 kN, V 536 kN) and
        // ≈ 135 m of line on the seabed; wet weight 698.09 N/m (Jonkman 2010 Table 3-2).
        assert!(
            (wet_weight_npm() - 698.09).abs() < 0.05,
            "{}",
            wet_weight_npm()
        );
        let mut m = Mooring::oc3();
        let l = m.loads(&[[0.0; 3]; 3]).unwrap();
        let (h, v) = m.last[0];
        println!("H {h:.0} N, V {v:.0} N, T {:.0} N", l.tension_n[0]);
        assert!((l.tension_n[0] - 911e3).abs() < 0.01 * 911e3);
        assert!((h - 737e3).abs() < 0.01 * 737e3);
        assert!((v - 536e3).abs() < 0.01 * 536e3);
        let on_seabed = LINE_LENGTH_M - v / wet_weight_npm();
        assert!((on_seabed - 135.0).abs() < 3.0, "{on_seabed}");
        // The three lines agree at rest; the net horizontal force vanishes.
        for i in 0..3 {
            assert!((l.tension_n[i] - l.tension_n[0]).abs() < 1e-3 * l.tension_n[0]);
        }
        let fx: f64 = l.force_n.iter().map(|f| f[0]).sum();
        assert!(fx.abs() < 1.0, "{fx}");
    }

    #[test]
    fn newton_solution_satisfies_both_catenary_equations() {
        let line = Line::oc3();
        for (x, z) in [
            (848.67, 250.0),
            (860.0, 250.0),
            (830.0, 255.0),
            (880.0, 245.0),
        ] {
            let (h, v) = line.solve(x, z, (7e5, 5e5)).unwrap();
            let ([xx, zz], _) = line.offsets(h, v);
            assert!((xx - x).abs() < 1e-6 && (zz - z).abs() < 1e-6);
        }
    }

    #[test]
    fn surge_stiffness_is_the_oc3_value() {
        // Jonkman 2010 Table 3-2 (linearised mooring restoring): C11 = 41 180 N/m.
        let mut m = Mooring::oc3();
        let fx = |m: &mut Mooring, s: f64| -> f64 {
            let l = m.loads(&[[s, 0.0, 0.0]; 3]).unwrap();
            l.force_n.iter().map(|f| f[0]).sum()
        };
        let k = -(fx(&mut m, 0.5) - fx(&mut m, -0.5));
        assert!((k - 41_180.0).abs() < 0.03 * 41_180.0, "{k}");
    }
}
