//! Bad case input never panics (issue 16): every numeric key of the case fed extreme
//! values (a table of several hundred cases), and random case files (proptest, bounded;
//! `PROPTEST_CASES=100000 cargo test --release -p capsule --test case_fuzz` runs it
//! longer). Each refused value's error names its key; each accepted one assembles and
//! runs a few milliseconds to a clean result or a clean error.

use capsule::case::Case;
use proptest::prelude::*;

/// Every numeric leaf of the default case, as (dotted key, value).
fn numeric_keys() -> Vec<(String, f64)> {
    Case::default().numeric_keys()
}

/// A short run of an accepted case: Ok or a clean error, never a panic.
fn short_run(c: &Case) {
    let c = c
        .with_values(&[
            ("time.settle".into(), toml::Value::Float(0.005)),
            ("time.actuation".into(), toml::Value::Float(0.01)),
        ])
        .unwrap_or_else(|_| c.clone());
    if c.fluid.model == capsule::case::FluidKind::Cfd {
        return; // the CFD needs the coupling crate; its keys are checked in cfd_spec.rs
    }
    let _ = c.simulate(&mut |_| {});
}

#[test]
fn extreme_values_of_every_key_are_refused_by_name_or_run_cleanly() {
    let keys = numeric_keys();
    assert!(keys.len() > 50, "{} keys", keys.len());
    let extremes = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1e300,
        1e300,
        0.0,
        -1.0,
        1e-300,
    ];
    let mut cases = 0;
    let mut accepted = 0;
    let mut unnamed: Vec<String> = Vec::new();
    for (key, default) in &keys {
        for &x in extremes
            .iter()
            .chain([*default * 1e3, *default * 1e-3].iter())
        {
            cases += 1;
            // (a float for an integer key must be refused by name too)
            match Case::default().with_value(key, toml::Value::Float(x)) {
                Err(e) => {
                    let msg = e.to_string();
                    let leaf = key.rsplit('.').next().unwrap();
                    if !msg.contains(leaf) {
                        unnamed.push(format!("{key} = {x:e}: {msg}"));
                    }
                }
                Ok(c) => {
                    accepted += 1;
                    if let Err(e) = c.assemble() {
                        assert!(!e.to_string().is_empty());
                    } else {
                        let t = std::time::Instant::now();
                        short_run(&c);
                        if t.elapsed().as_secs_f64() > 0.2 {
                            eprintln!("SLOW {key} = {x}: {:.2} s", t.elapsed().as_secs_f64());
                        }
                    }
                }
            }
        }
    }
    assert!(
        unnamed.is_empty(),
        "errors that do not name their key:\n{}",
        unnamed.join("\n")
    );
    assert!(cases >= 500, "{cases} cases");
    // the defaults scaled stay mostly acceptable: the table exercises runs too
    assert!(accepted > 0);
}

/// A random case file: sections and keys from the real ones and some others, values of
/// every TOML kind.
fn case_text() -> impl Strategy<Value = String> {
    let keys: Vec<String> = numeric_keys().into_iter().map(|(k, _)| k).collect();
    let key = prop_oneof![
        4 => proptest::sample::select(keys),
        1 => "[a-z_]{1,12}(\\.[a-z_]{1,12}){0,2}",
    ];
    let value = prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:e}")),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        any::<i64>().prop_map(|i| i.to_string()),
        any::<bool>().prop_map(|b| b.to_string()),
        "[a-z0-9 ]{0,8}".prop_map(|s| format!("\"{s}\"")),
        proptest::collection::vec(any::<f64>(), 0..4).prop_map(|v| format!(
            "[{}]",
            v.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    ];
    proptest::collection::vec((key, value), 0..6).prop_map(|kv| {
        kv.into_iter()
            .map(|(k, v)| match k.rsplit_once('.') {
                Some((sec, leaf)) => format!("[{sec}]\n{leaf} = {v}\n"),
                None => format!("{k} = {v}\n"),
            })
            .collect()
    })
}

proptest! {
    // 300 cases unless PROPTEST_CASES says otherwise
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(300)
    ))]
    #[test]
    fn random_case_files_never_panic(text in case_text()) {
        match Case::from_toml(&text) {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(c) => {
                if c.assemble().is_ok() {
                    short_run(&c);
                }
            }
        }
    }
}

/// A case too stiff to finish (a magnet of a picogram on its spring: ~1e-9 s steps)
/// stops with a clear error instead of running for hours.
#[test]
fn a_case_too_stiff_to_finish_stops_with_a_clear_error() {
    let c = Case::default()
        .with_values(&[
            ("capsule.magnet_mass".into(), toml::Value::Float(1e-12)),
            ("time.actuation".into(), toml::Value::Float(0.2)),
        ])
        .unwrap();
    let t = std::time::Instant::now();
    let Err(e) = c.simulate(&mut |_| {}) else {
        panic!("a picogram magnet ran to the end");
    };
    assert!(e.to_string().contains("too stiff"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 30.0);
}
