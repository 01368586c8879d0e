//! What a comparison stopped by `--time-limit` tells its reader: which trials are
//! unfinished, and that the tables and checks leave them out.

use std::fmt::Write;

use super::report::CompareSummary;

/// The report's paragraph on unfinished trials; empty when every trial finished.
pub fn note(s: &CompareSummary) -> String {
    let mut cut: Vec<(String, usize, usize)> = Vec::new();
    for e in &s.experiments {
        for p in &e.planners {
            let m = &p.summary;
            if m.unfinished > 0 {
                cut.push((
                    format!("{}/{}", e.name, m.planner),
                    m.unfinished,
                    m.unfinished + m.success.trials,
                ));
            }
        }
    }
    if cut.is_empty() {
        return String::new();
    }
    let total: usize = cut.iter().map(|c| c.1).sum();
    let mut md = format!(
        "**Unfinished: the command's `--time-limit` ran out.** {total} trials were cut short \
         or not started (`unfinished = true`, `stop_reason = deadline` in trials.csv). Every \
         table, figure and check below is over the finished trials only, and a check of a \
         planner with unfinished trials does not pass:\n\n"
    );
    for (what, k, n) in cut {
        let _ = writeln!(md, "- {what}: {k} of {n} trials unfinished");
    }
    md.push('\n');
    md
}
