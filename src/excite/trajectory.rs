//! Reference trajectories for joints: point-to-point moves that start and stop at rest, as a
//! robot program would command them. Random chains give sudden reversals and speed changes
//! over the whole joint range for identifying friction and inertia.

use rand::Rng;

use crate::bounded::clamp;
use crate::scenario::signal::trajectory::{CubicChain, Trapezoid};

/// Value of the zero-end-velocity cubic chain through `[time_secs, value]` points at `t`;
/// the first value before the first time, the last after the last.
pub fn cubic_at(points: &[[f64; 2]], t: f64) -> f64 {
    let Some(first) = points.first() else {
        return 0.0;
    };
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

impl CubicChain {
    /// The chain's `[time_secs, value]` knots, covering at least `until_secs`.
    pub(super) fn knots(&self, until_secs: f64, rng: &mut impl Rng) -> Vec<[f64; 2]> {
        let (lo, hi) = (self.min, self.max);
        let q = self.start.unwrap_or(0.5 * (lo + hi));
        let mut q = clamp(q, lo, hi);
        let mut t = 0.0;
        let mut knots = vec![[t, q]];
        while knots.len() <= self.segments || t < until_secs {
            // Allowed targets: [lo, q - step] and [q + step, hi].
            let step = self.min_step.max(0.0);
            let below = (q - step - lo).max(0.0);
            let above = (hi - q - step).max(0.0);
            let u = rng.random::<f64>() * (below + above);
            q = if below + above <= 0.0 {
                if q - lo > hi - q {
                    lo
                } else {
                    hi
                }
            } else if u < below {
                lo + u
            } else {
                q + step + (u - below)
            };
            q = clamp(q, lo, hi);
            let d = self.min_duration_secs
                + (self.max_duration_secs - self.min_duration_secs) * rng.random::<f64>();
            t += d.max(f64::MIN_POSITIVE);
            knots.push([t, q]);
        }
        knots
    }

    pub(super) fn generate(&self, n: usize, ts_secs: f64, rng: &mut impl Rng) -> Vec<f64> {
        let knots = self.knots(n as f64 * ts_secs, rng);
        (0..n)
            .map(|k| clamp(cubic_at(&knots, k as f64 * ts_secs), self.min, self.max))
            .collect()
    }
}

impl Trapezoid {
    /// Duration of a rest-to-rest move over distance `d`.
    pub fn move_secs(&self, d: f64) -> f64 {
        let (v, a) = (self.max_velocity_per_sec, self.max_accel_per_sec2);
        if d * a >= v * v {
            d / v + v / a
        } else {
            2.0 * (d / a).sqrt()
        }
    }

    /// Position `tau` seconds into a move of signed length `delta`.
    fn move_at(&self, delta: f64, tau: f64) -> f64 {
        let (v, a) = (self.max_velocity_per_sec, self.max_accel_per_sec2);
        let d = delta.abs();
        let total = self.move_secs(d);
        let tau = clamp(tau, 0.0, total);
        let vp = v.min((d * a).sqrt());
        let ta = vp / a;
        let s = if tau < ta {
            0.5 * a * tau * tau
        } else if tau <= total - ta {
            0.5 * a * ta * ta + vp * (tau - ta)
        } else {
            let r = total - tau;
            d - 0.5 * a * r * r
        };
        delta.signum() * clamp(s, 0.0, d)
    }

    pub(super) fn generate(&self, n: usize, ts_secs: f64) -> Vec<f64> {
        let Some(&first) = self.points.first() else {
            return vec![0.0; n];
        };
        // (start time, from, to, move duration) per move.
        let mut moves = Vec::new();
        let mut t = self.dwell_secs;
        for w in self.points.windows(2) {
            let dur = self.move_secs((w[1] - w[0]).abs());
            moves.push((t, w[0], w[1], dur));
            t += dur + self.dwell_secs;
        }
        (0..n)
            .map(|k| {
                let tk = k as f64 * ts_secs;
                match moves.iter().rev().find(|m| m.0 <= tk) {
                    Some(&(t0, q0, q1, _)) => q0 + self.move_at(q1 - q0, tk - t0),
                    None => first,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn chain() -> CubicChain {
        CubicChain {
            min: -135.0,
            max: 135.0,
            start: None,
            segments: 12,
            min_duration_secs: 0.4,
            max_duration_secs: 2.0,
            min_step: 20.0,
        }
    }

    #[test]
    fn cubic_chain_is_smooth_at_knots_and_stays_in_range() {
        for seed in 0..20 {
            let c = chain();
            let knots = c.knots(0.0, &mut ChaCha8Rng::seed_from_u64(seed));
            assert!(knots.len() > 12, "at least 12 segments");
            let end = knots[knots.len() - 1][0];
            let eps = 1e-6;
            for &[tk, qk] in &knots[1..knots.len() - 1] {
                let (a, b, m) = (
                    cubic_at(&knots, tk - eps),
                    cubic_at(&knots, tk + eps),
                    cubic_at(&knots, tk),
                );
                assert!((m - qk).abs() < 1e-9, "passes the knot");
                assert!(
                    (a - qk).abs() < 1e-6 && (b - qk).abs() < 1e-6,
                    "position continuous at {tk}"
                );
                // One-sided velocities both vanish: continuous (and zero) velocity.
                assert!(
                    ((qk - a) / eps).abs() < 1e-2 && ((b - qk) / eps).abs() < 1e-2,
                    "velocity at {tk}"
                );
            }
            // Sampled: never outside the range, and the sampled velocity changes little
            // across each knot (no velocity jump).
            let ts = 1e-3;
            let n = (end / ts) as usize;
            let x = c.generate(n, ts, &mut ChaCha8Rng::seed_from_u64(seed));
            assert!(x.iter().all(|v| (-135.0..=135.0).contains(v)));
            let v: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]) / ts).collect();
            for &[tk, _] in &knots[1..knots.len() - 1] {
                let k = (tk / ts) as usize;
                // |v| <= a_max * 3 ts within two samples, a_max = 6 * range / T_min^2.
                let bound = 6.0 * 270.0 / (0.4 * 0.4) * 3.0 * ts;
                if k + 2 < v.len() && k > 1 {
                    assert!(
                        v[k - 1].abs() < bound && v[k + 1].abs() < bound,
                        "speed near knot {tk}: {} {}",
                        v[k - 1],
                        v[k + 1]
                    );
                }
            }
            // Reversals: the sign of the move changes between consecutive segments.
            let moves: Vec<f64> = knots.windows(2).map(|w| w[1][1] - w[0][1]).collect();
            let reversals = moves.windows(2).filter(|m| m[0] * m[1] < 0.0).count();
            assert!(reversals >= 4, "seed {seed}: {reversals} reversals");
            assert!(moves.iter().all(|m| m.abs() >= 20.0 - 1e-9), "min_step");
        }
    }

    #[test]
    fn cubic_chain_covers_the_record() {
        let x = chain().knots(100.0, &mut ChaCha8Rng::seed_from_u64(3));
        assert!(x[x.len() - 1][0] >= 100.0 && x.len() > 50);
    }

    #[test]
    fn cubic_chain_same_seed_same_samples_other_seed_differs() {
        let a = chain().generate(3000, 0.01, &mut ChaCha8Rng::seed_from_u64(7));
        let b = chain().generate(3000, 0.01, &mut ChaCha8Rng::seed_from_u64(7));
        let c = chain().generate(3000, 0.01, &mut ChaCha8Rng::seed_from_u64(8));
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_ne!(a, c);
    }

    #[test]
    fn trapezoid_respects_limits_and_reaches_way_points() {
        let tr = Trapezoid {
            points: vec![0.0, 90.0, 80.0, -30.0],
            max_velocity_per_sec: 60.0,
            max_accel_per_sec2: 120.0,
            dwell_secs: 0.5,
        };
        let ts = 1e-3;
        // Move 1: 90 > v^2/a = 30, trapezoidal: 90/60 + 60/120 = 2 s. Move 2: 10 < 30,
        // triangular: 2 sqrt(10/120). Move 3: 110: 110/60 + 0.5.
        assert!((tr.move_secs(90.0) - 2.0).abs() < 1e-12);
        assert!((tr.move_secs(10.0) - 2.0 * (10.0f64 / 120.0).sqrt()).abs() < 1e-12);
        let x = tr.generate(8000, ts);
        let at = |t: f64| x[(t / ts).round() as usize];
        assert_eq!(at(0.0), 0.0);
        assert!((at(2.5) - 90.0).abs() < 1e-9 && (at(2.9) - 90.0).abs() < 1e-9);
        let t3 = 3.0 + 2.0 * (10.0f64 / 120.0).sqrt();
        assert!(
            (at(t3 + 0.25) - 80.0).abs() < 1e-9,
            "dwells at the way-point"
        );
        assert_eq!(x[7999], -30.0);
        let v: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]) / ts).collect();
        assert!(v.iter().all(|s| s.abs() <= 60.0 + 1e-6));
        assert!(
            v.iter().any(|s| (s - 60.0).abs() < 0.2),
            "cruises at full speed"
        );
        let acc: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]) / ts).collect();
        assert!(
            acc.iter().all(|a| a.abs() <= 120.0 + 1e-3),
            "{:?}",
            acc.iter().cloned().fold(0.0, f64::max)
        );
        // The short move peaks at sqrt(d a) < v_max.
        let peak2 = v[(3.0 / ts) as usize..(t3 / ts) as usize]
            .iter()
            .fold(0.0f64, |m, s| m.max(s.abs()));
        assert!((peak2 - (10.0f64 * 120.0).sqrt()).abs() < 0.2, "{peak2}");
    }
}
