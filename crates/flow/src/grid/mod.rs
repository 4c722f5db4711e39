//! Uniform Cartesian grid and index conventions of the MAC (staggered) layout.
//!
//! Cells (i, j, k), 0 <= i < nx etc., of size h in every direction; cell centres at
//! origin + (i + 1/2) h. Pressure and volume fraction live at cell centres, the
//! velocity component u at x-faces (nx + 1 per row), v at y-faces, w at z-faces.
//! A 2-D grid has nz = 1 and carries no flux through z (no w).
//!
//! Every face carries an open-area fraction in \[0, 1\] (`FaceFields::open`): 1 for an
//! open face, 0 for a closed one. All operators multiply face fluxes and face
//! coefficients by it, so embedded solids (cut cells) enter by setting fractions,
//! without changing the operators.

pub mod bc;
pub mod plic;

/// The grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Cells in x.
    pub nx: usize,
    /// Cells in y.
    pub ny: usize,
    /// Cells in z (1 in 2-D).
    pub nz: usize,
    /// Cell size \[m\].
    pub h: f64,
    /// Position of the low corner \[m\].
    pub origin: [f64; 3],
}

/// Axis index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// x
    X = 0,
    /// y
    Y = 1,
    /// z
    Z = 2,
}

impl Grid {
    /// A 3-D grid.
    pub fn new_3d(nx: usize, ny: usize, nz: usize, h: f64) -> Self {
        Self {
            nx,
            ny,
            nz,
            h,
            origin: [0.0; 3],
        }
    }
    /// A 2-D grid (nz = 1).
    pub fn new_2d(nx: usize, ny: usize, h: f64) -> Self {
        Self {
            nx,
            ny,
            nz: 1,
            h,
            origin: [0.0; 3],
        }
    }
    /// Whether this is a 2-D grid.
    pub fn is_2d(&self) -> bool {
        self.nz == 1
    }
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.nx * self.ny * self.nz
    }
    /// Cell index.
    #[inline]
    pub fn c(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.nx * (j + self.ny * k)
    }
    /// Number of faces normal to `a`.
    pub fn faces(&self, a: Axis) -> usize {
        match a {
            Axis::X => (self.nx + 1) * self.ny * self.nz,
            Axis::Y => self.nx * (self.ny + 1) * self.nz,
            Axis::Z => self.nx * self.ny * (self.nz + 1),
        }
    }
    /// Index of the x-face at the low side of cell (i, j, k) (i may be nx).
    #[inline]
    pub fn fx(&self, i: usize, j: usize, k: usize) -> usize {
        i + (self.nx + 1) * (j + self.ny * k)
    }
    /// Index of the y-face at the low side of cell (i, j, k) (j may be ny).
    #[inline]
    pub fn fy(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.nx * (j + (self.ny + 1) * k)
    }
    /// Index of the z-face at the low side of cell (i, j, k) (k may be nz).
    #[inline]
    pub fn fz(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.nx * (j + self.ny * k)
    }
    /// Cell-centre coordinates.
    pub fn centre(&self, i: usize, j: usize, k: usize) -> [f64; 3] {
        [
            self.origin[0] + (i as f64 + 0.5) * self.h,
            self.origin[1] + (j as f64 + 0.5) * self.h,
            self.origin[2] + (k as f64 + 0.5) * self.h,
        ]
    }
    /// `m` sample points per axis of cell (i, j, k), at the centres of its m^d sub-cells
    /// (on a 2-D grid one layer, at the cell's mid-plane in z): the points the fills
    /// count liquid on.
    pub fn samples(
        &self,
        i: usize,
        j: usize,
        k: usize,
        m: usize,
    ) -> impl Iterator<Item = [f64; 3]> {
        let h = self.h;
        let o = [
            self.origin[0] + i as f64 * h,
            self.origin[1] + j as f64 * h,
            self.origin[2] + k as f64 * h,
        ];
        let two_d = self.is_2d();
        let mz = if two_d { 1 } else { m };
        (0..mz).flat_map(move |r| {
            (0..m).flat_map(move |q| {
                (0..m).map(move |p| {
                    let z = if two_d {
                        o[2] + 0.5 * h
                    } else {
                        o[2] + (r as f64 + 0.5) / m as f64 * h
                    };
                    [
                        o[0] + (p as f64 + 0.5) / m as f64 * h,
                        o[1] + (q as f64 + 0.5) / m as f64 * h,
                        z,
                    ]
                })
            })
        })
    }

    /// Domain lengths.
    pub fn lengths(&self) -> [f64; 3] {
        [
            self.nx as f64 * self.h,
            self.ny as f64 * self.h,
            self.nz as f64 * self.h,
        ]
    }
}

/// The axes other than `axis` that `keep` accepts, in increasing order, in a fixed
/// array with their count (the stencils that need them run per cell: no allocation).
pub(crate) fn other_axes(axis: usize, keep: impl Fn(usize) -> bool) -> ([usize; 2], usize) {
    let mut out = [0usize; 2];
    let mut count = 0;
    for t in (0..3).filter(|&t| t != axis && keep(t)) {
        out[count] = t;
        count += 1;
    }
    (out, count)
}

/// One value per face, for each axis (z empty in 2-D).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct FaceFields {
    /// x-faces.
    pub x: Vec<f64>,
    /// y-faces.
    pub y: Vec<f64>,
    /// z-faces (empty in 2-D).
    pub z: Vec<f64>,
}

impl FaceFields {
    /// All faces set to `v`.
    pub fn filled(g: &Grid, v: f64) -> Self {
        Self {
            x: vec![v; g.faces(Axis::X)],
            y: vec![v; g.faces(Axis::Y)],
            z: if g.is_2d() {
                Vec::new()
            } else {
                vec![v; g.faces(Axis::Z)]
            },
        }
    }

    /// The three components, x, y, z.
    fn parts_mut(&mut self) -> [&mut Vec<f64>; 3] {
        [&mut self.x, &mut self.y, &mut self.z]
    }

    /// Writes every face value into `flat` in [`FaceFields::values`]' order (components
    /// in parallel); `flat` holds exactly that many.
    pub fn copy_to_flat(&self, flat: &mut [f64]) {
        use rayon::prelude::*;
        let (nx, ny) = (self.x.len(), self.y.len());
        let (fx, rest) = flat.split_at_mut(nx);
        let (fy, fz) = rest.split_at_mut(ny);
        [fx, fy, fz]
            .into_par_iter()
            .zip([&self.x, &self.y, &self.z])
            .for_each(|(d, s)| d.copy_from_slice(s));
    }

    /// Every face value, x faces first, then y, then z.
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.x.iter().chain(&self.y).chain(&self.z).copied()
    }

    /// A copy of `src` in this field's storage (no allocation once it has held a field
    /// of that shape; the derived `clone_from` would allocate). The three components
    /// are copied in parallel (the step copies whole fields often).
    pub fn assign(&mut self, src: &FaceFields) {
        use rayon::prelude::*;
        self.parts_mut()
            .into_par_iter()
            .zip([&src.x, &src.y, &src.z])
            .for_each(|(d, s)| {
                d.clear();
                d.extend_from_slice(s);
            });
    }

    /// `f(a, b)` face by face, shaped like `a`, in this field's storage (components in
    /// parallel).
    pub fn assign_zip(
        &mut self,
        a: &FaceFields,
        b: &FaceFields,
        f: impl Fn(f64, f64) -> f64 + Sync,
    ) {
        use rayon::prelude::*;
        self.parts_mut()
            .into_par_iter()
            .zip([(&a.x, &b.x), (&a.y, &b.y), (&a.z, &b.z)])
            .for_each(|(o, (x, y))| {
                o.clear();
                o.extend(x.iter().zip(y).map(|(p, q)| f(*p, *q)));
            });
    }

    /// Shaped like `like` (each component resized, zero-filled, only where its length
    /// differs; the values of one that already has the shape are kept).
    pub fn shape_like(&mut self, like: &FaceFields) {
        for (c, l) in self
            .parts_mut()
            .into_iter()
            .zip([&like.x, &like.y, &like.z])
        {
            if c.len() != l.len() {
                c.clear();
                c.resize(l.len(), 0.0);
            }
        }
    }

    /// Shaped like `like`, every value `v`, in this field's storage.
    pub fn fill_like(&mut self, like: &FaceFields, v: f64) {
        for (c, l) in self
            .parts_mut()
            .into_iter()
            .zip([&like.x, &like.y, &like.z])
        {
            c.clear();
            c.resize(l.len(), v);
        }
    }

    /// The values of `flat` (x faces, then y, then z: [`FaceFields::values`]' order),
    /// shaped like `like`, in this field's storage (components in parallel).
    pub fn assign_flat(&mut self, flat: &[f64], like: &FaceFields) {
        let (nx, ny) = (like.x.len(), like.y.len());
        use rayon::prelude::*;
        let parts = [&flat[..nx], &flat[nx..nx + ny], &flat[nx + ny..]];
        self.parts_mut()
            .into_par_iter()
            .zip(parts)
            .for_each(|(c, part)| {
                c.clear();
                c.extend_from_slice(part);
            });
    }
}
