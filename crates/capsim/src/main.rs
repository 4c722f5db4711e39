//! `capsim`: simulate a magnetically driven vibro-impact capsule robot in a
//! fluid-filled intestine.

/// `println!` for the command's output, through [`put`]: a closed pipe (`capsim check |
/// head -1`) ends the program quietly instead of panicking as `println!` does.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::put(&format!("{}\n", format_args!($($arg)*)))
    };
}

mod bench;
mod cfd;
mod coil;
mod output;
mod plot;
mod plot_fields;
mod runner;
mod sweep;
mod validate;

use anyhow::{bail, Context, Result};
use capsule::case::{Case, DEFAULT_CASE};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "capsim",
    version,
    about = "Vibro-impact capsule robot simulator (SI units)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one case (the embedded paper baseline when no file is given).
    Run {
        /// Case file (TOML).
        case: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Base name of the output files (default: the case file's stem, or "default").
        #[arg(long)]
        name: Option<String>,
        /// Set a case key, as in the file (repeatable): `--set fluid.model=cfd`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Continue a killed run from its checkpoint (the file `<out>/<name>.checkpoint`,
        /// or the folder holding it); the case comes from the checkpoint.
        #[arg(long, value_name = "PATH")]
        resume: Option<PathBuf>,
        /// Stop after the first checkpoint at or after this time (in s), as if killed
        /// (for testing resumption).
        #[arg(long, hide = true)]
        stop_after: Option<f64>,
    },
    /// Write the default case, with every key documented, for editing.
    Init {
        /// Where to write it.
        #[arg(default_value = "case.toml")]
        path: PathBuf,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Validate a case file and print the derived quantities.
    Check {
        /// Case file (TOML; default: the embedded baseline).
        case: Option<PathBuf>,
        /// Set a case key, as in the file (repeatable): `--set fluid.model=cfd`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Print the derived quantities as JSON (SI units, full precision) instead of
        /// the table.
        #[arg(long)]
        json: bool,
    },
    /// Coil force against distance (paper Fig. 3b), compared with the paper's 10.39 mN.
    Coil {
        /// Case file for the coil and magnet (default: the embedded baseline).
        case: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Run a sweep: scenario1, scenario2, scenario3, all, or a sweep TOML file.
    Sweep {
        /// Scenario name or sweep file.
        which: String,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Set a case key, as in the file (repeatable): `--set fluid.model=cfd`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run the validation cases and write the report with its verdicts; exits non-zero
    /// when a target is missed.
    Validate {
        /// Folder of the report (default: a fresh out/validation-YYYYMMDD-HHMMSS).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Regenerate the repository's docs/validation.md and docs/validation/ in place.
        #[arg(long)]
        in_place: bool,
        /// Small versions (as the test suite runs them); says QUICK in the report and
        /// judges only the targets stated for those grids.
        #[arg(long)]
        quick: bool,
        /// Run one flow case only and write OUT/NAME.md (and its plot) instead of the
        /// report: multigrid, throughput, static-drop, contact-angle, rising-bubble,
        /// rising-bubble-2, sloshing, dam-break, embedded-bodies (which includes
        /// confined-cylinder), confined-cylinder, embedded-contact-angle, tube-meniscus,
        /// coupled (which includes capsule-added-mass, eccentric-rod, box-balance,
        /// settling-sphere and towed-capsule), capsule-added-mass, eccentric-rod,
        /// box-balance, settling-sphere or towed-capsule.
        #[arg(long, value_name = "NAME")]
        only: Option<String>,
    },
    /// Time the default run, the scenario-2 sweep (medians of repeats), the capsule CFD
    /// and the flow solver.
    Bench {
        /// Repeats of each measurement.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
        /// Skip the flow-solver (multigrid) benchmark.
        #[arg(long)]
        no_flow: bool,
        /// Only the capsule CFD benchmark (`bench capsule-3d ...` per thread count).
        #[arg(long)]
        capsule: bool,
        /// Coupling intervals (one flow step each) the capsule benchmark times: more
        /// steps, less noise from a shared machine.
        #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=100_000))]
        couplings: u64,
        /// Thread counts of the capsule benchmark, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "1,2", value_parser = clap::value_parser!(u64).range(1..=1024))]
        threads: Vec<u64>,
        /// Set a key of the capsule benchmark's case (repeatable; `fluid.model` is
        /// always `cfd`): `--set fluid.cfd.cell=1e-3` times the 1 mm grid.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// Reads and validates a case file, or the embedded default.
pub fn load_case(path: Option<&Path>) -> Result<Case> {
    match path {
        None => Ok(Case::from_toml(DEFAULT_CASE)?),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("reading case file {}", p.display()))?;
            if text.parse::<toml::Table>().is_ok_and(|t| t.is_empty()) {
                eprintln!(
                    "note: {} sets no keys: this is the embedded baseline (capsim init writes it with every key)",
                    p.display()
                );
            }
            Case::from_toml(&text).with_context(|| format!("in case file {}", p.display()))
        }
    }
}

/// Parses `--set KEY=VALUE` arguments: the value is read as TOML (`30.0`, `true`,
/// `"cfd"`), and as a bare string when it is not TOML (`cfd`).
pub fn parse_sets(sets: &[String]) -> Result<Vec<(String, toml::Value)>> {
    sets.iter()
        .map(|s| {
            let Some((k, v)) = s.split_once('=') else {
                bail!("--set {s}: expected KEY=VALUE, for example --set drive.frequency=20");
            };
            let (k, v) = (k.trim(), v.trim());
            if k.is_empty() {
                bail!("--set {s}: the key is empty");
            }
            let value = format!("v = {v}")
                .parse::<toml::Table>()
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| toml::Value::String(v.to_string()));
            Ok((k.to_string(), value))
        })
        .collect()
}

/// A case from a file (or the default) with `--set` values applied and checked.
pub fn load_case_with(path: Option<&Path>, sets: &[String]) -> Result<Case> {
    let c = load_case(path)?;
    let sets = parse_sets(sets)?;
    if sets.is_empty() {
        return Ok(c);
    }
    c.with_values(&sets).context("in the --set values")
}

/// The checkpoint file `path` names: the file itself, or the only `*.checkpoint` in
/// the folder `path`.
fn checkpoint_file(path: &Path) -> Result<PathBuf> {
    if !path.is_dir() {
        return Ok(path.to_path_buf());
    }
    let found: Vec<PathBuf> = std::fs::read_dir(path)
        .with_context(|| format!("reading {}", path.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "checkpoint"))
        .collect();
    match found.as_slice() {
        [one] => Ok(one.clone()),
        [] => bail!("--resume {}: no *.checkpoint file there", path.display()),
        _ => bail!(
            "--resume {}: {} checkpoints there; name the file",
            path.display(),
            found.len()
        ),
    }
}

/// A progress bar on a terminal, hidden otherwise.
pub fn progress_bar(len: u64, what: &str) -> ProgressBar {
    if std::io::stderr().is_terminal() {
        let pb = ProgressBar::new(len);
        pb.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:40}] {percent}% {elapsed_precise} (ETA {eta_precise})",
            )
            .unwrap()
            .progress_chars("=> "),
        );
        pb.set_message(what.to_string());
        pb
    } else {
        ProgressBar::hidden()
    }
}

/// Writes `s` to standard output as is; a failed write ends the program: silently with
/// success when the reader has gone (a closed pipe), with an error otherwise.
fn put(s: &str) {
    use std::io::Write as _;
    let Err(e) = std::io::stdout().lock().write_all(s.as_bytes()) else {
        return;
    };
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("error: writing to standard output: {e}");
    std::process::exit(1);
}

fn main() {
    output::remove_on_interrupt();
    let cli = Cli::parse();
    // The global pool, before its first use: `sweep --jobs N` sizes it (0: rayon's
    // default, RAYON_NUM_THREADS or the cores), and its threads get the main thread's
    // usual 8 MiB of stack, since the whole command runs on them.
    let mut threads = 0;
    if let Command::Sweep { jobs: Some(j), .. } = cli.command {
        if let Err(e) = check_jobs(j) {
            eprintln!("error: {e:#}");
            std::process::exit(1);
        }
        threads = j;
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .stack_size(8 << 20)
        .build_global()
        .ok();
    // the whole command on a worker of the pool: the solvers' parallel loops then
    // split without a cross-thread hand-off each (see `flow::solve::par::on_workers`)
    if let Err(e) = flow::solve::par::on_workers(|| real_main(cli)) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// `sweep --jobs j`: between 1 and four times the cores here.
fn check_jobs(j: usize) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if j == 0 || j > 4 * cores {
        bail!(
            "--jobs {j}: must be in [1, {}] (4 x the {cores} cores here)",
            4 * cores
        );
    }
    Ok(())
}

fn real_main(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            case,
            out,
            name,
            set,
            resume,
            stop_after,
        } => {
            let (c, name, resume) = match resume {
                None => {
                    let c = load_case_with(case.as_deref(), &set)?;
                    let name = name.unwrap_or_else(|| {
                        case.as_deref()
                            .and_then(|p| p.file_stem())
                            .map(|s| s.to_string_lossy().into_owned())
                            .unwrap_or_else(|| "default".into())
                    });
                    (c, name, None)
                }
                Some(path) => {
                    let file = checkpoint_file(&path)?;
                    let f = runner::CheckpointFile::read(&file)?;
                    let c = Case::from_toml(&f.case).context("the checkpoint's case")?;
                    if case.is_some() || !set.is_empty() {
                        let given = load_case_with(case.as_deref(), &set)?;
                        if given != c {
                            bail!("--resume {}: the case given differs from the checkpoint's (leave out the case file and --set to use the checkpoint's)", file.display());
                        }
                    }
                    if name.as_ref().is_some_and(|n| *n != f.name) {
                        bail!("--resume: the checkpoint is of the run `{}`", f.name);
                    }
                    eprintln!(
                        "resuming `{}` at t = {:.4} s from {}",
                        f.name,
                        f.checkpoint.time(),
                        file.display()
                    );
                    (c, f.name, Some(f.checkpoint))
                }
            };
            output::check_name(&name, "--name")?;
            let pb = progress_bar(1000, "simulating");
            let field_dir = out.join(format!("{name}_fields"));
            let every = (c.fluid.model == capsule::case::FluidKind::Cfd
                && c.fluid.cfd.checkpoint_interval > 0.0)
                .then_some(c.fluid.cfd.checkpoint_interval);
            let ckpt = runner::Checkpointing {
                file: out.join(format!("{name}.checkpoint")),
                name: name.clone(),
                every: every.or(stop_after.map(|_| 0.01)),
                resume,
                stop_after,
            };
            let f = runner::run_case_with_pictures(
                &c,
                &mut |x| pb.set_position((1000.0 * x) as u64),
                &field_dir,
                ckpt,
            )?;
            pb.finish_and_clear();
            let files = runner::write_run(&out, &name, &c, &f)?;
            put(&runner::describe(&f.summary));
            out!("wrote {} in {}", files.join(", "), out.display());
            if let Some(cfd) = &f.cfd {
                let files = runner::write_cfd_pictures(&out, &name, &c, cfd, &field_dir)?;
                if !files.is_empty() {
                    out!("wrote {} in {}", files.join(", "), out.display());
                }
            }
        }
        Command::Init { path, force } => {
            if path.exists() && !force {
                bail!("{} exists; use --force to overwrite", path.display());
            }
            output::write_atomic(&path, DEFAULT_CASE.as_bytes())?;
            out!("wrote {}", path.display());
        }
        Command::Check { case, set, json } => {
            let c = load_case_with(case.as_deref(), &set)?;
            let a = c.assemble_with(&coupling::external)?;
            let what = case
                .as_deref()
                .map_or("the default case".to_string(), |p| p.display().to_string());
            out!("{what}: valid");
            if json {
                let v = serde_json::json!({ "units": "SI (m, kg, s, N, Pa, Hz)", "derived": &a.derived });
                out!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                out!("derived (SI units):");
                put(&output::derived_text(&a.derived));
            }
            if c.fluid.model == capsule::case::FluidKind::Cfd {
                drop(a);
                put(&cfd::describe(&c)?);
            }
        }
        Command::Coil { case, out } => {
            let c = load_case(case.as_deref())?;
            coil::report(&c, &out)?;
        }
        Command::Validate {
            out,
            in_place,
            quick,
            only,
        } => {
            let out = validate::output_dir(out, in_place, quick)?;
            match only {
                Some(name) => validate::run_one(&out, &name, quick)?,
                None => validate::run(&out, quick)?,
            }
        }
        Command::Sweep {
            which,
            out,
            jobs: _, // (sized the global pool in main)
            set,
        } => {
            sweep::command(&which, &out, &parse_sets(&set)?)?;
        }
        Command::Bench {
            repeats,
            no_flow,
            capsule,
            couplings,
            threads,
            set,
        } => {
            if capsule {
                let case = load_case_with(None, &set)?;
                for &n in &threads {
                    out!(
                        "{}",
                        bench::capsule_bench(&case, n as usize, couplings as usize)?
                    );
                }
                for threads in [1, 2] {
                    out!("{}", bench::triad_bench(threads)?);
                }
            } else {
                bench::run(repeats.max(1), !no_flow)?
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_values_parse_as_toml_or_as_bare_strings() {
        let s = parse_sets(&[
            "drive.frequency=20".into(),
            "fluid.model=cfd".into(),
            "fluid.cfd.pictures=[0.0, 0.5]".into(),
            " output.csv = false ".into(),
        ])
        .unwrap();
        assert_eq!(s[0], ("drive.frequency".into(), toml::Value::Integer(20)));
        assert_eq!(s[1].1, toml::Value::String("cfd".into()));
        assert!(s[2].1.as_array().is_some_and(|a| a.len() == 2));
        assert_eq!(s[3], ("output.csv".into(), toml::Value::Boolean(false)));
        assert!(parse_sets(&["nokey".into()]).is_err());
        assert!(parse_sets(&["=3".into()]).is_err());
        // an integer where a float is expected, a bad value and an unknown key
        let c = load_case_with(None, &["drive.frequency=20".into()]).unwrap();
        assert_eq!(c.drive.frequency, 20.0);
        let e = format!(
            "{:#}",
            load_case_with(None, &["drive.duty=2".into()]).unwrap_err()
        );
        assert!(e.contains("drive.duty"), "{e}");
        assert!(load_case_with(None, &["drive.nope=1".into()]).is_err());
        // keys that depend on each other change together
        let c = load_case_with(
            None,
            &[
                "fluid.model=cfd".into(),
                "fluid.cfd.cell=2e-3".into(),
                "fluid.cfd.clearance=2e-3".into(),
            ],
        )
        .unwrap();
        assert_eq!(c.fluid.cfd.clearance, 2e-3);
    }

    #[test]
    fn output_csv_false_writes_no_csv_and_says_so() {
        let c = load_case_with(
            None,
            &[
                "output.csv=false".into(),
                "time.actuation=0.02".into(),
                "time.settle=0.01".into(),
            ],
        )
        .unwrap();
        let dir = std::env::temp_dir().join(format!("capsim-nocsv-{}", std::process::id()));
        let f = runner::run_case(&c, &mut |_| {}).unwrap();
        let files = runner::write_run(&dir, "r", &c, &f).unwrap();
        assert!(!dir.join("r.csv").exists());
        assert!(!files.iter().any(|f| f.ends_with(".csv")), "{files:?}");
        assert!(files.contains(&"r.json".to_string()) && dir.join("r.json").exists());
        std::fs::remove_dir_all(dir).ok();
    }
}
