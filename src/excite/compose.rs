//! Building experiments from pieces: sums, back-to-back parts and step sequences.

use rand::Rng;

use crate::scenario::signal::compose::{After, Concat, Staircase, Steps, Sum};

impl Sum {
    pub(super) fn generate<R: Rng>(&self, n: usize, ts_secs: f64, rng: &mut R) -> Vec<f64> {
        let mut out = vec![0.0; n];
        for s in &self.signals {
            for (o, v) in out.iter_mut().zip(s.generate(n, ts_secs, 1.0, rng)) {
                *o += v;
            }
        }
        out
    }
}

impl Concat {
    pub(super) fn generate<R: Rng>(&self, n: usize, ts_secs: f64, rng: &mut R) -> Vec<f64> {
        let mut out = Vec::with_capacity(n);
        let mut t = 0.0;
        for p in &self.parts {
            t += p.duration_secs;
            let end = if ts_secs > 0.0 {
                ((t / ts_secs).round() as usize).min(n)
            } else {
                n
            };
            let len = end.saturating_sub(out.len());
            out.extend(p.signal.generate(len, ts_secs, 1.0, rng));
        }
        let one_pass = out.len();
        while out.len() < n {
            let v = match self.after {
                After::Repeat if one_pass > 0 => out[out.len() - one_pass],
                _ => out.last().copied().unwrap_or(0.0),
            };
            out.push(v);
        }
        out
    }
}

impl Staircase {
    pub(super) fn generate(&self, n: usize, ts_secs: f64) -> Vec<f64> {
        let values: Vec<f64> = (0..self.count)
            .map(|j| self.start + j as f64 * self.step)
            .collect();
        held(&values, self.step_duration_secs, self.repeat, n, ts_secs)
    }
}

impl Steps {
    pub(super) fn generate(&self, n: usize, ts_secs: f64) -> Vec<f64> {
        held(&self.values, self.hold_secs, self.repeat, n, ts_secs)
    }
}

/// Value `j` on `[j * hold, (j + 1) * hold)`, with the same half-sample slack as `step`.
fn held(values: &[f64], hold_secs: f64, repeat: bool, n: usize, ts_secs: f64) -> Vec<f64> {
    if values.is_empty() {
        return vec![0.0; n];
    }
    (0..n)
        .map(|k| {
            let j = if hold_secs > 0.0 {
                ((k as f64 * ts_secs + 0.5 * ts_secs) / hold_secs).floor() as usize
            } else {
                0
            };
            let j = if repeat {
                j % values.len()
            } else {
                j.min(values.len() - 1)
            };
            values[j]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::signal::Prbs;
    use crate::scenario::signal::{Part, SignalSpec};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn rbs() -> SignalSpec {
        SignalSpec::Rbs {
            low: -1.0,
            high: 1.0,
            switch_probability: 0.2,
        }
    }

    #[test]
    fn sum_adds_and_concat_places_parts_back_to_back() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let s = Sum {
            signals: vec![
                SignalSpec::Constant { value: 1.0 },
                SignalSpec::Step {
                    at_secs: 0.1,
                    from: 0.0,
                    to: 2.0,
                },
            ],
        };
        let x = s.generate(20, 0.01, &mut rng);
        assert_eq!((x[9], x[10]), (1.0, 3.0));
        let prbs = SignalSpec::Prbs(Prbs {
            order: 3,
            clock_samples: 1,
            shift_clocks: 0,
            low: -1.0,
            high: 1.0,
        });
        let c = Concat {
            parts: vec![
                Part {
                    duration_secs: 0.05,
                    signal: SignalSpec::Constant { value: 7.0 },
                },
                Part {
                    duration_secs: 0.07,
                    signal: prbs.clone(),
                },
            ],
            after: After::Hold,
        };
        let x = c.generate(20, 0.01, &mut rng);
        let p = prbs.generate(7, 0.01, 1.0, &mut rng);
        assert_eq!(x[..5], [7.0; 5]);
        assert_eq!(x[5..12], p[..], "the part restarts its own time");
        assert!(x[12..].iter().all(|&v| v == p[6]), "holds the last sample");
        let r = Concat {
            after: After::Repeat,
            ..c
        }
        .generate(30, 0.01, &mut rng);
        assert_eq!(r[12..24], r[..12]);
    }

    #[test]
    fn composed_random_signals_are_reproducible() {
        let c = Concat {
            parts: vec![
                Part {
                    duration_secs: 1.0,
                    signal: rbs(),
                },
                Part {
                    duration_secs: 1.0,
                    signal: SignalSpec::Sum(Sum {
                        signals: vec![rbs(), rbs()],
                    }),
                },
            ],
            after: After::Hold,
        };
        let a = c.generate(300, 0.01, &mut ChaCha8Rng::seed_from_u64(5));
        let b = c.generate(300, 0.01, &mut ChaCha8Rng::seed_from_u64(5));
        let d = c.generate(300, 0.01, &mut ChaCha8Rng::seed_from_u64(6));
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_ne!(a, d);
    }

    #[test]
    fn staircase_and_steps_hold_each_level() {
        let s = Staircase {
            start: -1.0,
            step: 0.5,
            step_duration_secs: 0.1,
            count: 4,
            repeat: false,
        }
        .generate(60, 0.01);
        assert_eq!(
            (s[0], s[9], s[10], s[29], s[30], s[39], s[40], s[59]),
            (-1.0, -1.0, -0.5, 0.0, 0.5, 0.5, 0.5, 0.5)
        );
        let r = Steps {
            values: vec![3.0, -2.0],
            hold_secs: 0.05,
            repeat: true,
        }
        .generate(25, 0.01);
        assert_eq!(
            (r[4], r[5], r[9], r[10], r[24]),
            (3.0, -2.0, -2.0, 3.0, 3.0)
        );
    }
}
