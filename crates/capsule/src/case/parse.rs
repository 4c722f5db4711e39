//! Reading a case: the user's table merged over the embedded default, with every key
//! checked against the default's (unknown keys and wrong types named with their
//! section).

use super::{Case, CaseError, DEFAULT_CASE};
use std::sync::OnceLock;

pub(super) fn default_value() -> &'static toml::Table {
    static D: OnceLock<toml::Table> = OnceLock::new();
    D.get_or_init(|| {
        DEFAULT_CASE
            .parse::<toml::Table>()
            .expect("embedded default case parses")
    })
}

pub(super) fn defaults() -> &'static Case {
    static D: OnceLock<Case> = OnceLock::new();
    D.get_or_init(|| {
        toml::Value::Table(default_value().clone())
            .try_into()
            .expect("embedded default case is complete")
    })
}

/// Deep merge: keys of `over` replace those of `base`; tables merge recursively.
/// Keys unknown to the default survive, so that deserialisation rejects them.
pub fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// What a TOML value is, in words for error messages.
pub(super) fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "true or false",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// Checks every key of `user` against the default case: known (naming its section when
/// not), and of the default's type (a number where the default is one; an integer is a
/// number), so that an error names the key and what it should be instead of a
/// deserialiser's type name. Optional keys absent from the default pass through (serde
/// checks them).
pub(super) fn check_keys(
    user: &toml::Table,
    default: &toml::Table,
    path: &str,
) -> Result<(), CaseError> {
    for (k, v) in user {
        let key = if path.is_empty() {
            k.clone()
        } else {
            format!("{path}.{k}")
        };
        let Some(d) = default.get(k) else {
            let known: Vec<&str> = default.keys().map(String::as_str).collect();
            let section = if path.is_empty() {
                "at the top level".to_string()
            } else {
                format!("in [{path}]")
            };
            // optional keys of known sections are not in the default file
            if path.is_empty() || !OPTIONAL_KEYS.contains(&key.as_str()) {
                return Err(CaseError::Parse(format!(
                    "unknown key `{k}` {section}; known: {}",
                    known.join(", ")
                )));
            }
            continue;
        };
        let fits = match (d, v) {
            (toml::Value::Table(dt), toml::Value::Table(ut)) => {
                check_keys(ut, dt, &key)?;
                true
            }
            (toml::Value::Float(_), toml::Value::Float(_) | toml::Value::Integer(_)) => true,
            (toml::Value::Integer(_), toml::Value::Integer(_)) => true,
            (toml::Value::String(_), toml::Value::String(_)) => true,
            (toml::Value::Boolean(_), toml::Value::Boolean(_)) => true,
            (toml::Value::Array(_), toml::Value::Array(_)) => true,
            _ => false,
        };
        if !fits {
            let example = match d {
                toml::Value::Table(_) => format!("a section [{key}]"),
                other => format!("{key} = {other}"),
            };
            return Err(CaseError::Parse(format!(
                "{key} = {v}: must be {} (as in the default case: {example})",
                kind(d)
            )));
        }
    }
    Ok(())
}

/// Keys a case may give that the default file leaves out (they are optional).
pub(super) const OPTIONAL_KEYS: [&str; 5] = [
    "capsule.magnet_mass",
    "drive.calibrate_to",
    "fluid.reduced.added_mass_coefficient",
    "fluid.reduced.shear_coefficient",
    "fluid.reduced.blockage_coefficient",
];
