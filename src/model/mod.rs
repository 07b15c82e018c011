//! The models, as pure state and functions of time and inputs: no files, no host, no
//! configuration file. From low to high (a module uses only those before it):
//! - [`integrate`]: the ODE steppers (fixed and adaptive, with events), knowing no physics;
//! - [`faults`]: valve-fault specs, presets and their effect at time t;
//! - [`actuator`]: the hydraulic model, its integrator, PI spool control, tuning, the
//!   three-blade bank and the plant that applies the faults;
//! - [`controller`]: the NREL baseline blocks; each owns its state;
//! - [`detect`]: the fault detector and its reactions;
//! - [`sim`]: the built-in turbine (rotor, aerodynamics, wind) the harness closes the loop with.

pub mod actuator;
pub mod controller;
pub mod detect;
pub mod faults;
pub mod integrate;
pub mod sim;
