//! skyfleet: fleets of fixed-wing aircraft on the seed chapter's Simple Flight Model.
//!
//! Three crates, dependencies pointing one way (`docs/architecture.md`):
//!
//! - `skyfleet-model` (folder `src/model/`): the pure model, one module per block, and what
//!   uses it without an ECS (integrator, step kernel, pilots, trim, linearisation, scenes).
//!   Re-exported here as [`model`] and its modules ([`step`], [`trim`], …).
//! - `skyfleet-systems` (folder `systems/`): the engine (`bevy_ecs` world, the ordered
//!   schedule, the fused step pass, the plain loop), re-exported as [`systems`].
//! - this crate: the engine's plugins and the command line:
//!   - [`record`]: MCAP recording (a `FleetPlugin`), layouts for Foxglove and Rerun.
//!   - [`montecarlo`]: Monte Carlo studies (a `FleetPlugin` whose outcome trackers follow
//!     the step pass), statistics, plots.
//!   - [`analysis`]: trim, linearisation and atmosphere results as data, shared by the
//!     commands and the Python bindings (`python/`).
//!   - [`outputs`]: the checks on a run's output paths, shared by the commands and the
//!     Python bindings.
//!   - [`whole_file`]: small output files written whole (temporary file, fsync, rename), or
//!     staged and committed later.
//!   - [`cli`]: the `skyfleet` commands.

pub use skyfleet_model as model;
pub use skyfleet_model::{integrator, linear, maths, pilot, scene, step, trim};
pub use skyfleet_systems as systems;
pub use skyfleet_systems::plain_loop;

pub mod analysis;
pub mod cli;
pub mod montecarlo;
pub mod outputs;
pub mod whole_file;
pub mod record;
