//! Generating a signal's samples: the dispatch over the kinds of
//! [`SignalSpec`](crate::scenario::signal::SignalSpec), for validated signals only. Every
//! random signal takes all randomness from the generator it is given, so a scenario and seed
//! give bit-identical samples.

use rand::Rng;

use super::trajectory::cubic_at;
use crate::bounded::Probability;
use crate::scenario::signal::{SignalSpec, ValidSignal};

impl SignalSpec {
    /// Samples at `t = k * ts_secs` for `k` in `0..n`, multiplied by `scale`. Only for a
    /// validated spec (a [`ValidSignal`], or a part of one): unvalidated, `levels = []` or a
    /// switch probability outside [0, 1] would panic.
    pub(in crate::excite) fn generate(
        &self,
        n: usize,
        ts_secs: f64,
        scale: f64,
        rng: &mut impl Rng,
    ) -> Vec<f64> {
        let t = |k: usize| k as f64 * ts_secs;
        let raw: Vec<f64> = match self {
            Self::Constant { value } => vec![*value; n],
            Self::Step { at_secs, from, to } => (0..n)
                // Half a sample of slack so a step "at 0.5 s" lands on sample 50 at Ts = 10 ms.
                .map(|k| {
                    if t(k) + 0.5 * ts_secs >= *at_secs {
                        *to
                    } else {
                        *from
                    }
                })
                .collect(),
            Self::Levels { levels } => (0..n)
                .map(|k| {
                    let tk = t(k) + 0.5 * ts_secs;
                    levels
                        .iter()
                        .rev()
                        .find(|p| p[0] <= tk)
                        .unwrap_or(&levels[0])[1]
                })
                .collect(),
            Self::Rbs {
                low,
                high,
                switch_probability,
            } => {
                let mut level = rng.random_bool(0.5);
                // Checked in `validate`; out of range here would switch never, not panic.
                let p = Probability::new(*switch_probability);
                (0..n)
                    .map(|k| {
                        if k > 0 && p.is_some_and(|p| p.sample(rng)) {
                            level = !level;
                        }
                        if level {
                            *high
                        } else {
                            *low
                        }
                    })
                    .collect()
            }
            Self::Cubic { points } => (0..n).map(|k| cubic_at(points, t(k))).collect(),
            Self::Prbs(s) => s.generate(n),
            Self::Aprbs(s) => s.generate(n, rng),
            Self::Gcps(s) => s.generate(n),
            Self::Multisine(s) => s.generate(n, ts_secs),
            Self::Chirp(s) => s.generate(n, ts_secs),
            Self::FilteredNoise(s) => s.generate(n, ts_secs, rng),
            Self::CubicChain(s) => s.generate(n, ts_secs, rng),
            Self::Trapezoid(s) => s.generate(n, ts_secs),
            Self::Sum(s) => s.generate(n, ts_secs, rng),
            Self::Concat(s) => s.generate(n, ts_secs, rng),
            Self::Staircase(s) => s.generate(n, ts_secs),
            Self::Steps(s) => s.generate(n, ts_secs),
        };
        raw.into_iter().map(|v| v * scale).collect()
    }
}

impl ValidSignal {
    /// Samples at `t = k * ts_secs` for `k` in `0..n`, multiplied by `scale`.
    pub fn generate(&self, n: usize, ts_secs: f64, scale: f64, rng: &mut impl Rng) -> Vec<f64> {
        self.spec().generate(n, ts_secs, scale, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Check;
    use rand::SeedableRng;
    use serde::Deserialize;

    #[test]
    fn rbs_switching_rate_matches_probability() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let p = 0.1;
        let n = 100_000;
        let x = SignalSpec::Rbs {
            low: -1.0,
            high: 1.0,
            switch_probability: p,
        }
        .generate(n, 0.01, 1.0, &mut rng);
        let switches = x.windows(2).filter(|w| w[0] != w[1]).count() as f64;
        let trials = (n - 1) as f64;
        let sigma = (trials * p * (1.0 - p)).sqrt();
        assert!(
            (switches - trials * p).abs() < 3.0 * sigma,
            "{switches} switches"
        );
        assert!(x.iter().all(|&v| v == 1.0 || v == -1.0));
    }

    #[test]
    fn cubic_passes_way_points_with_zero_velocity() {
        let pts = vec![[0.0, 0.0], [1.0, 2.0], [3.0, -1.0]];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let x = SignalSpec::Cubic { points: pts }.generate(401, 0.01, 1.0, &mut rng);
        assert!((x[100] - 2.0).abs() < 1e-12 && (x[300] + 1.0).abs() < 1e-12 && x[400] == -1.0);
        assert!(
            (x[101] - x[99]).abs() < 1e-3,
            "zero velocity at the way-point"
        );
        assert!((x[50] - 1.0).abs() < 1e-12, "midpoint of a symmetric cubic");
    }

    #[test]
    fn step_and_levels_switch_on_the_right_sample() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let s = SignalSpec::Step {
            at_secs: 0.5,
            from: 1.0,
            to: 3.0,
        }
        .generate(100, 0.01, 2.0, &mut rng);
        assert_eq!((s[49], s[50]), (2.0, 6.0));
        let l = SignalSpec::Levels {
            levels: vec![[0.2, 5.0], [0.4, 7.0]],
        }
        .generate(100, 0.01, 1.0, &mut rng);
        assert_eq!(
            (l[0], l[19], l[20], l[39], l[40]),
            (5.0, 5.0, 5.0, 5.0, 7.0)
        );
    }

    /// One example line per kind, as written in a scenario (also the README's forms).
    const EXAMPLES: [&str; 19] = [
        r#"signal = { kind = "constant", value = 1.0 }"#,
        r#"signal = { kind = "step", at_secs = 0.5, to = 1.0 }"#,
        r#"signal = { kind = "levels", levels = [[0.0, 1.0], [2.0, -1.0]] }"#,
        r#"signal = { kind = "rbs", low = -1.0, high = 1.0, switch_probability = 0.1 }"#,
        r#"signal = { kind = "cubic", points = [[0.0, 0.0], [1.0, 45.0]] }"#,
        r#"signal = { kind = "prbs", order = 7, clock_samples = 2, shift_clocks = 10, low = -1.0, high = 1.0 }"#,
        r#"signal = { kind = "aprbs", order = 8, clock_samples = 5, low = -2.0, high = 2.0 }"#,
        r#"signal = { kind = "gcps", amplitude = 1.0, offset = 0.0, first_width_samples = 5, growth_samples = 5 }"#,
        r#"signal = { kind = "multisine", amplitude = 1.0, period_samples = 1024, odd_up_to = 61 }"#,
        r#"signal = { kind = "multisine", amplitude = 0.5, normalize = "rms", base_frequency_hz = 0.1, harmonics = [1, 2, 3, 5, 8] }"#,
        r#"signal = { kind = "chirp", amplitude = 1.0, f0_hz = 0.1, f1_hz = 10.0, sweep = "log" }"#,
        r#"signal = { kind = "filtered_noise", std = 1.0, cutoff_hz = 5.0, taps = 101 }"#,
        r#"signal = { kind = "cubic_chain", min = -135.0, max = 135.0, segments = 12, min_duration_secs = 0.5, max_duration_secs = 2.0, min_step = 20.0 }"#,
        r#"signal = { kind = "trapezoid", points = [0.0, 90.0, -45.0], max_velocity_per_sec = 60.0, max_accel_per_sec2 = 120.0, dwell_secs = 0.5 }"#,
        r#"signal = { kind = "sum", signals = [{ kind = "constant", value = 0.5 }, { kind = "filtered_noise", std = 0.1, cutoff_hz = 2.0 }] }"#,
        r#"signal = { kind = "concat", after = "repeat", parts = [{ duration_secs = 1.0, signal = { kind = "constant", value = 0.0 } }, { duration_secs = 3.0, signal = { kind = "rbs", low = -1.0, high = 1.0, switch_probability = 0.05 } }] }"#,
        r#"signal = { kind = "staircase", start = 0.0, step = 0.2, step_duration_secs = 1.0, count = 5 }"#,
        r#"signal = { kind = "steps", values = [0.0, 1.0, -1.0], hold_secs = 1.0, repeat = true }"#,
        r#"signal = { kind = "sum", signals = [{ kind = "chirp", amplitude = 1.0, f0_hz = 0.5, f1_hz = 5.0, duration_secs = 2.0 }, { kind = "aprbs", order = 5, low = 0.0, high = 0.1 }] }"#,
    ];

    #[derive(Deserialize)]
    struct Entry {
        signal: SignalSpec,
    }

    fn parse(line: &str) -> std::result::Result<SignalSpec, String> {
        toml::from_str::<Entry>(line)
            .map(|e| e.signal)
            .map_err(|e| e.to_string())
    }

    fn check() -> Check<'static> {
        Check {
            path: std::path::Path::new("scenario.toml"),
            text: None,
        }
    }

    fn gen(s: &SignalSpec, seed: u64) -> Vec<f64> {
        s.generate(
            2000,
            0.01,
            1.0,
            &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed),
        )
    }

    #[test]
    fn every_example_parses_validates_round_trips_and_generates_finite_samples() {
        for line in EXAMPLES {
            let s = parse(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            s.validate(&check(), "signal")
                .unwrap_or_else(|e| panic!("{line}: {e}"));
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(
                serde_json::from_str::<SignalSpec>(&json).unwrap(),
                s,
                "{line}"
            );
            assert!(gen(&s, 1).iter().all(|v| v.is_finite()), "{line}");
        }
    }

    #[test]
    fn same_seed_bit_identical_and_random_kinds_differ_across_seeds() {
        let random = [
            "\"rbs\"",
            "\"aprbs\"",
            "\"filtered_noise\"",
            "\"cubic_chain\"",
        ];
        for line in EXAMPLES {
            let s = parse(line).unwrap();
            let (a, b) = (gen(&s, 11), gen(&s, 11));
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{line}"
            );
            let is_random = random.iter().any(|r| line.contains(r));
            assert_eq!(gen(&s, 12) != a, is_random, "{line}");
        }
    }

    #[test]
    fn readme_signal_lines_parse_and_validate() {
        let lines: Vec<&str> = include_str!("../../README.md")
            .lines()
            .filter(|l| l.starts_with("signal = {"))
            .collect();
        assert!(lines.len() >= 12);
        for line in lines {
            let line = line.split("  #").next().unwrap_or(line);
            let s = parse(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            s.validate(&check(), "signal")
                .unwrap_or_else(|e| panic!("{line}: {e}"));
        }
    }

    #[test]
    fn bad_parameters_are_rejected_at_their_key() {
        let bad = [
            (
                r#"signal = { kind = "prbs", order = 1, low = 0.0, high = 1.0 }"#,
                "signal.order",
            ),
            (
                r#"signal = { kind = "prbs", order = 25, low = 0.0, high = 1.0 }"#,
                "signal.order",
            ),
            (
                r#"signal = { kind = "prbs", order = 5, clock_samples = 0, low = 0.0, high = 1.0 }"#,
                "signal.clock_samples",
            ),
            (
                r#"signal = { kind = "aprbs", order = 5, low = 1.0, high = 0.0 }"#,
                "signal.high",
            ),
            (
                r#"signal = { kind = "gcps", amplitude = 1.0, first_width_samples = 0, growth_samples = 1 }"#,
                "signal.first_width_samples",
            ),
            (
                r#"signal = { kind = "multisine", amplitude = 1.0, period_samples = 100, odd_up_to = 51 }"#,
                "signal.period_samples",
            ),
            (
                r#"signal = { kind = "multisine", amplitude = 1.0, period_samples = 100, odd_up_to = 5, up_to = 3 }"#,
                "signal",
            ),
            (
                r#"signal = { kind = "multisine", amplitude = 1.0, period_samples = 100, harmonics = [3, 2] }"#,
                "signal.harmonics",
            ),
            (
                r#"signal = { kind = "multisine", amplitude = 1.0, harmonics = [1] }"#,
                "signal",
            ),
            (
                r#"signal = { kind = "multisine", amplitude = 1.0, period_samples = 100, harmonics = [1, 2], amplitudes = [1.0] }"#,
                "signal.amplitudes",
            ),
            (
                r#"signal = { kind = "chirp", amplitude = 1.0, f0_hz = 0.0, f1_hz = 1.0, sweep = "log" }"#,
                "signal.f0_hz",
            ),
            (
                r#"signal = { kind = "filtered_noise", std = 1.0, cutoff_hz = 5.0, taps = 100 }"#,
                "signal.taps",
            ),
            (
                r#"signal = { kind = "filtered_noise", std = -1.0, cutoff_hz = 5.0 }"#,
                "signal.std",
            ),
            (
                r#"signal = { kind = "cubic_chain", min = 1.0, max = -1.0, segments = 3, min_duration_secs = 1.0, max_duration_secs = 2.0 }"#,
                "signal.max",
            ),
            (
                r#"signal = { kind = "cubic_chain", min = -1.0, max = 1.0, segments = 3, min_duration_secs = 1.0, max_duration_secs = 2.0, min_step = 1.5 }"#,
                "signal.min_step",
            ),
            (
                r#"signal = { kind = "cubic_chain", min = -1.0, max = 1.0, segments = 3, min_duration_secs = 3.0, max_duration_secs = 2.0 }"#,
                "signal.max_duration_secs",
            ),
            (
                r#"signal = { kind = "trapezoid", points = [0.0, 1.0], max_velocity_per_sec = 0.0, max_accel_per_sec2 = 1.0 }"#,
                "signal.max_velocity_per_sec",
            ),
            (
                r#"signal = { kind = "sum", signals = [] }"#,
                "signal.signals",
            ),
            (
                r#"signal = { kind = "sum", signals = [{ kind = "rbs", low = 0.0, high = 1.0, switch_probability = 2.0 }] }"#,
                "signal.signals[0].switch_probability",
            ),
            (
                r#"signal = { kind = "concat", parts = [{ duration_secs = 0.0, signal = { kind = "constant", value = 1.0 } }] }"#,
                "signal.parts[0].duration_secs",
            ),
            (
                r#"signal = { kind = "concat", parts = [{ duration_secs = 1.0, signal = { kind = "gcps", amplitude = 1.0, first_width_samples = 0, growth_samples = 0 } }] }"#,
                "signal.parts[0].signal.first_width_samples",
            ),
            (
                r#"signal = { kind = "staircase", start = 0.0, step = 1.0, step_duration_secs = 1.0, count = 0 }"#,
                "signal.count",
            ),
            (
                r#"signal = { kind = "steps", values = [], hold_secs = 1.0 }"#,
                "signal.values",
            ),
        ];
        for (line, key) in bad {
            let s = parse(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            match s.validate(&check(), "signal") {
                Err(crate::error::Error::Invalid { key: k, .. }) => assert_eq!(k, key, "{line}"),
                other => panic!("{line}: expected an error at {key}, got {other:?}"),
            }
        }
    }

    #[test]
    fn former_panic_inputs_are_errors_of_check_at_their_key() {
        let bad = [
            (
                r#"signal = { kind = "levels", levels = [] }"#,
                "signal.levels",
            ),
            (
                r#"signal = { kind = "cubic", points = [] }"#,
                "signal.points",
            ),
            (
                r#"signal = { kind = "steps", values = [], hold_secs = 1.0 }"#,
                "signal.values",
            ),
            (
                r#"signal = { kind = "rbs", low = 0.0, high = 1.0, switch_probability = 1.5 }"#,
                "signal.switch_probability",
            ),
            (
                r#"signal = { kind = "rbs", low = 0.0, high = 1.0, switch_probability = nan }"#,
                "signal.switch_probability",
            ),
            (
                r#"signal = { kind = "cubic_chain", min = nan, max = 1.0, segments = 3, min_duration_secs = 1.0, max_duration_secs = 2.0 }"#,
                "signal.min",
            ),
            (
                r#"signal = { kind = "cubic_chain", min = 1.0, max = -1.0, segments = 3, min_duration_secs = 1.0, max_duration_secs = 2.0 }"#,
                "signal.max",
            ),
            (
                r#"signal = { kind = "sum", signals = [{ kind = "levels", levels = [] }] }"#,
                "signal.signals[0].levels",
            ),
        ];
        for (line, key) in bad {
            let s = parse(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            let result = std::panic::catch_unwind(|| s.check(&check(), "signal"));
            match result {
                Ok(Err(crate::error::Error::Invalid { key: k, .. })) => {
                    assert_eq!(k, key, "{line}")
                }
                Ok(other) => panic!("{line}: expected an error at {key}, got {other:?}"),
                Err(_) => panic!("{line}: check panicked"),
            }
        }
    }

    #[test]
    fn a_checked_signal_generates_what_its_spec_generates() {
        for line in EXAMPLES {
            let s = parse(line).unwrap();
            let v = s.check(&check(), "signal").unwrap();
            assert_eq!(v.spec(), &s);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
            let a = v.generate(500, 0.01, 2.0, &mut rng);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
            let b = s.generate(500, 0.01, 2.0, &mut rng);
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{line}"
            );
        }
    }

    #[test]
    fn unknown_fields_are_rejected_in_every_kind() {
        for line in EXAMPLES {
            let typo = line.replacen("kind = ", "bogus_field = 1, kind = ", 1);
            let err = parse(&typo)
                .err()
                .unwrap_or_else(|| panic!("accepted {typo}"));
            assert!(err.contains("bogus_field"), "{typo}: {err}");
        }
    }

    #[test]
    fn schema_lists_every_kind() {
        let schema = serde_json::to_string(&schemars::schema_for!(SignalSpec)).unwrap();
        for kind in [
            "prbs",
            "aprbs",
            "gcps",
            "multisine",
            "chirp",
            "filtered_noise",
            "cubic_chain",
            "trapezoid",
            "sum",
            "concat",
            "staircase",
            "steps",
        ] {
            assert!(schema.contains(&format!("\"{kind}\"")), "{kind}");
        }
    }
}
