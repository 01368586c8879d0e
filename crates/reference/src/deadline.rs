//! A process-wide wall-clock deadline for the iterative searches (a command's
//! `--time-limit`): [`crate::best_horizon_with`] stops branching and [`crate::solve_scp`]
//! stops iterating once it has passed, returning the best found with
//! [`crate::Status::NotConverged`], as when their own budgets run out.
//!
//! Process-wide like a signal flag, because a deadline belongs to the command, not to one
//! call: a comparison reaches these searches from many places (gaps, polish, the
//! showcase). Unset (the default), nothing is checked and results are unchanged.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Nanoseconds after [`origin`] at which the deadline passes; `u64::MAX`: none.
static DEADLINE_NANOS: AtomicU64 = AtomicU64::new(u64::MAX);

fn origin() -> Instant {
    static ORIGIN: OnceLock<Instant> = OnceLock::new();
    *ORIGIN.get_or_init(Instant::now)
}

/// Set (or with `None` clear) the deadline of every search in this process.
pub fn set_deadline(deadline: Option<Instant>) {
    let nanos = deadline.map_or(u64::MAX, |d| {
        let since = d.saturating_duration_since(origin());
        u64::try_from(since.as_nanos()).unwrap_or(u64::MAX - 1)
    });
    DEADLINE_NANOS.store(nanos, Ordering::Relaxed);
}

/// Whether a deadline is set and has passed.
pub fn expired() -> bool {
    let nanos = DEADLINE_NANOS.load(Ordering::Relaxed);
    nanos != u64::MAX && origin().elapsed() >= Duration::from_nanos(nanos)
}
