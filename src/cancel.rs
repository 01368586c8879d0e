//! Stopping a running comparison from outside it: an embedding host (the Python package on
//! `KeyboardInterrupt`, a GUI's stop button, a planner callback that failed) calls
//! [`request_stop`]; trials not yet started end at once (`StopReason::Deadline`, as past a
//! `--time-limit`), the reference searches stop at their next check, and
//! [`crate::compare::compare`] returns [`Interrupted`] before it swaps its report in, so the
//! previous report stays whole. A trial already running finishes its own budget first.
//!
//! A host that handles SIGINT itself (a Python interpreter) calls [`leave_signals_to_host`]
//! once, so the report folder does not install the CLI's handler, which exits the process.
//!
//! Process-wide, like a signal flag (and like [`reference::deadline`]): a request stops every
//! comparison running in the process. The host calls [`clear`] when the stopped one returned.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

static STOP: AtomicBool = AtomicBool::new(false);
static HOST_SIGNALS: AtomicBool = AtomicBool::new(false);

/// What a stopped comparison returns (before its report is swapped in).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "interrupted: the comparison was stopped before its report was written; the previous report (if any) is unchanged"
)]
pub struct Interrupted;

/// Ask every running comparison of this process to stop (see the module docs).
pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
    reference::deadline::set_deadline(Some(Instant::now()));
}

/// Whether a stop was requested and not [`clear`]ed.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Forget a stop request (and the reference searches' deadline it set): the next comparison
/// runs to its end.
pub fn clear() {
    if STOP.swap(false, Ordering::SeqCst) {
        reference::deadline::set_deadline(None);
    }
}

/// [`Interrupted`] when a stop was requested.
pub fn check() -> Result<(), Interrupted> {
    if stop_requested() {
        Err(Interrupted)
    } else {
        Ok(())
    }
}

/// The host process handles SIGINT and SIGTERM itself: [`crate::output::ReportDir::prepare`]
/// installs no handler of its own (it would exit the process on Ctrl-C).
pub fn leave_signals_to_host() {
    HOST_SIGNALS.store(true, Ordering::SeqCst);
}

/// Whether [`leave_signals_to_host`] was called.
pub fn host_handles_signals() -> bool {
    HOST_SIGNALS.load(Ordering::SeqCst)
}
