//! Tests of case reading, validation and assembly.

use super::*;

#[test]
fn default_case_is_valid_and_round_trips() {
    let c = Case::default();
    c.validate().unwrap();
    let again = Case::from_toml(&c.to_toml()).unwrap();
    assert_eq!(c, again);
    // An empty file is the default.
    assert_eq!(Case::from_toml("").unwrap(), c);
}

/// Issue 16: a calibration the coil cannot meet, and a film far below any real
/// one (1e-300 m passed `check` and then failed the run with a non-finite state).
#[test]
fn impossible_calibration_and_vanishing_films_are_refused_up_front() {
    let e = Case::from_toml(
        "[drive]\nmode = \"coil_fixed\"\ncalibrate_to = 0.01039\n[coil]\ncurrent = 0.0\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("drive.calibrate_to") && e.contains("coil.current = 0"),
        "{e}"
    );
    let e = Case::from_toml("[fluid.reduced]\nfilm_thickness = 1e-300\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fluid.reduced.film_thickness") && e.contains("1e-300"),
        "{e}"
    );
    // the smallest film allowed runs to a finite state
    let c = Case::from_toml("[fluid.reduced]\nfilm_thickness = 1e-7\n[time]\nactuation = 0.05\n")
        .unwrap();
    let (out, _, _) = c.simulate(&mut |_| {}).unwrap();
    assert!((out.x_end - out.x_start).is_finite());
}

#[test]
fn unknown_keys_are_rejected() {
    let e = Case::from_toml("[drive]\nfrequncy = 20.0\n").unwrap_err();
    assert!(e.to_string().contains("frequncy"), "{e}");
    let e = Case::from_toml("[drivee]\n").unwrap_err();
    assert!(e.to_string().contains("drivee"), "{e}");
}

#[test]
fn range_errors_name_key_value_and_range() {
    let e = Case::from_toml("[drive]\nduty = 1.5\n").unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("drive.duty") && s.contains("1.5") && s.contains("(0, 1]"),
        "{s}"
    );
    let e = Case::from_toml("[fluid]\nviscosity = -1.0\n").unwrap_err();
    assert!(e.to_string().contains("fluid.viscosity"));
}

#[test]
fn with_value_sets_nested_keys() {
    let c = Case::default()
        .with_value("drive.frequency", toml::Value::Float(20.0))
        .unwrap();
    assert_eq!(c.drive.frequency, 20.0);
    assert!(Case::default()
        .with_value("drive.nope", toml::Value::Float(1.0))
        .is_err());
    assert!(Case::default()
        .with_value("drive.duty", toml::Value::Float(2.0))
        .is_err());
}

#[test]
fn type_errors_name_the_key_and_unknown_keys_their_section() {
    let e = Case::from_toml("[drive]\nfrequency = \"30\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("drive.frequency") && e.contains("must be a number"),
        "{e}"
    );
    assert!(!e.contains("f64"), "{e}");
    let e = Case::from_toml("drive = 3\n").unwrap_err().to_string();
    assert!(
        e.contains("section [drive]") && !e.contains("DriveSpec"),
        "{e}"
    );
    let e = Case::from_toml("[fluid.cfd]\ncel = 1\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`cel`") && e.contains("[fluid.cfd]"), "{e}");
    // an unused [fluid.cfd] (reduced model) is still range-checked
    for bad in ["cell = nan", "film = -1.0", "coupling_interval = inf"] {
        let e = Case::from_toml(&format!("[fluid.cfd]\n{bad}\n"))
            .unwrap_err()
            .to_string();
        let key = bad.split(' ').next().unwrap();
        assert!(e.contains(&format!("fluid.cfd.{key}")), "{bad}: {e}");
    }
    let e = Case::default()
        .with_value("drive.frequency", toml::Value::String("30".into()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("drive.frequency") && e.contains("must be a number"),
        "{e}"
    );
    // an integer is a number; optional keys pass
    Case::from_toml("[drive]\nfrequency = 30\n").unwrap();
    Case::from_toml("[capsule]\nmagnet_mass = 0.001\n").unwrap();
}

#[test]
fn runs_too_large_to_hold_are_refused_before_they_start() {
    let e = Case::from_toml("[time]\nactuation = 1000.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("output.interval") && e.contains("MB"), "{e}");
    let e = Case::from_toml("[output]\ninterval = 1e-7\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("raise output.interval"), "{e}");
    Case::from_toml("[time]\nactuation = 100.0\n[output]\ninterval = 1e-3\n").unwrap();
}

#[test]
fn errors_blame_the_key_that_is_wrong_and_print_numbers_readably() {
    let e = Case::from_toml("[wall]\nthickness = nan\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("wall.thickness") && !e.contains("NaN,"),
        "{e}"
    );
    let e = Case::from_toml("[capsule]\nlength = 1e-300\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("capsule.length") && e.contains("1e-300"),
        "{e}"
    );
    let e = Case::from_toml("[drive]\nfrequency = 1e300\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("1e300") && e.len() < 120, "{e}");
}

#[test]
fn restitution_damping_gives_restitution() {
    // Free contact oscillation: separation after half a damped period; the speed
    // ratio is exp(-zeta pi / sqrt(1 - zeta^2)).
    let (k, m, e) = (1e5, 1e-3, 0.5);
    let c = restitution_damping(e, k, m);
    let zeta = c / (2.0 * (k * m).sqrt());
    let ratio = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    assert!((ratio - e).abs() < 1e-12);
}
