//! Pulse-width-modulated square wave (paper Eq. 8): on for the first D T of every
//! period T = 1/f, off for the rest, between a start and a stop time.
//!
//! The switching instants are computed exactly (not sampled), so that the
//! integrator can stop on them: the duty cycle a simulation sees is the one set.

/// A PWM drive signal with values in {0, amplitude}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pwm {
    /// Frequency f \[Hz\], > 0.
    pub frequency: f64,
    /// Duty cycle D in (0, 1].
    pub duty: f64,
    /// Phase as a fraction of the period in [0, 1): the first rising edge is at
    /// start + phase T.
    pub phase: f64,
    /// Time of the first period \[s\] (end of settling).
    pub start: f64,
    /// Time after which the signal is off \[s\].
    pub stop: f64,
}

impl Pwm {
    /// Period T = 1/f \[s\].
    pub fn period(&self) -> f64 {
        1.0 / self.frequency
    }

    /// Cycle index and position within the cycle \[s\] of time t (t >= first edge).
    fn cycle(&self, t: f64) -> (f64, f64) {
        let p = self.period();
        let tau = t - self.start - self.phase * p;
        let k = (tau / p).floor();
        (k, tau - k * p)
    }

    /// Whether the signal is on at time t. The on interval is [kT, kT + DT).
    pub fn is_on(&self, t: f64) -> bool {
        if t < self.start + self.phase * self.period() || t >= self.stop {
            return false;
        }
        let (_, s) = self.cycle(t);
        s < self.duty * self.period()
    }

    /// The first switching instant strictly after t, or None if there is none before
    /// `stop` (the stop itself counts as a switching instant when the signal is on).
    pub fn next_switch(&self, t: f64) -> Option<f64> {
        let p = self.period();
        let first = self.start + self.phase * p;
        // Smallest edge time strictly greater than t (with a round-off margin), taken
        // from the edges of the neighbouring cycles so that t sitting on an edge
        // cannot return t itself.
        let tol = 1e-13 * (1.0 + t.abs());
        let cand = if t + tol < first {
            first
        } else {
            let (k, _) = self.cycle(t);
            let mut best = f64::INFINITY;
            for j in -1..=2 {
                let base = first + (k + j as f64) * p;
                for e in [base, base + self.duty * p] {
                    if e > t + tol && e < best {
                        best = e;
                    }
                }
            }
            best
        };
        if cand < self.stop {
            Some(cand)
        } else if t + tol < self.stop && self.is_on(t) {
            Some(self.stop)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duty_exactly_as_set_by_switch_times() {
        for &(f, d) in &[(30.0, 0.8), (10.0, 0.2), (50.0, 0.35), (20.0, 0.65)] {
            let pwm = Pwm {
                frequency: f,
                duty: d,
                phase: 0.0,
                start: 0.1,
                stop: 1.1,
            };
            // Walk the switching instants and add up the on-time.
            let (mut t, mut on_time) = (0.0, 0.0);
            while let Some(ts) = pwm.next_switch(t) {
                let mid = 0.5 * (t + ts);
                if pwm.is_on(mid) {
                    on_time += ts - t;
                }
                t = ts;
            }
            assert!((on_time - d).abs() < 1e-12, "f={f} d={d}: on {on_time}");
        }
    }

    #[test]
    fn off_before_start_and_after_stop() {
        let pwm = Pwm {
            frequency: 30.0,
            duty: 0.5,
            phase: 0.25,
            start: 0.1,
            stop: 0.5,
        };
        assert!(!pwm.is_on(0.05));
        assert!(!pwm.is_on(0.1 + 0.2 / 30.0));
        assert!(pwm.is_on(0.1 + 0.26 / 30.0));
        assert!(!pwm.is_on(0.6));
        assert_eq!(pwm.next_switch(0.0), Some(0.1 + 0.25 / 30.0));
    }
}
