//! skyfleet: fleets of fixed-wing aircraft on the seed chapter's Simple Flight Model.
//!
//! - [`model`]: the pure flight model, one module per block (no ECS).
//! - [`integrator`]: fixed-step Euler, RK2 and RK4 over the model's derivative.

pub mod cli;
pub mod integrator;
pub mod model;
