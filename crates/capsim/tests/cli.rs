//! The command line as a user meets it: bad input fails cleanly, runs write complete
//! files and nothing half-written.

use std::path::PathBuf;
use std::process::Command;

fn capsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_capsim"))
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("capsim-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn bad_value_names_key_value_and_range() {
    let d = tmpdir("bad");
    let f = d.join("bad.toml");
    std::fs::write(&f, "[drive]\nduty = 1.5\n").unwrap();
    let o = capsim().arg("check").arg(&f).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("drive.duty = 1.5") && err.contains("(0, 1]"),
        "{err}"
    );
    // A run of a bad case writes nothing.
    let o = capsim()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(!d.join("out").exists());
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn unknown_key_is_rejected() {
    let d = tmpdir("unknown");
    let f = d.join("u.toml");
    std::fs::write(&f, "[fluid]\nviscosty = 0.2\n").unwrap();
    let o = capsim().arg("check").arg(&f).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("viscosty"));
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn init_then_run_writes_complete_outputs() {
    let d = tmpdir("run");
    let f = d.join("case.toml");
    let o = capsim().arg("init").arg(&f).output().unwrap();
    assert!(o.status.success());
    // init refuses to overwrite
    assert!(!capsim()
        .arg("init")
        .arg(&f)
        .output()
        .unwrap()
        .status
        .success());
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace("actuation = 1.0", "actuation = 0.2");
    std::fs::write(&f, text).unwrap();
    let out = d.join("out");
    let o = capsim()
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("Reynolds") && stdout.contains("regime"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("case.json")).unwrap()).unwrap();
    assert!(json["summary"]["displacement"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(out.join("case.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 3001,
        "0.3 s at 1e-4 s plus the header"
    );
    assert!(std::fs::metadata(out.join("case.png")).unwrap().len() > 1000);
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn unknown_scenario_is_an_error() {
    let o = capsim().args(["sweep", "scenario9"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("scenario1"));
}

#[test]
fn unknown_validation_case_lists_the_allowed_ones() {
    let dir = tmpdir("only");
    let o = capsim()
        .args(["validate", "--only", "static-dorp", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("static-dorp") && err.contains("rising-bubble"),
        "{err}"
    );
}

#[test]
fn validate_writes_a_fresh_folder_says_quick_and_never_overwrites_docs_when_quick() {
    let dir = tmpdir("validate");
    // default output: a fresh out/validation-* folder under the working directory
    let o = capsim()
        .current_dir(&dir)
        .args(["validate", "--only", "static-drop", "--quick"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("QUICK"), "{err}");
    let made: Vec<_> = std::fs::read_dir(dir.join("out"))
        .unwrap()
        .flatten()
        .collect();
    assert_eq!(made.len(), 1);
    let name = made[0].file_name().to_string_lossy().to_string();
    assert!(name.starts_with("validation-"), "{name}");
    let md = std::fs::read_to_string(made[0].path().join("static-drop.md")).unwrap();
    assert!(md.contains("Targets and verdicts") && md.contains("not judged (quick)"));
    // a quick run may not regenerate the report in place
    std::fs::create_dir_all(dir.join("docs")).unwrap();
    let o = capsim()
        .current_dir(&dir)
        .args(["validate", "--in-place", "--quick"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--in-place"));
    assert!(std::fs::read_dir(dir.join("docs"))
        .unwrap()
        .next()
        .is_none());
}

#[test]
fn jobs_and_names_are_bounded() {
    for jobs in ["0", "100000"] {
        let o = capsim()
            .args(["sweep", "scenario3", "--jobs", jobs])
            .output()
            .unwrap();
        assert!(!o.status.success(), "--jobs {jobs} accepted");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--jobs"));
    }
    let dir = tmpdir("names");
    for name in ["../../escape", "/tmp/abs", ""] {
        let o = capsim()
            .args(["run", "--name", name, "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(!o.status.success(), "--name {name:?} accepted");
        assert!(String::from_utf8_lossy(&o.stderr).contains("inside --out"));
    }
    assert!(!dir.join("../../escape.json").exists());
}

#[test]
fn set_overrides_a_key_and_rejects_a_bad_one() {
    let dir = tmpdir("set");
    let o = capsim()
        .args([
            "run",
            "--set",
            "time.actuation=0.02",
            "--set",
            "output.png=false",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json = std::fs::read_to_string(dir.join("default.json")).unwrap();
    assert!(json.contains("\"actuation\": 0.02"), "{json}");
    let o = capsim()
        .args([
            "check",
            "--set",
            "fluid.cfd.cell=1.0",
            "--set",
            "fluid.model=cfd",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("fluid.cfd.cell"));
}

#[test]
fn a_killed_cfd_run_resumes_to_the_same_bits() {
    let sets = [
        "fluid.model=cfd",
        "fluid.cfd.cell=2e-3",
        "fluid.cfd.clearance=2e-3",
        "fluid.cfd.length=0.05",
        "fluid.cfd.pictures=[]",
        "fluid.cfd.checkpoint_interval=0.005",
        "time.settle=0.005",
        "time.actuation=0.02",
        "output.png=false",
    ];
    let run = |dir: &std::path::Path, extra: &[&str]| {
        let mut c = capsim();
        c.arg("run");
        for s in sets {
            c.args(["--set", s]);
        }
        c.args(extra).arg("--out").arg(dir).output().unwrap()
    };
    let whole = tmpdir("ckpt-whole");
    let o = run(&whole, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // a finished run leaves no checkpoint behind
    assert!(!whole.join("default.checkpoint").exists());
    let killed = tmpdir("ckpt-killed");
    let o = run(&killed, &["--stop-after", "0.015"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("stopped after the checkpoint"));
    assert!(killed.join("default.checkpoint").exists());
    assert!(!killed.join("default.csv").exists());
    // a checkpoint of another layout version (its first 4 bytes, little-endian) is
    // refused with the version in the message, not misread
    let mut bytes = std::fs::read(killed.join("default.checkpoint")).unwrap();
    let version = u32::from_le_bytes(bytes[..4].try_into().unwrap());
    bytes[..4].copy_from_slice(&(version - 1).to_le_bytes());
    // (and cut short, as an older layout that would not deserialise)
    bytes.truncate(bytes.len() / 2);
    let old = tmpdir("resume-old-version");
    std::fs::write(old.join("default.checkpoint"), &bytes).unwrap();
    let o = capsim()
        .args(["run", "--resume"])
        .arg(old.join("default.checkpoint"))
        .arg("--out")
        .arg(&old)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("checkpoint version {}", version - 1)),
        "{err}"
    );
    // the case comes from the checkpoint
    let o = capsim()
        .args(["run", "--resume"])
        .arg(&killed)
        .arg("--out")
        .arg(&killed)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("resuming"));
    let a = std::fs::read(whole.join("default.csv")).unwrap();
    let b = std::fs::read(killed.join("default.csv")).unwrap();
    assert!(a == b, "the resumed run's time series differs");
    // a different case is refused
    let o = capsim()
        .args(["run", "--set", "drive.frequency=20", "--resume"])
        .arg(whole.join("nothing.checkpoint"))
        .output()
        .unwrap();
    assert!(!o.status.success());
}

#[test]
fn an_interrupted_sweep_leaves_no_temporary_files() {
    let dir = tmpdir("sigint");
    let mut child = capsim()
        .args(["sweep", "all", "--out"])
        .arg(&dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let _ = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().unwrap();
    if status.success() {
        // finished before the signal on a fast machine: nothing to check
        return;
    }
    assert_eq!(status.code(), Some(130), "{status:?}");
    fn walk(d: &std::path::Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else {
                out.push(p.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    let mut files = Vec::new();
    walk(&dir, &mut files);
    assert!(!files.iter().any(|f| f.contains(".tmp")), "{files:?}");
}

#[test]
fn an_empty_case_file_says_it_is_the_baseline() {
    let dir = tmpdir("empty");
    let f = dir.join("empty.toml");
    std::fs::write(&f, "# nothing\n").unwrap();
    let o = capsim().arg("check").arg(&f).output().unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("embedded baseline"));
}

#[test]
fn a_run_beyond_the_tube_says_so() {
    let dir = tmpdir("far");
    let o = capsim()
        .args([
            "run",
            "--set",
            "tube.length=0.001",
            "--set",
            "output.png=false",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("beyond the tube's length"), "{text}");
    let json = std::fs::read_to_string(dir.join("default.json")).unwrap();
    assert!(json.contains("beyond the tube"), "{json}");
}

/// Issue 16: at zero gravity there is no Coulomb limit, and without liquid no surface
/// pressure; the text says so (no "inf x the Coulomb limit") and the sweep table leaves
/// those cells empty (no `inf`, no `NaN`).
#[test]
fn undefined_ratios_and_pressures_are_said_and_left_empty() {
    let dir = tmpdir("undefined");
    let o = capsim()
        .args([
            "run",
            "--set",
            "fluid.gravity=0",
            "--set",
            "time.actuation=0.05",
            "--set",
            "output.png=false",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("no Coulomb limit"), "{text}");
    assert!(!text.contains("inf x"), "{text}");
    let sweep = dir.join("g.toml");
    std::fs::write(
        &sweep,
        "name = \"g\"\n[base.time]\nactuation = 0.05\n[[axis]]\nkey = \"fluid.gravity\"\nvalues = [0.0, 9.81]\n[[axis]]\nkey = \"fluid.coverage\"\nvalues = [0.0, 0.5]\n",
    )
    .unwrap();
    let o = capsim()
        .arg("sweep")
        .arg(&sweep)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = std::fs::read_to_string(dir.join("g").join("table.csv")).unwrap();
    assert!(!table.contains("inf") && !table.contains("NaN"), "{table}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue 16: `check` printed raw 16-digit JSON without units; now a table with units,
/// the JSON (with its units named) behind `--json`.
#[test]
fn check_prints_units_and_json_on_request() {
    let o = capsim().arg("check").output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("normal load on the wall") && text.contains(" N\n"),
        "{text}"
    );
    assert!(
        text.contains("Hz") && !text.contains("0.0030527711728558365"),
        "{text}"
    );
    let o = capsim().args(["check", "--json"]).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    let json = &text[text.find('{').unwrap()..];
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    assert!(v["units"].as_str().unwrap().starts_with("SI"));
    assert!(v["derived"]["normal_load"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_closed_standard_output_is_no_panic() {
    // `capsim check | head -1`: the reader goes away before capsim writes; the
    // write's broken pipe must end the program quietly, not panic.
    for _ in 0..3 {
        let mut child = capsim()
            .arg("check")
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(o.status.success(), "status {:?}: {err}", o.status);
    }
    // `capsim check ... | head -1` proper: the reader takes the first line and goes;
    // the CFD check then sets up and times its grid for a while before it writes the
    // rest, so that later write surely meets the closed pipe (every write of the
    // command's output must take the guarded path)
    for _ in 0..2 {
        use std::io::BufRead as _;
        let mut child = capsim()
            .args(["check", "--set", "fluid.model=cfd"])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut first = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut first)
            .unwrap();
        assert!(first.contains("valid"), "{first}");
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(o.status.success(), "status {:?}: {err}", o.status);
    }
}
