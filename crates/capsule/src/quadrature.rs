//! Gauss-Legendre quadrature, used by the coil field and magnet force integrals.
//!
//! Nodes are the roots of the Legendre polynomial P_n, found by Newton's method
//! from the Chebyshev-like initial guess cos(pi (i - 1/4) / (n + 1/2))
//! (Abramowitz & Stegun 25.4.29); weights w_i = 2 / ((1 - x_i^2) P_n'(x_i)^2).

/// An n-point Gauss-Legendre rule on \[-1, 1\].
#[derive(Debug, Clone)]
pub struct GaussLegendre {
    /// Nodes in (-1, 1), ascending.
    pub nodes: Vec<f64>,
    /// Weights, summing to 2.
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// Builds the rule with `n >= 1` points. Exact for polynomials of degree 2n - 1.
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, d) = legendre(n, x);
            dp = if d != 0.0 { d } else { dp };
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        Self { nodes, weights }
    }

    /// Nodes and weights mapped to the interval \[a, b\].
    pub fn on(&self, a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let h = 0.5 * (b - a);
        let m = 0.5 * (a + b);
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(move |(x, w)| (m + h * x, h * w))
    }

    /// Composite rule: `panels` equal sub-intervals of \[a, b\], each with this rule.
    pub fn composite(&self, a: f64, b: f64, panels: usize) -> Vec<(f64, f64)> {
        let panels = panels.max(1);
        let h = (b - a) / panels as f64;
        (0..panels)
            .flat_map(|k| {
                let lo = a + h * k as f64;
                self.on(lo, lo + h).collect::<Vec<_>>()
            })
            .collect()
    }
}

/// Legendre polynomial P_n(x) and its derivative, by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_exactly() {
        for n in 1..12 {
            let g = GaussLegendre::new(n);
            let s: f64 = g.weights.iter().sum();
            assert!((s - 2.0).abs() < 1e-13, "n={n} sum={s}");
            // x^(2n-2) over [-1,1] = 2/(2n-1)
            let p = 2 * n - 2;
            let v: f64 = g.on(-1.0, 1.0).map(|(x, w)| w * x.powi(p as i32)).sum();
            assert!((v - 2.0 / (p as f64 + 1.0)).abs() < 1e-12, "n={n}");
        }
    }

    #[test]
    fn integrates_smooth_function() {
        let g = GaussLegendre::new(8);
        let v: f64 = g
            .composite(0.0, std::f64::consts::PI, 4)
            .iter()
            .map(|(x, w)| w * x.sin())
            .sum();
        assert!((v - 2.0).abs() < 1e-12);
    }
}
