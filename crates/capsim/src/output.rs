//! Writing results so that a crash never leaves a half-written file that looks
//! complete: every file is written to a temporary name in the same directory and
//! renamed into place only when complete (rename is atomic on POSIX file systems).

use anyhow::{Context, Result};
use capsule::simulation::Sample;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Temporary files being written now: removed if the write fails (the guard's drop)
/// or the user interrupts the program ([`remove_on_interrupt`]).
static IN_FLIGHT: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// A temporary sibling of a result file, registered while it exists: dropped without
/// [`TempFile::commit`], it removes itself.
pub struct TempFile {
    path: PathBuf,
}

impl TempFile {
    /// The temporary for `target` (`.NAME.tmpPID`, or `.NAME.tmpPID.png` with `png`, as
    /// plotters picks its encoder from the extension).
    pub fn new(target: &Path, png: bool) -> Self {
        let mut path = tmp_path(target);
        if png {
            path = path.with_file_name(format!(
                "{}.png",
                path.file_name().unwrap_or_default().to_string_lossy()
            ));
        }
        IN_FLIGHT
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(path.clone());
        Self { path }
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Renames the finished temporary onto `target`.
    pub fn commit(self, target: &Path) -> Result<()> {
        fs::rename(&self.path, target)
            .with_context(|| format!("renaming {} to {}", self.path.display(), target.display()))
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        // after a commit the file is gone and this does nothing
        fs::remove_file(&self.path).ok();
        IN_FLIGHT
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .retain(|p| p != &self.path);
    }
}

/// On Ctrl-C (SIGINT): removes the temporaries being written, then exits with 130.
pub fn remove_on_interrupt() {
    let _ = ctrlc::set_handler(|| {
        for p in IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner()).iter() {
            fs::remove_file(p).ok();
        }
        eprintln!("interrupted");
        std::process::exit(130);
    });
}

/// Writes `bytes` to `path` atomically; a failed write leaves nothing behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(dir).with_context(|| format!("creating directory {}", dir.display()))?;
    let tmp = TempFile::new(path, false);
    let mut f = fs::File::create(tmp.path())
        .with_context(|| format!("creating {}", tmp.path().display()))?;
    f.write_all(bytes)
        .with_context(|| format!("writing {}", tmp.path().display()))?;
    f.sync_all().ok();
    drop(f);
    tmp.commit(path)
}

/// Checks that `name` (a run's or a sweep's) names a file inside the output folder:
/// not empty, no path separators or `..`, not hidden, printable, at most 100 bytes.
pub fn check_name(name: &str, what: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || "-_.+=@,".contains(c));
    if ok {
        Ok(())
    } else {
        anyhow::bail!(
            "{what} = {name:?}: a name must stay inside --out: 1 to 100 letters, digits or -_.+=@, (no path separators, not starting with a dot)"
        )
    }
}

/// The temporary sibling used while writing `path`.
pub fn tmp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp{}", std::process::id()))
}

/// CSV header of the time series (units in brackets).
pub const CSV_HEADER: &str = "t[s],x_shell[m],v_shell[m/s],x_magnet[m],v_magnet[m/s],f_magnetic[N],f_impact[N],f_spring[N],f_friction[N],f_fluid[N],stuck,p_surface_max[Pa],p_contact[Pa],p_surface_mean[Pa]";

/// A number for a CSV cell in exponent form with `digits` decimals, or an empty cell
/// where it is not defined (NaN, or infinite: the pull over a Coulomb limit of zero).
pub(crate) fn defined_cell(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$e}")
    } else {
        String::new()
    }
}

/// The time series as CSV text. The surface-pressure columns are empty where the fluid
/// model defines no surface pressure.
pub fn samples_csv(samples: &[Sample]) -> String {
    let mut s = String::with_capacity(samples.len() * 160 + 200);
    s.push_str(CSV_HEADER);
    s.push('\n');
    for r in samples {
        use std::fmt::Write as _;
        let _ = writeln!(
            s,
            "{:.7},{:.9e},{:.9e},{:.9e},{:.9e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{},{},{:.6e},{}",
            r.t,
            r.x_shell,
            r.v_shell,
            r.x_magnet,
            r.v_magnet,
            r.f_magnetic,
            r.f_impact,
            r.f_spring,
            r.f_friction,
            r.f_fluid,
            u8::from(r.stuck),
            defined_cell(r.p_surface_max, 6),
            r.p_contact,
            defined_cell(r.p_surface_mean, 6)
        );
    }
    s
}

/// `capsim check`'s derived quantities as lines of "name: value unit" (SI units, four
/// significant digits; "not used by this fluid model" where the model has none).
pub fn derived_text(d: &capsule::case::Derived) -> String {
    let num = |v: f64| -> String {
        if !v.is_finite() {
            return "not used by this fluid model".into();
        }
        if v == 0.0 {
            return "0".into();
        }
        let e = v.abs().log10().floor() as i32;
        if (-3..5).contains(&e) {
            let decimals = (3 - e).max(0) as usize;
            format!("{v:.decimals$}")
        } else {
            format!("{v:.3e}")
        }
    };
    let rows: [(&str, f64, &str); 17] = [
        ("shell mass", d.shell_mass, "kg"),
        ("magnet mass", d.magnet_mass, "kg"),
        ("capsule volume", d.capsule_volume, "m^3"),
        ("submerged volume", d.submerged_volume, "m^3"),
        ("liquid depth", d.liquid_depth, "m"),
        ("buoyancy", d.buoyancy, "N"),
        ("normal load on the wall", d.normal_load, "N"),
        ("Coulomb limit mu_s N", d.friction_limit, "N"),
        ("drive amplitude", d.drive_amplitude, "N"),
        ("magnetisation", d.magnetisation, "A/m"),
        ("mean pull (duty x amplitude)", d.mean_pull, "N"),
        ("added mass", d.added_mass, "kg"),
        ("linear drag", d.linear_drag, "N s/m"),
        ("shear coefficient c_s", d.shear_coefficient, "m"),
        ("blockage coefficient c_b", d.blockage_coefficient, "m"),
        ("added-mass coefficient", d.added_mass_coefficient, ""),
        ("magnet natural frequency", d.magnet_natural_frequency, "Hz"),
    ];
    let mut out = String::new();
    for (name, v, unit) in rows.iter() {
        let text = num(*v);
        let unit = if v.is_finite() { *unit } else { "" };
        out.push_str(format!("  {name:<30} {text} {unit}").trim_end());
        out.push('\n');
    }
    out.push_str(&format!("  {:<30} {}\n", "drive source", d.drive_source));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("capsim-test-{}", std::process::id()));
        let p = dir.join("a.json");
        write_atomic(&p, b"{}").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"{}");
        assert!(!tmp_path(&p).exists());
        fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn names_stay_inside_the_output_folder() {
        for bad in [
            "",
            "../../x",
            "/tmp/x",
            "a/b",
            ".hidden",
            "a\\b",
            "x\ny",
            &"n".repeat(101),
        ] {
            assert!(check_name(bad, "--name").is_err(), "{bad:?} accepted");
        }
        for good in ["default", "run-1", "h1.0_f2e-4", "case=3"] {
            check_name(good, "--name").unwrap();
        }
    }

    #[test]
    fn a_failed_write_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("capsim-atomic-{}", std::process::id()));
        let target = dir.join("occupied");
        fs::create_dir_all(target.join("inner")).unwrap();
        // renaming a file onto a non-empty directory fails after the temporary exists
        assert!(write_atomic(&target, b"x").is_err());
        let left: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(left, vec!["occupied".to_string()], "{left:?}");
        fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn an_undefined_surface_pressure_is_an_empty_cell() {
        let c = capsule::case::Case::default()
            .with_values(&[
                ("fluid.model".into(), toml::Value::String("none".into())),
                ("time.actuation".into(), toml::Value::Float(0.01)),
            ])
            .unwrap();
        let (out, _, _) = c.simulate(&mut |_| {}).unwrap();
        let text = samples_csv(&out.samples);
        assert!(!text.to_lowercase().contains("nan"));
        let row = text.lines().nth(1).unwrap();
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), CSV_HEADER.split(',').count());
        assert_eq!(cells[11], "");
        assert_eq!(cells[13], "");
    }
}
