//! Field output as VTK XML ImageData (`.vti`, one file per instant) listed in a
//! ParaView collection (`.pvd`), written by hand (the format is small) and read back
//! in the tests with the `vtkio` crate.
//!
//! Cell data: pressure, velocity interpolated to cell centres (mean of the two faces),
//! vorticity (z component in 2-D, magnitude in 3-D), and any extra scalar fields.
//! ASCII encoding: larger files, but robust and diff-able; fine for the grid sizes a
//! laptop runs.

use crate::grid::Grid;
use crate::ns::Solver;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// Cell-centred velocity (3 components per cell).
pub fn cell_velocity(s: &Solver) -> Vec<[f64; 3]> {
    let g = s.grid;
    let (nx, ny, nz) = (g.nx, g.ny, g.nz);
    let mut out = vec![[0.0; 3]; g.cells()];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = g.c(i, j, k);
                out[c][0] = 0.5 * (s.vel.x[g.fx(i, j, k)] + s.vel.x[g.fx(i + 1, j, k)]);
                out[c][1] = 0.5 * (s.vel.y[g.fy(i, j, k)] + s.vel.y[g.fy(i, j + 1, k)]);
                if !g.is_2d() {
                    out[c][2] = 0.5 * (s.vel.z[g.fz(i, j, k)] + s.vel.z[g.fz(i, j, k + 1)]);
                }
            }
        }
    }
    out
}

/// Vorticity from cell-centred velocities by central differences (one-sided at the
/// domain edges): omega_z in 2-D, |omega| in 3-D.
pub fn vorticity(g: &Grid, u: &[[f64; 3]]) -> Vec<f64> {
    let d = |c: usize, comp: usize, axis: usize, i: [usize; 3]| -> f64 {
        let n = [g.nx, g.ny, g.nz];
        if n[axis] == 1 {
            return 0.0;
        }
        let mut lo = i;
        let mut hi = i;
        let mut span = 2.0;
        if i[axis] == 0 {
            span = 1.0;
        } else {
            lo[axis] -= 1;
        }
        if i[axis] + 1 == n[axis] {
            span -= 1.0;
        } else {
            hi[axis] += 1;
        }
        let _ = c;
        (u[g.c(hi[0], hi[1], hi[2])][comp] - u[g.c(lo[0], lo[1], lo[2])][comp]) / (span * g.h)
    };
    let mut w = vec![0.0; g.cells()];
    for k in 0..g.nz {
        for j in 0..g.ny {
            for i in 0..g.nx {
                let c = g.c(i, j, k);
                let ii = [i, j, k];
                let wz = d(c, 1, 0, ii) - d(c, 0, 1, ii);
                w[c] = if g.is_2d() {
                    wz
                } else {
                    let wx = d(c, 2, 1, ii) - d(c, 1, 2, ii);
                    let wy = d(c, 0, 2, ii) - d(c, 2, 0, ii);
                    (wx * wx + wy * wy + wz * wz).sqrt()
                };
            }
        }
    }
    w
}

/// Writes one `.vti` file with the solver's fields plus `extra` (name, cell values).
pub fn write_vti(path: &Path, s: &Solver, extra: &[(&str, &[f64])]) -> io::Result<()> {
    let g = s.grid;
    let u = cell_velocity(s);
    let w = vorticity(&g, &u);
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        x,
        "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">"
    );
    let ext = format!("0 {} 0 {} 0 {}", g.nx, g.ny, g.nz);
    let _ = writeln!(
        x,
        "<ImageData WholeExtent=\"{ext}\" Origin=\"{} {} {}\" Spacing=\"{h} {h} {h}\">",
        g.origin[0],
        g.origin[1],
        g.origin[2],
        h = g.h
    );
    let _ = writeln!(
        x,
        "<Piece Extent=\"{ext}\">\n<CellData Scalars=\"pressure\" Vectors=\"velocity\">"
    );
    let scalar = |x: &mut String, name: &str, v: &[f64]| {
        let _ = writeln!(
            x,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        for chunk in v.chunks(8) {
            let line: Vec<String> = chunk.iter().map(|a| format!("{a:.9e}")).collect();
            let _ = writeln!(x, "{}", line.join(" "));
        }
        let _ = writeln!(x, "</DataArray>");
    };
    scalar(&mut x, "pressure", &s.p);
    let _ = writeln!(
        x,
        "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for c in &u {
        let _ = writeln!(x, "{:.9e} {:.9e} {:.9e}", c[0], c[1], c[2]);
    }
    let _ = writeln!(x, "</DataArray>");
    scalar(&mut x, "vorticity", &w);
    for (name, v) in extra {
        scalar(&mut x, name, v);
    }
    let _ = writeln!(x, "</CellData>\n</Piece>\n</ImageData>\n</VTKFile>");
    write_atomic(path, x.as_bytes())
}

/// Writes the embedded bodies' surface as VTK XML PolyData (`.vtp`): one polygon
/// (3-D) or line (2-D) per cut cell, with the surface pressure, the body index and the
/// wetted area as cell data. Without bodies the surface is empty.
pub fn write_vtp(path: &Path, s: &Solver) -> io::Result<()> {
    let pieces = s.embedded.as_ref().map_or(&[][..], |e| &e.pieces[..]);
    let pressure = s.surface_pressures();
    let two_d = s.grid.is_2d();
    let npts: usize = pieces.iter().map(|p| p.polygon.len()).sum();
    let mut x = String::new();
    let _ = writeln!(x, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        x,
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n<PolyData>"
    );
    let (nl, np) = if two_d {
        (pieces.len(), 0)
    } else {
        (0, pieces.len())
    };
    let _ = writeln!(
        x,
        "<Piece NumberOfPoints=\"{npts}\" NumberOfVerts=\"0\" NumberOfLines=\"{nl}\" NumberOfStrips=\"0\" NumberOfPolys=\"{np}\">"
    );
    let _ = writeln!(
        x,
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for p in pieces {
        for v in &p.polygon {
            let _ = writeln!(x, "{:.12e} {:.12e} {:.12e}", v[0], v[1], v[2]);
        }
    }
    let _ = writeln!(x, "</DataArray>\n</Points>");
    let tag = if two_d { "Lines" } else { "Polys" };
    let _ = writeln!(
        x,
        "<{tag}>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    );
    let mut k = 0usize;
    let mut offsets = Vec::with_capacity(pieces.len());
    for p in pieces {
        let ids: Vec<String> = (k..k + p.polygon.len()).map(|i| i.to_string()).collect();
        let _ = writeln!(x, "{}", ids.join(" "));
        k += p.polygon.len();
        offsets.push(k);
    }
    let _ = writeln!(
        x,
        "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    );
    let off: Vec<String> = offsets.iter().map(|o| o.to_string()).collect();
    let _ = writeln!(x, "{}\n</DataArray>\n</{tag}>", off.join(" "));
    let _ = writeln!(x, "<CellData Scalars=\"pressure\">");
    let column = |x: &mut String, name: &str, v: &mut dyn Iterator<Item = f64>| {
        let _ = writeln!(
            x,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        let vals: Vec<String> = v.map(|a| format!("{a:.9e}")).collect();
        let _ = writeln!(x, "{}\n</DataArray>", vals.join(" "));
    };
    column(&mut x, "pressure", &mut pressure.iter().copied());
    column(&mut x, "body", &mut pieces.iter().map(|p| p.body as f64));
    column(
        &mut x,
        "area",
        &mut pieces
            .iter()
            .map(|p| p.area.iter().map(|a| a * a).sum::<f64>().sqrt()),
    );
    let _ = writeln!(x, "</CellData>\n</Piece>\n</PolyData>\n</VTKFile>");
    write_atomic(path, x.as_bytes())
}

/// Writes a ParaView collection listing (time, file) pairs.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> io::Result<()> {
    let mut x = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n");
    for (t, f) in entries {
        let _ = writeln!(
            x,
            "<DataSet timestep=\"{t:.9e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    x.push_str("</Collection>\n</VTKFile>\n");
    write_atomic(path, x.as_bytes())
}

fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}
