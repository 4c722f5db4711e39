//! The coupled CFD's tube in 2-D cross-section on its own grid
//! ([`flow::cases::tube_meniscus::TubeSection::coupled`]: one cell of solid round the
//! lumen; the half section, the baseline's liquid under air, 90 degrees, implicit
//! viscosity), a still pool filled to DEPTH below the axis: reports how far the liquid in
//! the cells' open parts leaves [0, their volume] over the run, as a fraction of a cell
//! (it should not, beyond round-off), and where. `cargo run --release -p flow --example
//! cut_cell_bounds CELL DEPTH T_END` (SI units), e.g. `2e-3 1.2e-3 0.0031`
//! (docs/STATUS.md, session 23).
use flow::cases::tube_meniscus::TubeSection;
use flow::ns::Solver;

/// The largest excess of an open part's liquid over [0, its volume] and its cell.
fn worst(s: &Solver) -> (f64, usize) {
    let tp = s.two_phase.as_ref().expect("two phases");
    let open = &s.embedded.as_ref().expect("the tube").fractions.cell;
    let mut out = (0.0f64, 0);
    for (i, c) in tp.vof.c.iter().enumerate() {
        let liquid = c - tp.vof.solid_part.get(i).copied().unwrap_or(0.0);
        let over = (-liquid).max(liquid - open[i]);
        if over > out.0 {
            out = (over, i);
        }
    }
    out
}

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let [h, depth, t_end] = a[..] else {
        eprintln!("usage: cut_cell_bounds CELL DEPTH T_END (m, m, s; e.g. 2e-3 1.2e-3 0.0031)");
        std::process::exit(2);
    };
    let mut sec = match TubeSection::coupled(h, depth) {
        Ok(sec) => sec,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let s = &mut sec.solver;
    let grid = s.grid;
    println!(
        "grid {} x {}, h {h:e} m, surface {depth:e} m below the axis; at the start {:.3e} out of bounds",
        grid.nx,
        grid.ny,
        worst(s).0
    );
    let (mut steps, mut most) = (0, (0.0f64, 0));
    while s.t < t_end * (1.0 - 1e-12) {
        let dt = s.stable_dt().min(t_end - s.t);
        if let Err(e) = s.step(dt) {
            println!("failed at t = {:.5} s: {e}", s.t);
            break;
        }
        steps += 1;
        let now = worst(s);
        if now.0 > most.0 {
            most = now;
        }
    }
    let (i, j) = (most.1 % grid.nx, most.1 / grid.nx);
    println!(
        "{steps} steps to t = {:.4} s: largest excess over the run {:.3e} of a cell (at cell \
         i = {i}, j = {j}, open {:.4}); max|u| at the end {:.3e} m/s",
        s.t,
        most.0,
        s.embedded.as_ref().expect("the tube").fractions.cell[most.1],
        s.max_face_speed()
    );
}
