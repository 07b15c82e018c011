//! The built-in NREL 5-MW turbine that `hydropitch simulate` closes the loop with: physics
//! only, no I/O and no CLI.
//!
//! - [`aero`]: the rotor's C_p/C_t/C_q surfaces (embedded ROSCO table), bilinear lookup;
//! - [`rotor`]: the one-degree-of-freedom rotor–drivetrain, blade-by-blade aerodynamic torque
//!   and thrust, the steady operating point;
//! - [`wind`]: steady, step, ramp, series and IEC Kaimal turbulent wind;
//! - [`turbine`]: the rotor state and its integration over one controller interval.
//!
//! SI throughout (rad, rad/s, N·m, N, m/s). The model, its sources and its approximations are
//! in `docs/design/simulator.md`.

pub mod aero;
pub mod floating;
pub mod rotor;
pub mod turbine;
pub mod wind;

pub use aero::RotorTable;
pub use rotor::{AeroLoads, OperatingPoint, RotorParams};
pub use turbine::Turbine;
pub use wind::{Turbulence, TurbulenceClass, Wind};
