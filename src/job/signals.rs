//! SIGINT and SIGTERM: the first raises a stop flag that the render loop polls
//! (it stops within one pixel's samples, well under a second, and the caller
//! writes what it has); the second exits at once, removing this process's
//! temporary output files first.

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// The stop flag and the signal that raised it.
#[derive(Clone, Debug, Default)]
pub struct Interrupt {
    stop: Arc<AtomicBool>,
    signal: Arc<AtomicI32>,
}

impl Interrupt {
    /// A flag no signal raises (for library use and tests).
    pub fn manual() -> Self {
        Self::default()
    }

    /// Listens for SIGINT and SIGTERM on a thread of its own. On a second
    /// signal, every temporary output file of this process is removed
    /// ([`crate::film::output::remove_temporaries`]) and the process exits
    /// with `128 + signal`.
    pub fn install() -> std::io::Result<Self> {
        let me = Self::default();
        let mut signals = Signals::new([SIGINT, SIGTERM])?;
        let (stop, signal) = (me.stop.clone(), me.signal.clone());
        std::thread::Builder::new()
            .name("ember-signals".into())
            .spawn(move || {
                for sig in signals.forever() {
                    if stop.swap(true, Ordering::SeqCst) {
                        crate::film::output::remove_temporaries_and_exit(128 + sig);
                    }
                    signal.store(sig, Ordering::SeqCst);
                    tell!("interrupted: finishing with the samples so far (again to quit at once)");
                }
            })?;
        Ok(me)
    }

    /// The flag the render loop polls.
    pub fn flag(&self) -> &AtomicBool {
        &self.stop
    }

    /// Raises the flag as if `signal` had arrived.
    pub fn raise(&self, signal: i32) {
        self.signal.store(signal, Ordering::SeqCst);
        self.stop.store(true, Ordering::SeqCst);
    }

    /// True once the flag is raised.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// The exit code for the signal received: 130 (SIGINT), 143 (SIGTERM), `None` without one.
    pub fn exit_code(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => self.stopped().then_some(130),
            sig => Some(128 + sig),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raised_flag_gives_the_signal_exit_code() {
        let i = Interrupt::manual();
        assert_eq!(i.exit_code(), None);
        i.raise(SIGTERM);
        assert!(i.stopped());
        assert_eq!(i.exit_code(), Some(143));
    }
}
