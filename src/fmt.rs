//! Number formatting shared by the terminal tables and the report.

/// Format an optional number with `digits` decimals, or a dash.
pub fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.digits$}"))
}
