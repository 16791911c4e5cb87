//! The signals of the walking skeleton: constants, steps, piecewise-constant levels, a random
//! binary sequence and cubic point-to-point trajectories. Every random signal takes its own
//! seeded generator, so a scenario and seed give the same samples.

use rand::Rng;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// A signal, in the unit of the channel it drives (or of the `unit` its entry declares).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SignalSpec {
    /// A constant value.
    Constant { value: f64 },
    /// `from` before `at_secs`, `to` from then on.
    Step {
        at_secs: f64,
        #[serde(default)]
        from: f64,
        to: f64,
    },
    /// Piecewise-constant levels: `[time_secs, value]` pairs in increasing time; the first
    /// value also holds before the first time.
    Levels { levels: Vec<[f64; 2]> },
    /// Random binary signal: at each sample the level flips with `switch_probability`.
    /// The mean switching interval is `1 / switch_probability` samples.
    Rbs {
        low: f64,
        high: f64,
        switch_probability: f64,
    },
    /// Cubic point-to-point segments through `[time_secs, value]` way-points with zero
    /// velocity at each way-point; holds the last value afterwards.
    Cubic { points: Vec<[f64; 2]> },
}

impl SignalSpec {
    /// Check values; `key` is the signal's path in the scenario, for messages.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        match self {
            Self::Constant { value } => check.finite(&k("value"), *value),
            Self::Step { at_secs, from, to } => {
                check.non_negative(&k("at_secs"), *at_secs)?;
                check.finite(&k("from"), *from)?;
                check.finite(&k("to"), *to)
            }
            Self::Levels { levels: points } | Self::Cubic { points } => {
                let name = if matches!(self, Self::Levels { .. }) { "levels" } else { "points" };
                if points.is_empty() {
                    return Err(check.error(&k(name), "needs at least one [time_secs, value] pair"));
                }
                for (i, [t, v]) in points.iter().enumerate() {
                    check.non_negative(&k(&format!("{name}[{i}][0]")), *t)?;
                    check.finite(&k(&format!("{name}[{i}][1]")), *v)?;
                }
                if points.windows(2).any(|w| w[1][0] <= w[0][0]) {
                    return Err(check.error(&k(name), "times must increase strictly"));
                }
                Ok(())
            }
            Self::Rbs { low, high, switch_probability } => {
                check.finite(&k("low"), *low)?;
                check.finite(&k("high"), *high)?;
                check.in_range(&k("switch_probability"), *switch_probability, 0.0, 1.0)
            }
        }
    }

    /// Samples at `t = k * ts_secs` for `k` in `0..n`, multiplied by `scale`.
    pub fn generate(&self, n: usize, ts_secs: f64, scale: f64, rng: &mut impl Rng) -> Vec<f64> {
        let t = |k: usize| k as f64 * ts_secs;
        let raw: Vec<f64> = match self {
            Self::Constant { value } => vec![*value; n],
            Self::Step { at_secs, from, to } => (0..n)
                // Half a sample of slack so a step "at 0.5 s" lands on sample 50 at Ts = 10 ms.
                .map(|k| if t(k) + 0.5 * ts_secs >= *at_secs { *to } else { *from })
                .collect(),
            Self::Levels { levels } => (0..n)
                .map(|k| {
                    let tk = t(k) + 0.5 * ts_secs;
                    levels.iter().rev().find(|p| p[0] <= tk).unwrap_or(&levels[0])[1]
                })
                .collect(),
            Self::Rbs { low, high, switch_probability } => {
                let mut level = rng.random_bool(0.5);
                (0..n)
                    .map(|k| {
                        if k > 0 && rng.random_bool(*switch_probability) {
                            level = !level;
                        }
                        if level { *high } else { *low }
                    })
                    .collect()
            }
            Self::Cubic { points } => (0..n).map(|k| cubic_at(points, t(k))).collect(),
        };
        raw.into_iter().map(|v| v * scale).collect()
    }
}

/// Value of the zero-end-velocity cubic chain at time `t`.
fn cubic_at(points: &[[f64; 2]], t: f64) -> f64 {
    let first = points[0];
    if t <= first[0] {
        return first[1];
    }
    for w in points.windows(2) {
        let ([t0, q0], [t1, q1]) = (w[0], w[1]);
        if t <= t1 {
            let s = (t - t0) / (t1 - t0);
            return q0 + (q1 - q0) * s * s * (3.0 - 2.0 * s);
        }
    }
    points[points.len() - 1][1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn rbs_switching_rate_matches_probability() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let p = 0.1;
        let n = 100_000;
        let x = SignalSpec::Rbs { low: -1.0, high: 1.0, switch_probability: p }.generate(n, 0.01, 1.0, &mut rng);
        let switches = x.windows(2).filter(|w| w[0] != w[1]).count() as f64;
        let trials = (n - 1) as f64;
        let sigma = (trials * p * (1.0 - p)).sqrt();
        assert!((switches - trials * p).abs() < 3.0 * sigma, "{switches} switches");
        assert!(x.iter().all(|&v| v == 1.0 || v == -1.0));
    }

    #[test]
    fn cubic_passes_way_points_with_zero_velocity() {
        let pts = vec![[0.0, 0.0], [1.0, 2.0], [3.0, -1.0]];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let x = SignalSpec::Cubic { points: pts }.generate(401, 0.01, 1.0, &mut rng);
        assert!((x[100] - 2.0).abs() < 1e-12 && (x[300] + 1.0).abs() < 1e-12 && x[400] == -1.0);
        assert!((x[101] - x[99]).abs() < 1e-3, "zero velocity at the way-point");
        assert!((x[50] - 1.0).abs() < 1e-12, "midpoint of a symmetric cubic");
    }

    #[test]
    fn step_and_levels_switch_on_the_right_sample() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let s = SignalSpec::Step { at_secs: 0.5, from: 1.0, to: 3.0 }.generate(100, 0.01, 2.0, &mut rng);
        assert_eq!((s[49], s[50]), (2.0, 6.0));
        let l = SignalSpec::Levels { levels: vec![[0.2, 5.0], [0.4, 7.0]] }.generate(100, 0.01, 1.0, &mut rng);
        assert_eq!((l[0], l[19], l[20], l[39], l[40]), (5.0, 5.0, 5.0, 5.0, 7.0));
    }
}
