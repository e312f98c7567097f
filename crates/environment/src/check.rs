//! Small helpers that validate configuration values and name the offending key.

use crate::error::ConfigError;

/// Checks `lo <= value <= hi` and that `value` is finite.
pub fn in_range(key: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            fmt_num(value),
            format!("[{}, {}]", fmt_num(lo), fmt_num(hi)),
        ))
    }
}

/// Checks `lo < value <= hi` and that `value` is finite.
pub fn in_range_open_lo(key: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > lo && value <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            fmt_num(value),
            format!("({}, {}]", fmt_num(lo), fmt_num(hi)),
        ))
    }
}

/// Checks `lo <= value <= hi` for a count.
pub fn count_in_range(key: &str, value: usize, lo: usize, hi: usize) -> Result<(), ConfigError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::new(key, value, format!("{lo}..={hi}")))
    }
}

/// Formats a number compactly for messages (no trailing `.0` noise for integers).
pub fn fmt_num(v: f64) -> String {
    if v.is_finite() && v == v.trunc() && v.abs() < 1e15 {
        format!("{v:.0}")
    } else {
        format!("{v}")
    }
}
