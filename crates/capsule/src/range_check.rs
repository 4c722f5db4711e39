//! Case errors and the range check every case value passes: the error names the key,
//! the value and the allowed range (numbers printed as a person reads them).

/// A rejected case value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// The file is not valid TOML or has unknown keys / wrong types.
    #[error("case file: {0}")]
    Parse(String),
    /// A value outside its allowed range.
    #[error("{key} = {value}: must be {allowed}")]
    Range {
        /// Dotted key.
        key: String,
        /// Value given.
        value: String,
        /// Allowed range, in words.
        allowed: String,
    },
    /// The combination of values is inconsistent.
    #[error("{0}")]
    Inconsistent(String),
}

/// Ok if `v` is finite and in (lo, hi] (`lo_open`) or [lo, hi]; else the error names
/// `key`, the value and the range with its `unit`.
pub(crate) fn check(
    key: &str,
    v: f64,
    lo: f64,
    hi: f64,
    lo_open: bool,
    unit: &str,
) -> Result<(), CaseError> {
    let ok = v.is_finite() && (if lo_open { v > lo } else { v >= lo }) && v <= hi;
    if ok {
        Ok(())
    } else {
        let lb = if lo_open { "(" } else { "[" };
        Err(CaseError::Range {
            key: key.into(),
            value: number(v),
            allowed: format!("in {lb}{}, {}] {unit}", number(lo), number(hi))
                .trim_end()
                .to_string(),
        })
    }
}

/// A number as a person reads it: plain in [1e-4, 1e6), else with an exponent (1e300
/// is not 301 digits).
pub(crate) fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
