//! A command's resource budget: a wall-clock deadline (`--time-limit`) that planner loops
//! and reference searches check, and a memory cap (`--max-memory`) that the trees a command
//! would grow are estimated against before any trial runs.

use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use planners::Termination;

/// Largest `--time-limit` (a week).
pub const MAX_TIME_LIMIT: Duration = Duration::from_secs(7 * 24 * 3600);

/// `--max-memory` when none is given and the machine's memory cannot be read.
pub const FALLBACK_MAX_MEMORY: u64 = 8 << 30;

/// The wall-clock deadline and memory cap of one command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// The `--time-limit` given, if any.
    pub time_limit: Option<Duration>,
    /// When the time limit runs out (the command's start plus the limit).
    pub deadline: Option<Instant>,
    /// Most bytes the command's trees may take together (`--max-memory`).
    pub max_memory: u64,
}

impl Default for Budget {
    /// No deadline; memory up to half the machine.
    fn default() -> Self {
        Self::new(None, None)
    }
}

impl Budget {
    /// A budget starting now: `time_limit` from now, `max_memory` bytes (default: half the
    /// machine's memory, see [`default_max_memory`]).
    pub fn new(time_limit: Option<Duration>, max_memory: Option<u64>) -> Self {
        Self {
            time_limit,
            deadline: time_limit.map(|t| Instant::now() + t),
            max_memory: max_memory.unwrap_or_else(default_max_memory),
        }
    }

    /// Whether the deadline has passed.
    pub fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Time left before the deadline (`None`: no deadline).
    pub fn remaining(&self) -> Option<Duration> {
        self.deadline
            .map(|d| d.saturating_duration_since(Instant::now()))
    }

    /// A trial's termination: its own, stopped at the deadline too (a trial stopped by
    /// it, or not started because it had passed, ends with `StopReason::Deadline`).
    /// A stop requested through [`crate::cancel`] counts as a passed deadline.
    pub fn trial_termination(&self, own: &Termination) -> Termination {
        if crate::cancel::stop_requested() {
            return own.with_deadline(Instant::now());
        }
        match self.deadline {
            Some(d) => own.with_deadline(d),
            None => *own,
        }
    }

    /// Refuse, with the estimate, trees of `tree_bytes` each, `concurrent` of them alive at
    /// once, beyond [`Budget::max_memory`]. `what` names them (file, key).
    pub fn check_trees(&self, what: &str, tree_bytes: u64, concurrent: u64) -> Result<()> {
        let total = tree_bytes.saturating_mul(concurrent.max(1));
        if total > self.max_memory {
            bail!(
                "{what}: the search trees would take about {} ({} per tree x {} at once on the \
                 worker threads), beyond --max-memory {}; lower max_iter or set max_nodes, use \
                 fewer --threads, or raise --max-memory",
                human_bytes(total),
                human_bytes(tree_bytes),
                concurrent.max(1),
                human_bytes(self.max_memory)
            );
        }
        Ok(())
    }
}

/// Half the machine's memory (`MemTotal` of /proc/meminfo), else [`FALLBACK_MAX_MEMORY`].
pub fn default_max_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("MemTotal:"))
                .and_then(|v| v.trim().strip_suffix("kB"))
                .and_then(|v| v.trim().parse::<u64>().ok())
        })
        .map_or(FALLBACK_MAX_MEMORY, |kb| kb * 1024 / 2)
}

/// `--max-memory`: bytes, or a number with K, M, G or T (powers of 1024; `GiB`, `GB`, `G`
/// all mean 2^30), at least 1 MiB.
pub fn parse_memory(text: &str) -> Result<u64> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let unit = unit.trim().to_ascii_uppercase();
    let shift = match unit.trim_end_matches("IB").trim_end_matches('B') {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => bail!("--max-memory {text:?}: unknown unit {unit:?} (use e.g. 512M, 4G or bytes)"),
    };
    let value: f64 = number
        .parse()
        .map_err(|_| anyhow::anyhow!("--max-memory {text:?}: not a number of bytes (e.g. 4G)"))?;
    let bytes = value * (1u64 << shift) as f64;
    if !bytes.is_finite() || bytes < (1u64 << 20) as f64 || bytes > u64::MAX as f64 / 2.0 {
        bail!("--max-memory {text:?}: must be between 1M and 8E bytes");
    }
    Ok(bytes as u64)
}

/// `--time-limit`: seconds, or a number with `s`, `m` or `h`; above 0 and at most
/// [`MAX_TIME_LIMIT`].
pub fn parse_time_limit(text: &str) -> Result<Duration> {
    let t = text.trim();
    let (number, scale) = match t.chars().last() {
        Some('s') => (&t[..t.len() - 1], 1.0),
        Some('m') => (&t[..t.len() - 1], 60.0),
        Some('h') => (&t[..t.len() - 1], 3600.0),
        _ => (t, 1.0),
    };
    let seconds: f64 = number.trim().parse().map_err(|_| {
        anyhow::anyhow!("--time-limit {text:?}: not a duration (e.g. 90, 90s, 5m, 2h)")
    })?;
    let seconds = seconds * scale;
    if !(seconds.is_finite() && seconds > 0.0) {
        bail!("--time-limit {text:?}: must be above 0 s");
    }
    if seconds > MAX_TIME_LIMIT.as_secs_f64() {
        bail!(
            "--time-limit {text:?}: beyond the limit of {} h",
            MAX_TIME_LIMIT.as_secs() / 3600
        );
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// `n` bytes as "1.5 GiB".
pub fn human_bytes(n: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = n as f64;
    let mut i = 0;
    while v >= 1024.0 && i + 1 < units.len() {
        v /= 1024.0;
        i += 1;
    }
    if i == 0 {
        format!("{n} B")
    } else {
        format!("{v:.1} {}", units[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_durations_parse() {
        assert_eq!(parse_memory("4G").unwrap(), 4 << 30);
        assert_eq!(parse_memory("4GiB").unwrap(), 4 << 30);
        assert_eq!(parse_memory("512m").unwrap(), 512 << 20);
        assert_eq!(parse_memory("1.5G").unwrap(), 3 << 29);
        assert_eq!(parse_memory("2097152").unwrap(), 2 << 20);
        for bad in ["", "G", "4X", "-1G", "1K", "nan", "1e400"] {
            assert!(parse_memory(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_time_limit("90").unwrap(), Duration::from_secs(90));
        assert_eq!(parse_time_limit("1.5m").unwrap(), Duration::from_secs(90));
        assert_eq!(parse_time_limit("2h").unwrap(), Duration::from_secs(7200));
        for bad in ["", "0", "-3", "s", "inf", "1e9", "5d"] {
            assert!(parse_time_limit(bad).is_err(), "{bad}");
        }
        assert_eq!(human_bytes(512), "512 B");
        assert_eq!(human_bytes(3 << 29), "1.5 GiB");
    }

    #[test]
    fn the_deadline_bounds_each_trial() {
        let own = Termination::iterations(100);
        let none = Budget::new(None, Some(1 << 30));
        assert_eq!(none.trial_termination(&own), own);
        assert!(!none.expired() && none.remaining().is_none());
        let budget = Budget::new(Some(Duration::from_secs(60)), Some(1 << 30));
        let t = budget.trial_termination(&own);
        assert_eq!(t.deadline, budget.deadline);
        assert_eq!((t.max_iter, t.time_limit), (100, None));
        assert!(budget.remaining().unwrap() <= Duration::from_secs(60));
        let spent = Budget {
            deadline: Some(Instant::now()),
            ..budget
        };
        assert!(spent.expired());
    }

    #[test]
    fn trees_beyond_the_cap_are_refused_with_the_estimate() {
        let b = Budget::new(None, Some(1 << 30));
        assert!(b.check_trees("x", 100 << 20, 4).is_ok());
        let e = b
            .check_trees("f.toml: planners.big", 600 << 20, 2)
            .unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("planners.big") && e.contains("1.2 GiB") && e.contains("1.0 GiB"),
            "{e}"
        );
        assert!(default_max_memory() >= 1 << 20);
    }
}
