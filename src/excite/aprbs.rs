//! Amplitude-modulated PRBS (APRBS): the PRBS decides *when* the level may change, the
//! generator decides the new level. It excites a nonlinear plant at many amplitudes while
//! keeping the PRBS's spread of hold times.

use rand::Rng;

use super::prbs::{bits, Lfsr};
use crate::scenario::signal::aprbs::Aprbs;

impl Aprbs {
    /// `n` samples; the register start (unless `shift_clocks` is given) and then every level
    /// come from `rng`.
    pub(super) fn generate(&self, n: usize, rng: &mut impl Rng) -> Vec<f64> {
        let shift = match self.shift_clocks {
            Some(s) => s,
            None => rng.random_range(0..Lfsr::new(self.order).period()),
        };
        let b = bits(self.order, self.clock_samples, shift, n);
        let mut level = 0.0;
        (0..n)
            .map(|k| {
                if k == 0 || b[k] != b[k - 1] {
                    level = self.low + (self.high - self.low) * rng.random::<f64>();
                }
                level
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::signal::Prbs;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn spec() -> Aprbs {
        Aprbs {
            order: 7,
            clock_samples: 3,
            shift_clocks: Some(4),
            low: -2.0,
            high: 5.0,
        }
    }

    #[test]
    fn aprbs_levels_in_range_and_change_only_at_prbs_switches() {
        let n = 2000;
        let x = spec().generate(n, &mut ChaCha8Rng::seed_from_u64(1));
        let p = Prbs {
            order: 7,
            clock_samples: 3,
            shift_clocks: 4,
            low: 0.0,
            high: 1.0,
        }
        .generate(n);
        assert!(x.iter().all(|v| (-2.0..=5.0).contains(v)));
        let mut changes = 0;
        for k in 1..n {
            let prbs_switch = p[k] != p[k - 1];
            let aprbs_change = x[k] != x[k - 1];
            assert!(
                !aprbs_change || prbs_switch,
                "level changed at {k} without a PRBS switch"
            );
            // A continuous uniform draw repeats a level with probability zero.
            assert_eq!(aprbs_change, prbs_switch, "sample {k}");
            changes += aprbs_change as usize;
        }
        assert!(changes > 100, "{changes}");
        // Levels spread over the range, not just two values.
        let (lo, hi) = x
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        assert!(lo < -1.5 && hi > 4.5, "{lo} {hi}");
    }

    /// Sample indices where the level changes.
    fn switches(x: &[f64]) -> Vec<usize> {
        (1..x.len()).filter(|&k| x[k] != x[k - 1]).collect()
    }

    #[test]
    fn aprbs_without_shift_draws_its_switching_instants_from_the_stream() {
        let free = Aprbs {
            shift_clocks: None,
            ..spec()
        };
        let a = free.generate(2000, &mut ChaCha8Rng::seed_from_u64(1));
        let b = free.generate(2000, &mut ChaCha8Rng::seed_from_u64(2));
        assert_ne!(switches(&a), switches(&b));
        // Still a PRBS clocking: changes only on clock boundaries.
        assert!(switches(&a).iter().all(|k| k % 3 == 0));
        // A fixed start keeps the instants whatever the stream.
        let p = spec().generate(2000, &mut ChaCha8Rng::seed_from_u64(1));
        let q = spec().generate(2000, &mut ChaCha8Rng::seed_from_u64(2));
        assert_eq!(switches(&p), switches(&q));
        assert_ne!(p, q);
    }

    #[test]
    fn aprbs_same_seed_same_samples_other_seed_differs() {
        let a = spec().generate(1000, &mut ChaCha8Rng::seed_from_u64(9));
        let b = spec().generate(1000, &mut ChaCha8Rng::seed_from_u64(9));
        let c = spec().generate(1000, &mut ChaCha8Rng::seed_from_u64(10));
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_ne!(a, c);
    }
}
