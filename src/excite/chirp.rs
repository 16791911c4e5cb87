//! Swept sines: one sweep covers a frequency band with a known instantaneous frequency, the
//! classic quick Bode-plot experiment. Logarithmic sweeps spend equal time per decade.

use std::f64::consts::PI;

use crate::scenario::signal::chirp::{Chirp, Sweep};

impl Chirp {
    /// Phase in radians at time `t` into a sweep of length `sweep_secs`.
    pub fn phase(&self, t: f64, sweep_secs: f64) -> f64 {
        let (f0, f1) = (self.f0_hz, self.f1_hz);
        if sweep_secs <= 0.0 {
            return 2.0 * PI * f0 * t;
        }
        match self.sweep {
            Sweep::Linear => 2.0 * PI * (f0 * t + (f1 - f0) * t * t / (2.0 * sweep_secs)),
            Sweep::Log if f0 > 0.0 && f1 > 0.0 && f1 != f0 => {
                let r = (f1 / f0).ln();
                2.0 * PI * f0 * sweep_secs / r * ((r * t / sweep_secs).exp() - 1.0)
            }
            Sweep::Log => 2.0 * PI * f0 * t,
        }
    }

    pub(super) fn generate(&self, n: usize, ts_secs: f64) -> Vec<f64> {
        let sweep_secs = self
            .duration_secs
            .unwrap_or(n.saturating_sub(1) as f64 * ts_secs);
        (0..n)
            .map(|k| {
                let t = k as f64 * ts_secs;
                let t = if self.duration_secs.is_some() && sweep_secs > 0.0 {
                    t % sweep_secs
                } else {
                    t
                };
                self.offset + self.amplitude * self.phase(t, sweep_secs).sin()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Instantaneous frequency estimated from upward zero crossings (interpolated):
    /// (time, frequency) at the midpoint between consecutive crossings.
    fn crossing_frequencies(x: &[f64], ts: f64) -> Vec<(f64, f64)> {
        let ups: Vec<f64> = (1..x.len())
            .filter(|&k| x[k - 1] < 0.0 && x[k] >= 0.0)
            .map(|k| (k as f64 - 1.0 + x[k - 1] / (x[k - 1] - x[k])) * ts)
            .collect();
        ups.windows(2)
            .map(|w| (0.5 * (w[0] + w[1]), 1.0 / (w[1] - w[0])))
            .collect()
    }

    fn chirp(sweep: Sweep) -> Chirp {
        Chirp {
            amplitude: 1.5,
            offset: 0.0,
            f0_hz: 0.5,
            f1_hz: 20.0,
            sweep,
            duration_secs: None,
        }
    }

    #[test]
    fn linear_chirp_frequency_rises_linearly_from_f0_to_f1() {
        let (ts, n) = (1e-3, 20_001);
        let x = chirp(Sweep::Linear).generate(n, ts);
        let big_t = 20.0;
        let f = crossing_frequencies(&x, ts);
        for &(t, fi) in &f {
            let want = 0.5 + 19.5 * t / big_t;
            assert!(
                (fi - want).abs() < 0.01 * want + 0.02,
                "t {t}: {fi} vs {want}"
            );
        }
        assert!(
            f.len() > 100 && f[0].0 < 1.5 && f[f.len() - 1].0 > 19.5,
            "estimates span the sweep"
        );
        assert!(x.iter().all(|v| v.abs() <= 1.5));
    }

    #[test]
    fn log_chirp_frequency_rises_geometrically() {
        let (ts, n) = (1e-3, 20_001);
        let x = chirp(Sweep::Log).generate(n, ts);
        let f = crossing_frequencies(&x, ts);
        for &(t, fi) in &f {
            let want = 0.5 * 40f64.powf(t / 20.0);
            assert!(
                (fi - want).abs() < 0.01 * want + 0.02,
                "t {t}: {fi} vs {want}"
            );
        }
        // Half-way in time is the geometric mean, not the arithmetic one.
        let mid = f
            .iter()
            .min_by(|a, b| (a.0 - 10.0).abs().total_cmp(&(b.0 - 10.0).abs()))
            .map(|p| p.1);
        assert!(
            mid.is_some_and(|m| (m - 40f64.sqrt() * 0.5).abs() < 0.1),
            "{mid:?}"
        );
    }

    #[test]
    fn chirp_with_duration_repeats() {
        let mut c = chirp(Sweep::Linear);
        c.duration_secs = Some(2.0);
        let x = c.generate(5000, 1e-3);
        assert!(x[..2000]
            .iter()
            .zip(&x[2000..4000])
            .all(|(a, b)| (a - b).abs() < 1e-9));
    }
}
