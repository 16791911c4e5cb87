//! The cost of generating each excitation signal kind: buffers, operations and the key that
//! drives them.

use super::{mul, samples_of, sum, u};
use crate::scenario::signal::{Concat, CubicChain, Multisine, SignalSpec, Staircase, Sum};

/// A per-sample factor (taps, harmonics, knots, way-points) at or above this is blamed for
/// a signal's cost instead of the record's duration.
const PER_SAMPLE_BLAME: u64 = 1000;

/// Cost of generating one signal of `n` samples: buffers besides its output, operations,
/// and the key of what drives them.
pub(super) struct SignalCost {
    pub(super) bytes: u64,
    pub(super) ops: u64,
    pub(super) key: String,
}

impl SignalCost {
    /// `per_sample` operations per sample driven by the field `factor_key`, plus `extra`.
    fn per_sample(n: u64, per_sample: u64, extra: u64, factor_key: String, duration: &str) -> Self {
        Self {
            bytes: 0,
            ops: sum([mul(&[n, per_sample.max(1)]), extra]),
            key: if per_sample >= PER_SAMPLE_BLAME {
                factor_key
            } else {
                duration.to_string()
            },
        }
    }

    fn with_bytes(mut self, bytes: u64) -> Self {
        self.bytes = bytes;
        self
    }
}

/// Harmonic count of a multisine and the key that sets it, without listing them.
fn harmonic_count(m: &Multisine, key: &str) -> (u64, String) {
    match (&m.harmonics, m.odd_up_to, m.up_to) {
        (Some(h), _, _) => (u(h.len()), format!("{key}.harmonics")),
        (None, Some(top), _) => (u64::from(top).div_ceil(2), format!("{key}.odd_up_to")),
        (None, None, Some(top)) => (u64::from(top), format!("{key}.up_to")),
        _ => (0, format!("{key}.harmonics")),
    }
}

/// The cost of `s` over `n` samples at sample time `ts`, its fields under `key`.
pub(super) fn signal_cost(
    s: &SignalSpec,
    n: u64,
    ts: f64,
    key: &str,
    duration: &str,
) -> SignalCost {
    let field = |f: &str| format!("{key}.{f}");
    let simple = || SignalCost::per_sample(n, 1, 0, String::new(), duration);
    match s {
        SignalSpec::Constant { .. }
        | SignalSpec::Step { .. }
        | SignalSpec::Rbs { .. }
        | SignalSpec::Chirp(_)
        | SignalSpec::Gcps(_)
        | SignalSpec::Steps(_) => simple(),
        SignalSpec::Levels { levels: p } | SignalSpec::Cubic { points: p } => {
            let name = if matches!(s, SignalSpec::Levels { .. }) {
                "levels"
            } else {
                "points"
            };
            SignalCost::per_sample(n, u(p.len()), 0, field(name), duration)
        }
        SignalSpec::Trapezoid(t) => {
            SignalCost::per_sample(n, u(t.points.len()), 0, field("points"), duration)
                .with_bytes(mul(&[u(t.points.len()), 32]))
        }
        SignalSpec::Prbs(p) => {
            let period = 1u64.checked_shl(p.order).unwrap_or(u64::MAX);
            SignalCost::per_sample(n, 1, p.shift_clocks.min(period), String::new(), duration)
                .with_bytes(n)
        }
        SignalSpec::Aprbs(p) => {
            let period = 1u64.checked_shl(p.order).unwrap_or(u64::MAX);
            SignalCost::per_sample(n, 2, period, String::new(), duration).with_bytes(n)
        }
        SignalSpec::Staircase(st) => staircase_cost(st, n, key, duration),
        SignalSpec::Multisine(m) => multisine_cost(m, n, key, duration),
        SignalSpec::FilteredNoise(f) => {
            let taps = u(f.taps);
            SignalCost::per_sample(n, taps, taps, field("taps"), duration)
                .with_bytes(mul(&[sum([n, mul(&[taps, 3])]), 8]))
        }
        SignalSpec::CubicChain(c) => cubic_chain_cost(c, n, ts, key, duration),
        SignalSpec::Sum(sm) => sum_cost(sm, n, ts, key, duration),
        SignalSpec::Concat(cc) => concat_cost(cc, n, ts, key, duration),
    }
}

/// A staircase: its steps are listed once, blamed when there are more than samples.
fn staircase_cost(st: &Staircase, n: u64, key: &str, duration: &str) -> SignalCost {
    let count = u(st.count);
    let mut c =
        SignalCost::per_sample(n, 1, count, String::new(), duration).with_bytes(mul(&[count, 8]));
    if count >= n.max(PER_SAMPLE_BLAME) {
        c.key = format!("{key}.count");
    }
    c
}

/// A multisine: every harmonic per sample, and a period longer than the record generated
/// whole to find its peak.
fn multisine_cost(m: &Multisine, n: u64, key: &str, duration: &str) -> SignalCost {
    let (h, h_key) = harmonic_count(m, key);
    let period = m.period_samples.map_or(0, u);
    let extra = if period > n { period } else { 0 };
    let mut c = SignalCost::per_sample(n, h, mul(&[extra, h]), h_key, duration)
        .with_bytes(sum([mul(&[h, 12]), mul(&[extra, 8])]));
    if extra > n && extra >= PER_SAMPLE_BLAME && extra >= h {
        c.key = format!("{key}.period_samples");
    }
    c
}

/// A cubic chain: each sample searches its knots from the first.
fn cubic_chain_cost(c: &CubicChain, n: u64, ts: f64, key: &str, duration: &str) -> SignalCost {
    let segments = u(c.segments).saturating_add(1);
    let covering = if c.min_duration_secs > 0.0 {
        samples_of(n as f64 * ts, c.min_duration_secs).saturating_add(1)
    } else {
        0
    };
    let knots = segments.max(covering);
    let knot_key = if segments >= covering {
        format!("{key}.segments")
    } else {
        format!("{key}.min_duration_secs")
    };
    SignalCost::per_sample(n, knots, knots, knot_key, duration).with_bytes(mul(&[knots, 16]))
}

/// A sum: every part over the whole record.
fn sum_cost(sm: &Sum, n: u64, ts: f64, key: &str, duration: &str) -> SignalCost {
    let parts: Vec<SignalCost> = sm
        .signals
        .iter()
        .enumerate()
        .map(|(i, c)| signal_cost(c, n, ts, &format!("{key}.signals[{i}]"), duration))
        .collect();
    combine(parts, n, duration)
}

/// A concatenation: each part over its own stretch of the record.
fn concat_cost(cc: &Concat, n: u64, ts: f64, key: &str, duration: &str) -> SignalCost {
    let (mut t, mut done) = (0.0, 0u64);
    let mut parts = Vec::with_capacity(cc.parts.len());
    for (i, p) in cc.parts.iter().enumerate() {
        t += p.duration_secs;
        let end = samples_of(t, ts).min(n);
        let len = end.saturating_sub(done);
        done = done.max(end);
        let k = format!("{key}.parts[{i}].signal");
        parts.push(signal_cost(&p.signal, len, ts, &k, duration));
    }
    combine(parts, n, duration)
}

/// A composite signal: its parts' costs added, blamed on its most expensive part.
fn combine(parts: Vec<SignalCost>, n: u64, duration: &str) -> SignalCost {
    let key = parts
        .iter()
        .max_by_key(|c| c.ops)
        .map_or_else(|| duration.to_string(), |c| c.key.clone());
    SignalCost {
        bytes: sum(parts.iter().map(|c| c.bytes).chain([mul(&[n, 8])])),
        ops: sum(parts.iter().map(|c| c.ops).chain([n])),
        key,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filtered_noise_blames_its_taps_and_a_plain_signal_the_duration() {
        let noise: SignalSpec = toml::from_str(
            "kind = \"filtered_noise\"\nstd = 1.0\ncutoff_hz = 1.0\ntaps = 1000000001",
        )
        .unwrap();
        let c = signal_cost(&noise, 1000, 0.01, "s", "d");
        assert_eq!(c.key, "s.taps");
        assert!(c.ops >= 1_000_000_001_000);
        let c = signal_cost(&SignalSpec::Constant { value: 1.0 }, 1000, 0.01, "s", "d");
        assert_eq!((c.key.as_str(), c.ops), ("d", 1000));
    }
}
