//! How values are spelled in the log.
//!
//! Reals are written in the shortest form that parses back to the same `f64` (OMPL itself
//! writes six significant digits); non-finite values as C++ streams write them (`nan`, `inf`,
//! `-inf`), which is what OMPL's reader tests for.

use crate::model::{ParameterValue, Value};

/// A real as written in the log: shortest round-trip digits, `nan`, `inf` or `-inf`.
///
/// Plain decimals for magnitudes in [1e-5, 1e16), exponent form (`1.5e-7`) outside, so that
/// no value needs hundreds of digits; both forms parse back exactly in Python and SQLite.
pub fn format_real(x: f64) -> String {
    if x.is_nan() {
        "nan".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else if x == 0.0 || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A boolean as OMPL writes it (`std::to_string(bool)`): `1` or `0`.
pub(crate) fn format_bool(b: bool) -> &'static str {
    if b { "1" } else { "0" }
}

/// A run or progress value as written in the log; missing is the empty field.
pub(crate) fn format_value(value: &Value) -> String {
    match value {
        Value::Real(x) => format_real(*x),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => format_bool(*b).to_owned(),
        Value::Enum(i) => i.to_string(),
        Value::Text(s) => s.clone(),
        Value::Missing => String::new(),
    }
}

/// An experiment parameter's value as written in the log.
pub(crate) fn format_parameter(value: &ParameterValue) -> String {
    match value {
        ParameterValue::Real(x) => format_real(*x),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Boolean(b) => format_bool(*b).to_owned(),
        ParameterValue::Text(s) => s.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_round_trip_and_spell_non_finite_as_cpp() {
        assert_eq!(format_real(f64::NAN), "nan");
        assert_eq!(format_real(f64::INFINITY), "inf");
        assert_eq!(format_real(f64::NEG_INFINITY), "-inf");
        assert_eq!(format_real(0.1), "0.1");
        assert_eq!(format_real(-0.0), "-0");
        assert_eq!(format_real(3.0), "3");
        assert_eq!(format_real(1e300), "1e300");
        assert_eq!(format_real(1.5e-7), "1.5e-7");
        assert_eq!(format_real(1e16), "1e16");
        assert_eq!(format_real(9.999e15), "9999000000000000");
        for x in [
            0.1 + 0.2,
            std::f64::consts::PI,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -1.234_567_890_123_456_7e-5,
            123_456_789.123_456_78,
        ] {
            let text = format_real(x);
            assert_eq!(text.parse::<f64>().ok(), Some(x), "{text}");
        }
    }
}
