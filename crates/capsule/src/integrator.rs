//! Explicit Runge-Kutta Dormand-Prince 5(4) steps with error estimate, and an event
//! locator that re-integrates from the start of a step to the root of an event
//! function (Illinois false position on the step length).
//!
//! The integrator knows nothing about capsules: it advances y' = f(t, y) for a fixed
//! smooth vector field. The non-smooth parts (impacts, stick-slip, PWM edges) are
//! handled by the caller, which switches between smooth vector fields at events.

/// Dormand-Prince coefficients (Hairer, Norsett & Wanner, *Solving ODEs I*, II.5).
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights (= last row of A, FSAL).
const B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// Difference of 5th- and 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// One Dormand-Prince step of size h from (t, y). Returns the 5th-order solution and
/// the componentwise error estimate.
pub fn dp45_step<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    y: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N]) {
    let mut k = [[0.0; N]; 7];
    k[0] = f(t, y);
    for s in 1..7 {
        let mut ys = *y;
        for (j, kj) in k.iter().enumerate().take(s) {
            let a = A[s][j];
            if a != 0.0 {
                for i in 0..N {
                    ys[i] += h * a * kj[i];
                }
            }
        }
        k[s] = f(t + C[s] * h, &ys);
    }
    let mut y1 = *y;
    let mut err = [0.0; N];
    for s in 0..7 {
        for i in 0..N {
            y1[i] += h * B[s] * k[s][i];
            err[i] += h * E[s] * k[s][i];
        }
    }
    (y1, err)
}

/// Scaled RMS error norm over the first `m` components with absolute tolerances
/// `atol` and relative tolerance `rtol`.
pub fn error_norm<const N: usize>(
    y0: &[f64; N],
    y1: &[f64; N],
    err: &[f64; N],
    atol: &[f64],
    rtol: f64,
) -> f64 {
    let m = atol.len();
    let mut s = 0.0;
    for i in 0..m {
        let sc = atol[i] + rtol * y0[i].abs().max(y1[i].abs());
        s += (err[i] / sc).powi(2);
    }
    (s / m as f64).sqrt()
}

/// Locates the first root in (0, h] of an event function g along the step from
/// (t, y), given g0 = g(t, y) and g1 = g at the end of the full step with opposite
/// sign (`bracket` = (g0, g1)). Illinois false position on the step length, each trial re-integrated by one
/// DP step from the start (5th-order accurate since the trial is shorter than an
/// accepted step). Stops when the bracket is below `t_tol` \[s\]. Returns the step length
/// just past the root (so that the sign has changed) and the state there.
pub fn locate_event<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    g: &impl Fn(f64, &[f64; N]) -> f64,
    t: f64,
    y: &[f64; N],
    h: f64,
    (g0, g1): (f64, f64),
    t_tol: f64,
) -> (f64, [f64; N]) {
    let (mut a, mut ga) = (0.0, g0);
    let (mut b, mut gb) = (h, g1);
    let mut yb = dp45_step(f, t, y, h).0;
    let mut side = 0i32;
    for _ in 0..200 {
        if b - a <= t_tol {
            break;
        }
        let mut c = b - gb * (b - a) / (gb - ga);
        // keep the trial strictly inside, away from the ends
        let lo = a + 0.01 * (b - a);
        let hi = b - 0.01 * (b - a);
        if !(c > lo && c < hi) {
            c = 0.5 * (a + b);
        }
        let yc = dp45_step(f, t, y, c).0;
        let gc = g(t + c, &yc);
        if gc == 0.0 || (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            yb = yc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    (b, yb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifth_order_convergence_on_harmonic_oscillator() {
        let f = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
        let run = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = [1.0, 0.0];
            for i in 0..n {
                y = dp45_step(&f, i as f64 * h, &y, h).0;
            }
            (y[0] - 1.0f64.cos()).abs()
        };
        let (e1, e2) = (run(10), run(20));
        let order = (e1 / e2).log2();
        assert!(order > 4.7, "order {order}");
    }

    #[test]
    fn event_located_to_tolerance() {
        // y' = 1 from 0: the root of y - 0.3 is at t = 0.3.
        let f = |_t: f64, _y: &[f64; 1]| [1.0];
        let g = |_t: f64, y: &[f64; 1]| y[0] - 0.3;
        let (h, y) = locate_event(&f, &g, 0.0, &[0.0], 1.0, (-0.3, 0.7), 1e-12);
        assert!((h - 0.3).abs() < 1e-11 && y[0] >= 0.3 - 1e-15);
    }
}
