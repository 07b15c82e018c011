//! The OC3-Hywind tower as two assumed modes: its first fore-aft and first side-side bending
//! modes, ElastoDyn's polynomial shapes, with the generalised stiffness integrated from the
//! distributed bending stiffness and the tower's mass lumped into stations.
//!
//! Owns the tower's data and the integrals of its shapes; knows nothing of the platform, the
//! rotor or the loads (the assembly is in `platform`).
//!
//! Data: the OC3-Hywind tower (Jonkman 2010, NREL/TP-500-47535, §2 "Tower properties": base
//! 10 m above SWL, top 87.6 m, linear taper of diameter and wall thickness, effective steel
//! density 8 500 kg/m³, 1 % structural damping), as the OC3 ElastoDyn tower input file
//! tabulates it (11 stations of mass density and bending stiffness) with the mode-shape
//! polynomials φ(x) = Σ_{k=2..6} c_k x^k, x = h/L, fitted by NREL to the tower's modes
//! (Jonkman 2010; OpenFAST's regression deck, Apache-2.0).

/// Tower base and top heights above SWL (m) (Jonkman 2010, §2).
pub const TOWER_BASE_Z_M: f64 = 10.0;
pub const TOWER_TOP_Z_M: f64 = 87.6;
/// Structural damping ratio of each tower mode (–), 1 % (ElastoDyn `TwrFADmp`, `TwrSSDmp`).
pub const TOWER_DAMPING_RATIO: f64 = 0.01;

/// Mass per length (kg/m) at the 11 stations, height fractions 0, 0.1, …, 1.
const MASS_DEN_KGPM: [f64; 11] = [
    4667.0, 4345.28, 4034.76, 3735.44, 3447.32, 3170.40, 2904.69, 2650.18, 2406.88, 2174.77,
    1953.87,
];
/// Bending stiffness EI (N·m²), the same fore-aft and side-side (a round tube).
const EI_NM2: [f64; 11] = [
    6.03903e11, 5.17644e11, 4.40925e11, 3.73022e11, 3.13236e11, 2.60897e11, 2.15365e11, 1.76028e11,
    1.42301e11, 1.13630e11, 8.9488e10,
];
/// First fore-aft and side-side mode shapes: coefficients of x², …, x⁶.
const FA1_SHAPE: [f64; 5] = [0.8689, 0.2205, -0.0908, 0.1167, -0.1154];
const SS1_SHAPE: [f64; 5] = [0.834, 0.2216, -0.0571, 0.0934, -0.0918];

fn table(x: f64, v: &[f64; 11]) -> f64 {
    let x = x.clamp(0.0, 1.0) * 10.0;
    let i = (x.floor() as usize).min(9);
    let f = x - i as f64;
    v[i] * (1.0 - f) + v[i + 1] * f
}

/// A polynomial mode shape of the tower, normalised to 1 at the top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeShape {
    c: [f64; 5],
    length_m: f64,
}

impl ModeShape {
    fn new(c: [f64; 5], length_m: f64) -> Self {
        let s: f64 = c.iter().sum();
        ModeShape {
            c: c.map(|v| v / s),
            length_m,
        }
    }
    /// φ(h), h the height above the tower base (m).
    pub fn phi(&self, h_m: f64) -> f64 {
        let x = h_m / self.length_m;
        (0..5).map(|k| self.c[k] * x.powi(k as i32 + 2)).sum()
    }
    /// dφ/dh (1/m).
    pub fn slope_per_m(&self, h_m: f64) -> f64 {
        let x = h_m / self.length_m;
        (0..5)
            .map(|k| self.c[k] * (k as f64 + 2.0) * x.powi(k as i32 + 1))
            .sum::<f64>()
            / self.length_m
    }
    /// d²φ/dh² (1/m²).
    pub fn curvature_per_m2(&self, h_m: f64) -> f64 {
        let x = h_m / self.length_m;
        (0..5)
            .map(|k| self.c[k] * (k as f64 + 2.0) * (k as f64 + 1.0) * x.powi(k as i32))
            .sum::<f64>()
            / self.length_m.powi(2)
    }
}

/// Simpson's rule of `f` on [a, b] with `n` (even) intervals.
pub fn simpson(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let n = n.max(2) & !1;
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// One lumped tower station: the mass of a segment at its midpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Station {
    /// Height above the tower base (m).
    pub h_m: f64,
    pub mass_kg: f64,
}

/// The tower's modes, stiffness and lumped mass.
#[derive(Clone, Debug, PartialEq)]
pub struct Tower {
    pub length_m: f64,
    pub fa: ModeShape,
    pub ss: ModeShape,
    /// Generalised elastic stiffness ∫ EI φ''² dh of each mode (N/m, tower-top deflection).
    pub k_fa_npm: f64,
    pub k_ss_npm: f64,
    pub stations: Vec<Station>,
}

/// Number of lumped tower stations.
pub const N_STATIONS: usize = 20;

impl Tower {
    pub fn oc3() -> Tower {
        let length_m = TOWER_TOP_Z_M - TOWER_BASE_Z_M;
        let fa = ModeShape::new(FA1_SHAPE, length_m);
        let ss = ModeShape::new(SS1_SHAPE, length_m);
        let ei = |h: f64| table(h / length_m, &EI_NM2);
        let k = |m: &ModeShape| {
            simpson(0.0, length_m, 400, |h| {
                ei(h) * m.curvature_per_m2(h).powi(2)
            })
        };
        let dh = length_m / N_STATIONS as f64;
        let stations = (0..N_STATIONS)
            .map(|i| {
                let (a, b) = (i as f64 * dh, (i + 1) as f64 * dh);
                let mass_kg = simpson(a, b, 20, |h| table(h / length_m, &MASS_DEN_KGPM));
                let h_m = simpson(a, b, 20, |h| h * table(h / length_m, &MASS_DEN_KGPM)) / mass_kg;
                Station { h_m, mass_kg }
            })
            .collect();
        Tower {
            length_m,
            k_fa_npm: k(&fa),
            k_ss_npm: k(&ss),
            fa,
            ss,
            stations,
        }
    }

    pub fn mass_kg(&self) -> f64 {
        self.stations.iter().map(|s| s.mass_kg).sum()
    }
}

/// ∫₀^h (dφ/ds)² ds for a point at height `h_m` above the tower base (m⁻¹): the axial
/// shortening per squared tip deflection, the kernel of the gravity (P-Δ) softening. Above the
/// top the nacelle is rigid, so the slope stays at its top value.
pub fn shortening_per_m(m: &ModeShape, h_m: f64) -> f64 {
    let l = m.length_m;
    if h_m <= 0.0 {
        return 0.0;
    }
    let hh = h_m.min(l);
    let mut s = simpson(0.0, hh, 100, |s| m.slope_per_m(s).powi(2));
    if h_m > l {
        s += m.slope_per_m(l).powi(2) * (h_m - l);
    }
    s
}

/// φ at a point at height `h_m` above the tower base, continued rigidly above the top.
pub fn phi_extended(m: &ModeShape, h_m: f64) -> f64 {
    let l = m.length_m;
    if h_m <= 0.0 {
        0.0
    } else if h_m <= l {
        m.phi(h_m)
    } else {
        m.phi(l) + m.slope_per_m(l) * (h_m - l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tower_mass_is_the_oc3_value() {
        // ElastoDyn's summary of the OC3 deck: tower mass 249 718 kg.
        let t = Tower::oc3();
        let m = t.mass_kg();
        assert!((m - 249_718.0).abs() < 0.002 * 249_718.0, "{m}");
    }

    #[test]
    fn mode_shapes_are_cantilevered_and_unit_at_the_top() {
        let t = Tower::oc3();
        for m in [t.fa, t.ss] {
            assert_eq!(m.phi(0.0), 0.0);
            assert_eq!(m.slope_per_m(0.0), 0.0);
            assert!((m.phi(t.length_m) - 1.0).abs() < 1e-12);
        }
    }
}
