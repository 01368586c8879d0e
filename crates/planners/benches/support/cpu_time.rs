//! The thread's CPU clock, shared by the criterion benches and the OMPL peer example
//! (included with `#[path]`: neither is a library target).

use std::time::Duration;

/// Time this thread has spent on a CPU, so figures taken on a busy machine are not inflated
/// by waiting for a core (`CLOCK_THREAD_CPUTIME_ID`: exact to the nanosecond, unlike
/// /proc/thread-self/schedstat, which lags by up to a scheduler tick).
pub fn cpu_time() -> Option<Duration> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then(|| Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32))
}
