//! The NREL 5-MW rotor–drivetrain as one rotational degree of freedom, with aerodynamic
//! torque and thrust from the C_q/C_t surfaces, each blade contributing one third at its own
//! pitch angle.
//!
//! J Ω̇ = Q_aero − N τ_g, with J the rotor + hub + generator inertia referred to the low-speed
//! shaft, N the gearbox ratio and τ_g the generator torque demand on the high-speed shaft
//! (record 47). A rigid drivetrain: no shaft torsion, no gearbox loss (the 94.4 % is the
//! generator's electrical efficiency, applied to the power output only, as in ElastoDyn's
//! `GenPwr = GenTq · GenSpeed · GenEff`).
//!
//! Blade-by-blade aerodynamics: Q = ½ρπR³V² · (1/3) Σ_b C_q(λ, β_b) and
//! T = ½ρπR²V² · (1/3) Σ_b C_t(λ, β_b). The surfaces were computed for three blades at one
//! collective pitch; splitting them per blade assumes each blade's loads depend on its own
//! pitch only (the induced velocity of the disc is shared in reality). Exact when the three
//! pitches agree; for unequal pitch it is the usual first-order treatment (see
//! `docs/design/simulator.md`).

use super::aero::{Coefficient, GridCell, RotorTable};
use crate::model::controller::torque::TorqueLaw;
use crate::model::controller::Variant;

/// The built-in turbine's parameters, NREL 5-MW (Jonkman et al. 2009, NREL/TP-500-38060).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotorParams {
    /// Rotor radius R (m): 126-m diameter (Table 1-1).
    pub radius_m: f64,
    /// Air density (kg/m³), 1.225 (AeroDyn input of the reference model).
    pub air_density_kgpm3: f64,
    /// Rotor (three blades and hub) inertia about the low-speed shaft (kg·m²).
    pub rotor_inertia_kgm2: f64,
    /// Generator inertia about the high-speed shaft (kg·m²), 534.116 (Table 5-1).
    pub generator_inertia_hss_kgm2: f64,
    /// Gearbox ratio N (–), 97:1 (Table 5-1).
    pub gearbox_ratio: f64,
    /// Electrical generator efficiency (–), 94.4 % (Table 5-1).
    pub generator_efficiency: f64,
    /// Hub height above the still-water line or ground (m), 90 (Table 1-1).
    pub hub_height_m: f64,
    /// Cut-in and cut-out wind speeds (m/s), 3 and 25 (Table 1-1).
    pub cut_in_mps: f64,
    pub cut_out_mps: f64,
}

impl RotorParams {
    pub const NREL5MW: RotorParams = RotorParams {
        radius_m: 63.0,
        air_density_kgpm3: 1.225,
        // 3 blades + hub about the shaft, as FAST computes it for the reference model; with
        // the generator it gives the ≈ 4.38e7 kg·m² quoted for the drivetrain.
        rotor_inertia_kgm2: 38_759_228.0,
        generator_inertia_hss_kgm2: 534.116,
        gearbox_ratio: 97.0,
        generator_efficiency: 0.944,
        hub_height_m: 90.0,
        cut_in_mps: 3.0,
        cut_out_mps: 25.0,
    };

    /// J = J_rotor + N² J_gen (kg·m², low-speed shaft).
    pub fn inertia_lss_kgm2(&self) -> f64 {
        self.rotor_inertia_kgm2 + self.gearbox_ratio.powi(2) * self.generator_inertia_hss_kgm2
    }
}

/// Aerodynamic loads on the rotor.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AeroLoads {
    /// Torque on the low-speed shaft (N·m).
    pub torque_nm: f64,
    /// Thrust along the shaft (N).
    pub thrust_n: f64,
    /// Tip-speed ratio used (–).
    pub tsr: f64,
}

/// Loads for rotor speed `rotor_speed_radps`, wind relative to the rotor `wind_mps` (m/s) and
/// blade pitches `pitch_rad`. A wind at or below 0.1 m/s gives no load.
pub fn aero_loads(
    table: &RotorTable,
    p: &RotorParams,
    wind_mps: f64,
    rotor_speed_radps: f64,
    pitch_rad: [f64; 3],
) -> AeroLoads {
    aero_loads_in(
        table,
        p,
        wind_mps,
        rotor_speed_radps,
        &pitch_cells(table, pitch_rad),
    )
}

/// The blades' pitch cells on the table's grid, for [`aero_loads_in`] and [`aero_torque_nm`]
/// (found once for a pitch held over an interval).
pub fn pitch_cells(table: &RotorTable, pitch_rad: [f64; 3]) -> [GridCell; 3] {
    pitch_rad.map(|b| table.pitch_cell(b))
}

/// The dynamic pressure ½ρπR²V² (N) and the tip-speed ratio ΩR/V.
#[inline]
fn disc_pressure_and_tsr(p: &RotorParams, wind_mps: f64, rotor_speed_radps: f64) -> (f64, f64) {
    let tsr = rotor_speed_radps * p.radius_m / wind_mps;
    let q =
        0.5 * p.air_density_kgpm3 * std::f64::consts::PI * p.radius_m.powi(2) * wind_mps.powi(2);
    (q, tsr)
}

/// [`aero_loads`] with the blades' pitch cells found already ([`pitch_cells`]): the same
/// values, bit for bit.
pub fn aero_loads_in(
    table: &RotorTable,
    p: &RotorParams,
    wind_mps: f64,
    rotor_speed_radps: f64,
    pitch: &[GridCell; 3],
) -> AeroLoads {
    if wind_mps <= 0.1 {
        return AeroLoads::default();
    }
    let (q, tsr) = disc_pressure_and_tsr(p, wind_mps, rotor_speed_radps);
    let cell = table.tsr_cell(tsr);
    let (mut cq, mut ct) = (0.0, 0.0);
    for &b in pitch {
        cq += table.at(Coefficient::Torque, cell, b) / 3.0;
        ct += table.at(Coefficient::Thrust, cell, b) / 3.0;
    }
    AeroLoads {
        torque_nm: q * p.radius_m * cq,
        thrust_n: q * ct,
        tsr,
    }
}

/// The torque of [`aero_loads_in`] alone (N·m, low-speed shaft), bit for bit, without the
/// thrust (the rotor's equation of motion needs only the torque).
#[inline]
pub fn aero_torque_nm(
    table: &RotorTable,
    p: &RotorParams,
    wind_mps: f64,
    rotor_speed_radps: f64,
    pitch: &[GridCell; 3],
) -> f64 {
    if wind_mps <= 0.1 {
        return AeroLoads::default().torque_nm;
    }
    let (q, tsr) = disc_pressure_and_tsr(p, wind_mps, rotor_speed_radps);
    let cell = table.tsr_cell(tsr);
    let mut cq = 0.0;
    for &b in pitch {
        cq += table.at(Coefficient::Torque, cell, b) / 3.0;
    }
    q * p.radius_m * cq
}

/// Rotor acceleration (rad/s²) for aerodynamic torque `q_aero_nm` and generator torque
/// `gen_torque_nm` (high-speed shaft).
pub fn rotor_accel_radps2(p: &RotorParams, q_aero_nm: f64, gen_torque_nm: f64) -> f64 {
    (q_aero_nm - p.gearbox_ratio * gen_torque_nm) / p.inertia_lss_kgm2()
}

/// Electrical power (W) for generator torque and speed: η τ_g ω_g.
pub fn electrical_power_w(p: &RotorParams, gen_torque_nm: f64, gen_speed_radps: f64) -> f64 {
    p.generator_efficiency * gen_torque_nm * gen_speed_radps
}

/// A steady operating point of the closed loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingPoint {
    pub rotor_speed_radps: f64,
    pub pitch_rad: f64,
    pub gen_torque_nm: f64,
    pub thrust_n: f64,
}

fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let flo = f(lo);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The steady state of the baseline controller (`variant`'s torque law, collective pitch)
/// in steady wind `wind_mps`: below rated the speed where the torque law balances the
/// aerodynamic torque at 0° pitch; above rated the rated speed and the pitch that balances
/// rated torque. Used to start simulations without a long transient.
pub fn operating_point(
    table: &RotorTable,
    p: &RotorParams,
    variant: Variant,
    wind_mps: f64,
) -> OperatingPoint {
    let law = TorqueLaw::new(variant);
    let n = p.gearbox_ratio;
    let rated_gen = crate::model::controller::constants::PC_REF_SPD_RADPS;
    let surplus = |omega: f64, beta: f64, tq: f64| {
        aero_loads(table, p, wind_mps, omega, [beta; 3]).torque_nm - n * tq
    };
    // Below rated: torque law at 0° pitch; the law's torque rises with speed faster than the
    // aerodynamic torque, so the surplus changes sign once on (cut-in speed, rated).
    let lo = 0.2 * rated_gen / n;
    let hi = rated_gen / n;
    let f = |om: f64| surplus(om, 0.0, law.torque_nm(om * n, 0.0));
    if f(hi) <= 0.0 {
        let om = bisect(lo, hi, f);
        let tq = law.torque_nm(om * n, 0.0);
        return OperatingPoint {
            rotor_speed_radps: om,
            pitch_rad: 0.0,
            gen_torque_nm: tq,
            thrust_n: aero_loads(table, p, wind_mps, om, [0.0; 3]).thrust_n,
        };
    }
    // Above rated: rated speed and region-3 torque; pitch to feather until balanced.
    let om = hi;
    let tq = law.torque_nm(rated_gen, 0.1);
    let beta = bisect(0.0, 30f64.to_radians(), |b| surplus(om, b, tq));
    OperatingPoint {
        rotor_speed_radps: om,
        pitch_rad: beta,
        gen_torque_nm: tq,
        thrust_n: aero_loads(table, p, wind_mps, om, [beta; 3]).thrust_n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: RotorParams = RotorParams::NREL5MW;

    #[test]
    fn drivetrain_inertia_is_the_published_total() {
        // 38 759 228 + 97² · 534.116 = 43 784 725 kg·m² (≈ 4.38e7 quoted for the drivetrain).
        let j = P.inertia_lss_kgm2();
        assert!((j - 43_784_725.0).abs() < 1.0, "{j}");
    }

    #[test]
    fn one_blade_changes_a_third_of_the_coefficient() {
        let t = RotorTable::nrel5mw();
        let (v, om) = (17.0, 1.2671);
        let b0 = 0.2;
        let all = aero_loads(t, &P, v, om, [b0; 3]);
        let one = aero_loads(t, &P, v, om, [b0, b0, 0.0]);
        let zero = aero_loads(t, &P, v, om, [0.0; 3]);
        let want = all.torque_nm + (zero.torque_nm - all.torque_nm) / 3.0;
        assert!(
            (one.torque_nm - want).abs() < 1e-6 * want.abs(),
            "{} vs {want}",
            one.torque_nm
        );
        assert!(one.thrust_n > all.thrust_n && one.thrust_n < zero.thrust_n);
    }

    #[test]
    fn rated_operating_point_matches_the_reference_turbine() {
        // Above rated: rated rotor speed 12.1 rpm (Jonkman 2009 Table 1-1) and a pitch that
        // balances rated power; the reference turbine's steady pitch at 17 m/s is about 12-13°
        // (Jonkman 2009, Figure 9-1).
        let t = RotorTable::nrel5mw();
        let op = operating_point(t, &P, Variant::Oc3Hywind, 17.0);
        let rpm = op.rotor_speed_radps * 60.0 / (2.0 * std::f64::consts::PI);
        println!(
            "17 m/s: {:.3} rpm, pitch {:.2}°, thrust {:.0} kN",
            rpm,
            op.pitch_rad.to_degrees(),
            op.thrust_n * 1e-3
        );
        assert!((rpm - 12.1).abs() < 0.01);
        assert!((op.pitch_rad.to_degrees() - 12.5).abs() < 1.5);
        // Mechanical power balance: Q Ω = 5.297 MW (VS_RtPwr).
        let q = aero_loads(t, &P, 17.0, op.rotor_speed_radps, [op.pitch_rad; 3]).torque_nm;
        let pw = q * op.rotor_speed_radps;
        assert!((pw - 5.2966e6).abs() < 1e3, "{pw}");
        let below = operating_point(t, &P, Variant::Oc3Hywind, 8.0);
        let tsr = below.rotor_speed_radps * P.radius_m / 8.0;
        println!(
            "8 m/s: λ = {tsr:.2}, {:.3} rpm",
            below.rotor_speed_radps * 30.0 / std::f64::consts::PI
        );
        // Region 2 tracks the optimal tip-speed ratio (≈ 7.5).
        assert_eq!(below.pitch_rad, 0.0);
        assert!((tsr - 7.5).abs() < 0.6, "{tsr}");
    }

    #[test]
    fn free_spin_down_against_rated_torque_matches_the_inertia() {
        // With no wind the rotor decelerates at N τ / J.
        let a = rotor_accel_radps2(&P, 0.0, 43_093.6);
        assert!((a + 97.0 * 43_093.6 / P.inertia_lss_kgm2()).abs() < 1e-15);
        assert_eq!(
            electrical_power_w(&P, 43_093.6, 122.9096),
            0.944 * 43_093.6 * 122.9096
        );
    }
}
