//! `[fluid.cfd]`: defaults valid, bad values refused with their key.

use capsule::case::{Case, FluidKind};

fn cfd(extra: &str) -> Result<Case, capsule::case::CaseError> {
    Case::from_toml(&format!("[fluid]\nmodel = \"cfd\"\n[fluid.cfd]\n{extra}\n"))
}

#[test]
fn the_default_cfd_settings_are_valid_and_bad_ones_name_their_key() {
    let c = cfd("").unwrap();
    assert_eq!(c.fluid.model, FluidKind::Cfd);
    for (text, key) in [
        ("cell = 0.0", "fluid.cfd.cell"),
        ("cell = nan", "fluid.cfd.cell"),
        ("length = 0.01", "fluid.cfd.length"),
        ("clearance = 0.0005", "fluid.cfd.clearance"),
        ("coupling_interval = 0.01", "fluid.cfd.coupling_interval"),
        ("added_mass_every = 0", "fluid.cfd.added_mass_every"),
        ("film = 0.01", "fluid.cfd.film"),
        ("pictures = [0.5, 2.0]", "fluid.cfd.pictures[1]"),
    ] {
        let e = cfd(text).unwrap_err().to_string();
        assert!(e.contains(key), "{text}: {e}");
    }
    let e = cfd("cell = 0.0002\nlength = 0.3\nclearance = 0.001")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cells; at most") || e.contains("cell-steps"),
        "{e}"
    );
    let e = cfd("")
        .unwrap()
        .with_values(&[
            ("time.actuation".into(), toml::Value::Float(300.0)),
            ("output.interval".into(), toml::Value::Float(1e-3)),
            ("fluid.cfd.cell".into(), toml::Value::Float(1e-3)),
        ])
        .unwrap_err()
        .to_string();
    assert!(e.contains("cell-steps"), "{e}");
    assert!(cfd("celll = 1").is_err());
}

#[test]
fn a_cfd_case_needs_the_external_model() {
    let c = cfd("").unwrap();
    let e = c.assemble().err().unwrap().to_string();
    assert!(e.contains("coupling crate"), "{e}");
    // and the reduced model's case does not call the external model
    let r = Case::default();
    assert!(r
        .assemble_with(&|_c: &Case| panic!("not asked for"))
        .is_ok());
}
