//! skyfleet: fleets of fixed-wing aircraft on the seed chapter's Simple Flight Model.
//!
//! - [`model`]: the pure flight model, one module per block (no ECS).
//! - [`integrator`]: fixed-step Euler, RK2 and RK4 over the model's derivative.
//! - [`controls`]: scheduled input signals and the autopilot (pure).
//! - [`scene`]: scene files (TOML): format, validation with located errors, fleet setup.
//! - [`step`]: one aircraft, one step, with validity and ground checks (the shared kernel).
//! - [`systems`] (folder `systems/`): the bevy_ecs engine that drives the model over fleets.
//! - [`plain_loop`] (file `benches/plain_loop.rs`): the hand-written baseline loop.
//! - [`trim`]: equilibria (closed-form level trim and a general Newton trim).
//! - [`montecarlo`]: Monte Carlo studies: dispersions, outcomes, statistics, plots.
//! - [`linear`]: linearisation about a trim (eqs 1.82–1.83), eigenvalues and modes.

pub mod cli;
pub mod controls;
pub mod integrator;
pub mod linear;
pub mod maths;
pub mod model;
pub mod montecarlo;
#[path = "../benches/plain_loop.rs"]
pub mod plain_loop;
pub mod record;
pub mod scene;
pub mod step;
#[path = "../systems/mod.rs"]
pub mod systems;
pub mod trim;
