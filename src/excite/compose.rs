//! Building experiments from pieces: sums, back-to-back parts and step sequences.

use rand::Rng;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::signal::SignalSpec;
use crate::config::Check;
use crate::error::Result;

/// Sample-wise sum of `signals`, generated in order from the same generator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sum {
    pub signals: Vec<SignalSpec>,
}

impl Sum {
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if self.signals.is_empty() {
            return Err(check.error(&format!("{key}.signals"), "needs at least one signal"));
        }
        for (i, s) in self.signals.iter().enumerate() {
            s.validate(check, &format!("{key}.signals[{i}]"))?;
        }
        Ok(())
    }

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

/// One piece of a `concat`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Part {
    pub duration_secs: f64,
    pub signal: SignalSpec,
}

/// What a `concat` does after its last part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum After {
    /// Hold the last sample.
    #[default]
    Hold,
    /// Start again with the first part (the same samples, not new random draws).
    Repeat,
}

/// Parts back to back: part i starts at sample `round(T_i / ts)`, `T_i` the sum of the
/// earlier durations, and is generated for its own length with its own time origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Concat {
    pub parts: Vec<Part>,
    #[serde(default)]
    pub after: After,
}

impl Concat {
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if self.parts.is_empty() {
            return Err(check.error(&format!("{key}.parts"), "needs at least one part"));
        }
        for (i, p) in self.parts.iter().enumerate() {
            check.positive(&format!("{key}.parts[{i}].duration_secs"), p.duration_secs)?;
            p.signal
                .validate(check, &format!("{key}.parts[{i}].signal"))?;
        }
        Ok(())
    }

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

/// Levels `start + j * step` for `j = 0..count`, each held `step_duration_secs`; the last
/// level then holds, or the staircase starts again with `repeat`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Staircase {
    pub start: f64,
    pub step: f64,
    pub step_duration_secs: f64,
    pub count: usize,
    #[serde(default)]
    pub repeat: bool,
}

impl Staircase {
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        check.finite(&format!("{key}.start"), self.start)?;
        check.finite(&format!("{key}.step"), self.step)?;
        check.positive(
            &format!("{key}.step_duration_secs"),
            self.step_duration_secs,
        )?;
        if self.count == 0 {
            return Err(check.error(&format!("{key}.count"), "must be >= 1"));
        }
        Ok(())
    }

    pub(super) fn generate(&self, n: usize, ts_secs: f64) -> Vec<f64> {
        let values: Vec<f64> = (0..self.count)
            .map(|j| self.start + j as f64 * self.step)
            .collect();
        held(&values, self.step_duration_secs, self.repeat, n, ts_secs)
    }
}

/// The given `values`, each held `hold_secs`; the last then holds, or all repeat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Steps {
    pub values: Vec<f64>,
    pub hold_secs: f64,
    #[serde(default)]
    pub repeat: bool,
}

impl Steps {
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if self.values.is_empty() {
            return Err(check.error(&format!("{key}.values"), "needs at least one value"));
        }
        for (i, v) in self.values.iter().enumerate() {
            check.finite(&format!("{key}.values[{i}]"), *v)?;
        }
        check.positive(&format!("{key}.hold_secs"), self.hold_secs)
    }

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
    use crate::excite::prbs::Prbs;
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
