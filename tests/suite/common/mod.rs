//! Helpers shared by the integration tests (a module that needs them says
//! `use crate::common;`): the shipped aircraft, running the CLI, tolerances, and what the real
//! MCAP readers accept.
#![allow(dead_code, unused_imports)]

mod aircraft;
mod cli;
mod messages;
mod readers;
mod tolerance;

pub use aircraft::*;
pub use cli::*;
pub use messages::*;
pub use readers::*;
pub use tolerance::*;
