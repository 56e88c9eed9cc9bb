//! Ctrl-C and `kill`: SIGINT and SIGTERM set a flag that the run loop polls between steps,
//! so a run ends at a step boundary and still finishes its recording. A second signal while
//! the flag is set ends the process at once (exit code 130) for a run that does not stop.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};

/// Set by SIGINT or SIGTERM once installed; cheap to poll every step.
#[derive(Clone, Debug, Default)]
pub struct InterruptFlag(Arc<AtomicBool>);

/// Exit code of a process ended by a second signal (128 + SIGINT).
pub const SECOND_SIGNAL_EXIT_CODE: i32 = 130;

impl InterruptFlag {
    /// A flag set only by [`InterruptFlag::request`] (no signal handlers).
    pub fn new() -> Self {
        Self::default()
    }

    /// Installs SIGINT and SIGTERM handlers that set the flag (the handler only stores to an
    /// atomic, which is async-signal-safe). Can be called more than once; each call adds handlers.
    pub fn install() -> std::io::Result<Self> {
        let flag = Self::new();
        for signal in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag as the previous signal left it.
            signal_hook::flag::register_conditional_shutdown(signal, SECOND_SIGNAL_EXIT_CODE, Arc::clone(&flag.0))?;
            signal_hook::flag::register(signal, Arc::clone(&flag.0))?;
        }
        Ok(flag)
    }

    /// True once a stop was requested.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// Requests a stop (as a signal would).
    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}
