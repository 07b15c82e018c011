//! The nominal (healthy) valve spool of eq 1, ẍ + 2ζω ẋ + ω² x = ω² k_u u, run beside the real
//! one and driven only by the voltage the controller sends. Between two calls the voltage is
//! taken as linear from u_start to u_end (first-order hold); the linear system is discretised
//! exactly for that input shape once per call interval:
//! s_{k} = Φ s_{k−1} + Γ₀ u_start + Γ₁ u_end, s = (x, ẋ),
//! with Φ, Γ₀, Γ₁ computed by integrating the ODE over one interval (RK4, 256 steps) from the
//! unit states and unit inputs. The hard stop at ±x_vs,max is applied after each step (position
//! clamped, velocity zeroed). Knows nothing of faults.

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
    pub fn new(v: &ValveDesign, dt_s: f64) -> SpoolStep {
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
