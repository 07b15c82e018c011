//! The nominal (healthy) valve spool of eq 1, ẍ + 2ζω ẋ + ω² x = ω² k_u u, run beside the real
//! one and driven only by the voltage the controller sends. Between two calls the voltage is
//! taken as linear from u_start to u_end (first-order hold); the linear system is discretised
//! exactly for that input shape once per call interval:
//! s_{k} = Φ s_{k−1} + Γ₀ u_start + Γ₁ u_end, s = (x, ẋ),
//! with Φ, Γ₀, Γ₁ computed by integrating the ODE over one interval (RK4, 256 steps) from the
//! unit states and unit inputs. The hard stop at ±x_vs,max is applied after each step (position
//! clamped, velocity zeroed). Knows nothing of faults.

use super::lanes::F2;

/// Healthy valve parameters the detector is allowed to know (the design data sheet).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ValveDesign {
    pub omega_vs_radps: f64,
    pub zeta_vs: f64,
    pub k_u_m_per_v: f64,
    pub x_vs_max_m: f64,
    pub u_max_v: f64,
}

/// Exact FOH discretisation of the spool for one interval length.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpoolStep {
    pub dt_s: f64,
    pub phi: [[f64; 2]; 2],
    pub g0: [f64; 2],
    pub g1: [f64; 2],
}

impl SpoolStep {
    /// `SpoolStep::reference`'s discretisation, bit for bit, its four runs two at a time
    /// (each lane of `F2` the same operations in the same order as the scalar run; test
    /// `lanes_are_the_reference`): (Φ's columns) and (Γ₀, Γ₁).
    pub fn new(v: &ValveDesign, dt_s: f64) -> SpoolStep {
        let w = v.omega_vs_radps;
        let z = v.zeta_vs;
        let ku = v.k_u_m_per_v;
        let c = F2::splat;
        // Two runs from states s0 (lanes: the two runs) under the inputs u0 → u1 per lane.
        let run2 = |s0: [F2; 2], u0: F2, u1: F2| -> [[f64; 2]; 2] {
            let n = 256;
            let h = dt_s / n as f64;
            let (ww, zw2) = (w * w, 2.0 * z * w);
            let du = u1.sub(u0);
            let f = |t: f64, s: [F2; 2]| {
                let u = u0.add(du.mul(c(t)).div(c(dt_s)));
                [
                    s[1],
                    c(ww).mul(c(ku).mul(u).sub(s[0])).sub(c(zw2).mul(s[1])),
                ]
            };
            let (half_h, h6) = (0.5 * h, h / 6.0);
            let mut s = s0;
            for i in 0..n {
                let t = i as f64 * h;
                let k1 = f(t, s);
                let k2 = f(
                    t + 0.5 * h,
                    [
                        s[0].add(c(half_h).mul(k1[0])),
                        s[1].add(c(half_h).mul(k1[1])),
                    ],
                );
                let k3 = f(
                    t + 0.5 * h,
                    [
                        s[0].add(c(half_h).mul(k2[0])),
                        s[1].add(c(half_h).mul(k2[1])),
                    ],
                );
                let k4 = f(t + h, [s[0].add(c(h).mul(k3[0])), s[1].add(c(h).mul(k3[1]))]);
                let sum = |j: usize| {
                    k1[j]
                        .add(c(2.0).mul(k2[j]))
                        .add(c(2.0).mul(k3[j]))
                        .add(k4[j])
                };
                s = [s[0].add(c(h6).mul(sum(0))), s[1].add(c(h6).mul(sum(1)))];
            }
            let (x, v) = (s[0].lanes(), s[1].lanes());
            [[x[0], v[0]], [x[1], v[1]]]
        };
        let [c0, c1] = run2([F2::new(1.0, 0.0), F2::new(0.0, 1.0)], c(0.0), c(0.0));
        let [g0, g1] = run2([c(0.0), c(0.0)], F2::new(1.0, 0.0), F2::new(0.0, 1.0));
        SpoolStep {
            dt_s,
            phi: [[c0[0], c1[0]], [c0[1], c1[1]]],
            g0,
            g1,
        }
    }

    /// The discretisation one run at a time (the reference of [`SpoolStep::new`]).
    #[cfg(test)]
    pub fn reference(v: &ValveDesign, dt_s: f64) -> SpoolStep {
        let w = v.omega_vs_radps;
        let z = v.zeta_vs;
        let ku = v.k_u_m_per_v;
        // Response over dt from state s0 with input u(τ) = u0 + (u1 − u0) τ/dt.
        let run = |s0: [f64; 2], u0: f64, u1: f64| -> [f64; 2] {
            let n = 256;
            let h = dt_s / n as f64;
            let f = |t: f64, s: [f64; 2]| {
                let u = u0 + (u1 - u0) * t / dt_s;
                [s[1], w * w * (ku * u - s[0]) - 2.0 * z * w * s[1]]
            };
            let mut s = s0;
            for i in 0..n {
                let t = i as f64 * h;
                let k1 = f(t, s);
                let k2 = f(
                    t + 0.5 * h,
                    [s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]],
                );
                let k3 = f(
                    t + 0.5 * h,
                    [s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]],
                );
                let k4 = f(t + h, [s[0] + h * k3[0], s[1] + h * k3[1]]);
                s[0] += h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
                s[1] += h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
            }
            s
        };
        let c0 = run([1.0, 0.0], 0.0, 0.0);
        let c1 = run([0.0, 1.0], 0.0, 0.0);
        SpoolStep {
            dt_s,
            phi: [[c0[0], c1[0]], [c0[1], c1[1]]],
            g0: run([0.0, 0.0], 1.0, 0.0),
            g1: run([0.0, 0.0], 0.0, 1.0),
        }
    }

    /// One interval: the new state from `s` under the voltage ramp u0 → u1, with the hard stop.
    #[inline]
    pub fn apply(&self, s: [f64; 2], u0: f64, u1: f64, x_max: f64) -> [f64; 2] {
        let mut x =
            self.phi[0][0] * s[0] + self.phi[0][1] * s[1] + self.g0[0] * u0 + self.g1[0] * u1;
        let mut v =
            self.phi[1][0] * s[0] + self.phi[1][1] * s[1] + self.g0[1] * u0 + self.g1[1] * u1;
        if x.abs() > x_max {
            x = x_max.copysign(x);
            v = 0.0;
        }
        [x, v]
    }

    /// The zero-input response over one interval (a centred spring, u = 0).
    #[inline]
    pub fn free(&self, s: [f64; 2]) -> [f64; 2] {
        [
            self.phi[0][0] * s[0] + self.phi[0][1] * s[1],
            self.phi[1][0] * s[0] + self.phi[1][1] * s[1],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The discretisation in lanes is the scalar one bit for bit, for the default valve and
    /// others, at interval lengths around the hosts' (float32 neighbours included) and far
    /// from them.
    #[test]
    fn lanes_are_the_reference() {
        let valves = [
            ValveDesign {
                omega_vs_radps: 2.0 * std::f64::consts::PI * 25.0,
                zeta_vs: 0.7,
                k_u_m_per_v: 5.0e-4,
                x_vs_max_m: 0.02,
                u_max_v: 10.0,
            },
            ValveDesign {
                omega_vs_radps: 77.3,
                zeta_vs: 0.31,
                k_u_m_per_v: 1.7e-3,
                x_vs_max_m: 0.01,
                u_max_v: 24.0,
            },
        ];
        let mut dts = vec![0.0125, 0.005, 0.01, 0.001, 0.05, 1.0e-4, 0.2];
        for base in [0.005f32, 0.0125f32] {
            for k in [31.0f32, 32.0, 63.0, 64.0, 100.0] {
                let t = k + base;
                dts.push(f64::from(t + base) - f64::from(t));
                dts.push(f64::from(base));
            }
        }
        let bits = |s: &SpoolStep| {
            [
                s.phi[0][0], s.phi[0][1], s.phi[1][0], s.phi[1][1], s.g0[0], s.g0[1], s.g1[0],
                s.g1[1], s.dt_s,
            ]
            .map(f64::to_bits)
        };
        for v in &valves {
            for &dt in &dts {
                let a = SpoolStep::new(v, dt);
                let b = SpoolStep::reference(v, dt);
                assert_eq!(bits(&a), bits(&b), "dt {dt}");
            }
        }
    }
}

