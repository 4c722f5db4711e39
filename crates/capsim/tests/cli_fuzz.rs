//! Several hundred bad inputs through the command line, as a user or an attacker would
//! write them (issue 16): every numeric key of the case with non-finite, huge, negative
//! and wrongly typed values in a case file for `capsim check`; the accepted ones then
//! run for real; sweep files whose names try to leave `--out`. Judged: no panic (exit
//! code 101) or signal, every error names its key with its section (the dotted key),
//! no file written outside `--out`, no temporary file left behind.

use std::path::{Path, PathBuf};
use std::process::Command;

fn capsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_capsim"))
}

/// A fresh, empty folder for this test.
fn sandbox(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("capsim-fuzz-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file below `d`, as paths relative to it.
fn files_below(d: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(d, d, &mut out);
    out.sort();
    out
}

/// Every numeric leaf of the default case, as a dotted key.
fn numeric_keys() -> Vec<String> {
    capsule::case::Case::default()
        .numeric_keys()
        .into_iter()
        .map(|(k, _)| k)
        .collect()
}

/// The case file setting `key` (dotted) to the TOML text `value`.
fn case_file(key: &str, value: &str) -> String {
    let (section, leaf) = key.rsplit_once('.').expect("every case key has a section");
    format!("[{section}]\n{leaf} = {value}\n")
}

/// Exits cleanly: a status code (no signal) that is not Rust's panic code 101.
fn clean_exit(o: &std::process::Output, what: &str) {
    let code = o.status.code();
    assert!(
        code.is_some() && code != Some(101),
        "{what}: exit {:?}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn hundreds_of_bad_values_fail_by_name_and_leave_no_stray_files() {
    let root = sandbox("values");
    let keys = numeric_keys();
    assert!(keys.len() > 50, "{} keys", keys.len());
    let values = [
        "nan",
        "inf",
        "-inf",
        "-1e300",
        "1e300",
        "-1.0",
        "0.0",
        "\"30\"",
        "[1.0, 2.0]",
        "{ x = 1 }",
    ];
    let (mut cases, mut refused, mut ran) = (0, 0, 0);
    let mut unnamed = Vec::new();
    for (n, key) in keys.iter().enumerate() {
        for (m, v) in values.iter().enumerate() {
            cases += 1;
            let file = root.join(format!("case_{n}_{m}.toml"));
            std::fs::write(&file, case_file(key, v)).unwrap();
            let what = format!("{key} = {v}");
            let o = capsim().arg("check").arg(&file).output().unwrap();
            clean_exit(&o, &format!("check {what}"));
            if !o.status.success() {
                refused += 1;
                let err = String::from_utf8_lossy(&o.stderr);
                if !err.contains(key.as_str()) {
                    unnamed.push(format!("{what}: {err}"));
                }
                continue;
            }
            // accepted: it must also run (briefly) to a clean end, its files in --out
            let out = root.join(format!("out_{n}_{m}"));
            let o = capsim()
                .arg("run")
                .arg(&file)
                .args(["--set", "time.settle=0.005", "--set", "time.actuation=0.02"])
                .arg("--out")
                .arg(&out)
                .output()
                .unwrap();
            clean_exit(&o, &format!("run {what}"));
            ran += 1;
        }
    }
    assert!(cases >= 500, "{cases} cases");
    assert!(
        unnamed.is_empty(),
        "errors without their key:\n{}",
        unnamed.join("\n")
    );
    // every file is a case file we wrote or lies in a run's own --out folder
    for f in files_below(&root) {
        let s = f.to_string_lossy();
        let ours = f.components().count() == 1 && s.starts_with("case_") && s.ends_with(".toml");
        let in_out = s.starts_with("out_") && f.components().count() == 2;
        assert!(ours || in_out, "stray file {s}");
        assert!(!s.contains(".tmp"), "temporary file left: {s}");
    }
    eprintln!("{cases} cases: {refused} refused by name, {ran} accepted and run");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn sweep_names_cannot_leave_out_and_bad_sweeps_fail_before_running() {
    let root = sandbox("sweeps");
    let out = root.join("out");
    let names = [
        "../escape",
        "../../escape",
        "/tmp/capsim-abs-escape",
        "",
        ".",
        "a/b",
        "..",
    ];
    let mut files = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let f = root.join(format!("sweep_{i}.toml"));
        std::fs::write(
            &f,
            format!("name = {name:?}\n[[axis]]\nkey = \"drive.frequency\"\nvalues = [20.0]\n"),
        )
        .unwrap();
        files.push(f);
    }
    // mistakes that must be found before any case runs
    let plan_errors = [
        "name = \"p\"\n[[axis]]\nkey = \"drive.frequency\"\nvalues = [20.0]\n[[plot]]\nkind = \"final\"\nquantity = \"nonsense\"\nx = \"drive.frequency\"\n",
        "name = \"p\"\n[[axis]]\nkey = \"drive.frequency\"\nvalues = [20.0]\n[[axis]]\nkey = \"drive.frequency\"\nvalues = [30.0]\n",
        "name = \"p\"\n[[axis]]\nkey = \"drive.frequncy\"\nvalues = [20.0]\n",
        "name = \"p\"\n[[axis]]\nkey = \"drive.frequency\"\nvalues = []\n",
        "name = \"p\"\n[[axis]]\nkey = \"drive.frequency\"\nvalues = [\"20\"]\n",
    ];
    for (i, text) in plan_errors.iter().enumerate() {
        let f = root.join(format!("plan_{i}.toml"));
        std::fs::write(&f, text).unwrap();
        files.push(f);
    }
    for f in &files {
        let o = capsim()
            .arg("sweep")
            .arg(f)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        clean_exit(&o, &format!("sweep {}", f.display()));
        assert!(
            !o.status.success(),
            "{} accepted:\n{}",
            std::fs::read_to_string(f).unwrap(),
            String::from_utf8_lossy(&o.stdout)
        );
    }
    // nothing ran, so nothing was written: not in --out, not beside it
    for f in files_below(&root) {
        let s = f.to_string_lossy();
        assert!(
            (s.starts_with("sweep_") || s.starts_with("plan_")) && s.ends_with(".toml"),
            "file written by a refused sweep: {s}"
        );
    }
    assert!(!Path::new("/tmp/capsim-abs-escape").exists());
    let _ = std::fs::remove_dir_all(&root);
}
