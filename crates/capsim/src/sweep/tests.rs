//! Tests of sweep planning, running and plots.

use super::*;

#[test]
fn builtin_scenarios_parse_with_the_paper_case_counts() {
    let counts = [15, 25, 5];
    for ((name, text), n) in SCENARIOS.iter().zip(counts) {
        let sf = parse(text, name).unwrap();
        let ax = axes(&sf).unwrap();
        let total: usize = ax.iter().map(|a| a.values.len()).product();
        assert_eq!(total, n, "{name}");
        base_case(&sf, Path::new(".")).unwrap();
    }
}

/// Issue 16: four axes of 100 values aborted on memory after 26 s; the size is now
/// checked first, and the error gives the product (on the CFD the limit is lower).
#[test]
fn a_sweep_too_large_is_refused_before_it_runs() {
    let axis = |key: &str, n: usize, lo: f64, step: f64| {
        let v: Vec<String> = (0..n)
            .map(|i| format!("{}", lo + step * i as f64))
            .collect();
        format!("[[axis]]\nkey = \"{key}\"\nvalues = [{}]\n", v.join(", "))
    };
    let text = format!(
        "name = \"big\"\n{}{}{}{}",
        axis("drive.frequency", 100, 10.0, 0.4),
        axis("drive.duty", 100, 0.2, 0.006),
        axis("fluid.viscosity", 100, 0.1, 0.004),
        axis("spring.stiffness", 100, 50.0, 1.0)
    );
    let sf = parse(&text, "big").unwrap();
    let out = std::env::temp_dir().join(format!("capsim-big-{}", std::process::id()));
    let t = std::time::Instant::now();
    let Err(e) = run_sweep(&sf, Path::new("."), &out, &[]) else {
        panic!("a sweep of 1e8 cases ran");
    };
    let e = e.to_string();
    assert!(e.contains("100 x 100 x 100 x 100 = 100000000 cases"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 5.0);
    assert!(!out.join("big").exists());
    // 300 cases are fine on the reduced model, too many on the CFD
    let text = format!(
        "name = \"mid\"\n{}{}",
        axis("drive.frequency", 30, 10.0, 1.0),
        axis("drive.duty", 10, 0.2, 0.05)
    );
    let sf = parse(&text, "mid").unwrap();
    let cfd = [("fluid.model".to_string(), toml::Value::String("cfd".into()))];
    let Err(e) = run_sweep(&sf, Path::new("."), &out, &cfd) else {
        panic!("300 CFD cases ran");
    };
    let e = e.to_string();
    assert!(e.contains("30 x 10 = 300 cases; at most 200"), "{e}");
}

#[test]
fn one_failing_case_does_not_stop_the_others() {
    let text = r#"
        name = "t"
        [base]
        time = { actuation = 0.05 }
        [[axis]]
        key = "drive.duty"
        values = [0.5, 1.7]
        [[plot]]
        kind = "final"
        quantity = "displacement"
        x = "drive.duty"
    "#;
    let sf = parse(text, "test").unwrap();
    let out = std::env::temp_dir().join(format!("capsim-sweep-{}", std::process::id()));
    let pts = run_sweep(&sf, Path::new("."), &out, &[]).unwrap();
    assert!(pts[0].result.is_ok());
    // the finished case is on disk by itself (index per axis), the failed one not
    assert!(out.join("t/cases/case_0.json").exists());
    assert!(!out.join("t/cases/case_1.json").exists());
    // with the case's own run time (the 45-case CFD study's tables report it)
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("t/cases/case_0.json")).unwrap())
            .unwrap();
    assert!(
        json["wall_seconds"].as_f64().is_some_and(|w| w > 0.0),
        "{json}"
    );
    let e = pts[1].result.as_ref().unwrap_err();
    assert!(e.contains("drive.duty"), "{e}");
    let table = std::fs::read_to_string(out.join("t/table.csv")).unwrap();
    assert_eq!(table.lines().count(), 3);
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn set_values_change_the_base_case_but_not_an_axis() {
    let text = r#"
        name = "s"
        [base]
        time = { actuation = 0.02 }
        [[axis]]
        key = "drive.duty"
        values = [0.5]
        [[plot]]
        kind = "final"
        quantity = "displacement"
        x = "drive.duty"
    "#;
    let sf = parse(text, "test").unwrap();
    let out = std::env::temp_dir().join(format!("capsim-sweep-set-{}", std::process::id()));
    let clash = [("drive.duty".to_string(), toml::Value::Float(0.7))];
    let e = run_sweep(&sf, Path::new("."), &out, &clash).err().unwrap();
    assert!(e.to_string().contains("drive.duty"), "{e}");
    let set = [("drive.frequency".to_string(), toml::Value::Float(20.0))];
    let pts = run_sweep(&sf, Path::new("."), &out, &set).unwrap();
    let s = pts[0].result.as_ref().unwrap();
    assert!(s.impacts_front > 0);
    let bad = [("drive.frequency".to_string(), toml::Value::Float(-1.0))];
    assert!(run_sweep(&sf, Path::new("."), &out, &bad).is_err());
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn plots_and_axes_are_checked_before_anything_runs() {
    let sweep = |axes: &str, plot: &str| {
        format!("name = \"p\"\n[base]\ntime = {{ actuation = 0.02 }}\n{axes}\n[[plot]]\n{plot}\n")
    };
    let axis = "[[axis]]\nkey = \"drive.duty\"\nvalues = [0.5, 0.8]\n";
    let out = std::env::temp_dir().join(format!("capsim-sweep-plan-{}", std::process::id()));
    // a curves plot of a quantity without a time series (it drew the pressure)
    for q in ["mean_speed", "peak_impact", "stick_fraction"] {
        let sf = parse(
            &sweep(axis, &format!("kind = \"curves\"\nquantity = \"{q}\"")),
            "t",
        )
        .unwrap();
        let e = format!(
            "{:#}",
            run_sweep(&sf, Path::new("."), &out, &[]).err().unwrap()
        );
        assert!(e.contains("curves") && e.contains(q), "{e}");
    }
    // an unknown axis, a final plot without x
    let sf = parse(
        &sweep(
            axis,
            "kind = \"final\"\nquantity = \"displacement\"\nx = \"drive.nope\"",
        ),
        "t",
    )
    .unwrap();
    assert!(run_sweep(&sf, Path::new("."), &out, &[]).is_err());
    let sf = parse(
        &sweep(axis, "kind = \"final\"\nquantity = \"displacement\""),
        "t",
    )
    .unwrap();
    assert!(run_sweep(&sf, Path::new("."), &out, &[]).is_err());
    // the same key on two axes
    let two = format!(
        "{axis}[[axis]]\nkeys = [\"drive.frequency\", \"drive.duty\"]\nvalues = [[20.0, 0.3]]\n"
    );
    let sf = parse(
        &sweep(
            &two,
            "kind = \"final\"\nquantity = \"displacement\"\nx = \"drive.frequency\"",
        ),
        "t",
    )
    .unwrap();
    let e = format!(
        "{:#}",
        run_sweep(&sf, Path::new("."), &out, &[]).err().unwrap()
    );
    assert!(e.contains("drive.duty") && e.contains("override"), "{e}");
    // a final plot of the surface pressure draws the surface pressure
    let sf = parse(
        &sweep(
            axis,
            "kind = \"final\"\nquantity = \"surface_pressure\"\nx = \"drive.duty\"",
        ),
        "t",
    )
    .unwrap();
    let axes_ = axes(&sf).unwrap();
    let pts = run_sweep(&sf, Path::new("."), &out, &[]).unwrap();
    let panels = make_plot(&sf, &axes_, &pts, &sf.plot[0]).unwrap();
    for (pt, (_, y)) in pts.iter().zip(&panels[0].series[0].points) {
        let s = pt.result.as_ref().unwrap();
        assert_eq!(*y, s.surface_pressure_max.unwrap());
    }
    assert!(panels[0].ylabel.contains("pressure"));
    // every case failing is an error, not a success
    let bad = "[[axis]]\nkey = \"drive.duty\"\nvalues = [1.5, 2.0]\n";
    let sf = parse(
        &sweep(
            bad,
            "kind = \"final\"\nquantity = \"displacement\"\nx = \"drive.duty\"",
        ),
        "t",
    )
    .unwrap();
    let e = format!(
        "{:#}",
        run_sweep(&sf, Path::new("."), &out, &[]).err().unwrap()
    );
    assert!(e.contains("every case"), "{e}");
    std::fs::remove_dir_all(out).ok();
}
