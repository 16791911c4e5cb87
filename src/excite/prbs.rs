//! Maximum-length binary sequences (MLS) from a Fibonacci linear feedback shift register.
//! Their flat spectrum and two-valued autocorrelation make them the classic input for
//! linear identification (MATLAB `idinput(..., 'prbs')`).

use crate::scenario::signal::prbs::Prbs;
pub use crate::scenario::signal::prbs::{MAX_ORDER, MIN_ORDER};

/// Feedback taps (exponents of a primitive polynomial x^n + ... + 1 over GF(2)) per order
/// 2..=24, from the standard maximal-LFSR tables (e.g. Xilinx XAPP 052). Tap `t` feeds back
/// bit `n - t` of the register; the unit test checks every period is 2^n - 1.
const TAPS: [&[u32]; 23] = [
    &[2, 1],
    &[3, 2],
    &[4, 3],
    &[5, 3],
    &[6, 5],
    &[7, 6],
    &[8, 6, 5, 4],
    &[9, 5],
    &[10, 7],
    &[11, 9],
    &[12, 11, 10, 4],
    &[13, 12, 11, 8],
    &[14, 13, 12, 2],
    &[15, 14],
    &[16, 15, 13, 4],
    &[17, 14],
    &[18, 11],
    &[19, 18, 17, 14],
    &[20, 17],
    &[21, 19],
    &[22, 21],
    &[23, 18],
    &[24, 23, 22, 17],
];

/// A Fibonacci LFSR of order `n`, started from the all-ones state so the sequence does not
/// depend on the seed: channels get decorrelated copies through `shift_clocks` instead.
#[derive(Clone, Debug)]
pub struct Lfsr {
    state: u32,
    order: u32,
    mask: u32,
}

impl Lfsr {
    /// `order` must lie in `MIN_ORDER..=MAX_ORDER` (checked by `validate`); others are clamped.
    pub fn new(order: u32) -> Self {
        let order = order.clamp(MIN_ORDER, MAX_ORDER);
        let mask = (1u32 << order) - 1;
        Self {
            state: mask,
            order,
            mask,
        }
    }

    /// Sequence period in clocks: 2^n - 1.
    pub fn period(&self) -> u64 {
        (1u64 << self.order) - 1
    }

    /// The current output bit, then one clock.
    pub fn next_bit(&mut self) -> bool {
        let out = self.state & 1 == 1;
        let taps = TAPS[(self.order - MIN_ORDER) as usize];
        let fb = taps
            .iter()
            .fold(0, |acc, t| acc ^ (self.state >> (self.order - t)))
            & 1;
        self.state = ((self.state >> 1) | (fb << (self.order - 1))) & self.mask;
        out
    }

    /// Skip `clocks` clocks (modulo the period).
    pub fn skip(&mut self, clocks: u64) {
        for _ in 0..clocks % self.period() {
            self.next_bit();
        }
    }
}

/// One bit per sample: the LFSR output held for `clock_samples` samples, after skipping
/// `shift_clocks` clocks. Shared by PRBS and APRBS so both switch at the same instants.
pub fn bits(order: u32, clock_samples: usize, shift_clocks: u64, n: usize) -> Vec<bool> {
    let mut lfsr = Lfsr::new(order);
    lfsr.skip(shift_clocks);
    let hold = clock_samples.max(1);
    let mut out = Vec::with_capacity(n);
    let mut bit = false;
    for k in 0..n {
        if k % hold == 0 {
            bit = lfsr.next_bit();
        }
        out.push(bit);
    }
    out
}

impl Prbs {
    pub(super) fn generate(&self, n: usize) -> Vec<f64> {
        bits(self.order, self.clock_samples, self.shift_clocks, n)
            .into_iter()
            .map(|b| if b { self.high } else { self.low })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_order_has_period_two_to_the_n_minus_one() {
        for order in MIN_ORDER..=MAX_ORDER {
            let mut lfsr = Lfsr::new(order);
            let start = lfsr.state;
            let mut period = 0u64;
            loop {
                lfsr.next_bit();
                period += 1;
                if lfsr.state == start || period > 1 << order {
                    break;
                }
            }
            assert_eq!(period, (1 << order) - 1, "order {order}");
        }
    }

    #[test]
    fn prbs_repeats_after_exactly_one_period_of_clocks() {
        for (order, clock) in [(3u32, 1usize), (5, 2), (7, 3), (10, 1)] {
            let p = ((1usize << order) - 1) * clock;
            let x = Prbs {
                order,
                clock_samples: clock,
                shift_clocks: 0,
                low: -1.0,
                high: 1.0,
            }
            .generate(3 * p);
            assert_eq!(x[..p], x[p..2 * p], "order {order}");
            assert_eq!(x[..p], x[2 * p..], "order {order}");
            // Not periodic with any shorter whole number of clocks.
            for q in (1..(1 << order) - 1).map(|c| c * clock) {
                assert_ne!(x[..p], x[q..q + p], "order {order}, shift {q}");
            }
        }
    }

    #[test]
    fn prbs_has_one_more_high_than_low_per_period() {
        for order in [2u32, 4, 7, 11, 16] {
            let p = (1usize << order) - 1;
            let x = Prbs {
                order,
                clock_samples: 1,
                shift_clocks: 0,
                low: 0.0,
                high: 1.0,
            }
            .generate(p);
            let highs = x.iter().filter(|&&v| v == 1.0).count();
            assert_eq!(highs, p - highs + 1, "order {order}");
        }
    }

    #[test]
    fn prbs_autocorrelation_is_two_valued() {
        for order in [3u32, 6, 9, 12] {
            let p = (1usize << order) - 1;
            let x = Prbs {
                order,
                clock_samples: 1,
                shift_clocks: 0,
                low: -1.0,
                high: 1.0,
            }
            .generate(p);
            for lag in 0..p {
                let r = (0..p).map(|i| x[i] * x[(i + lag) % p]).sum::<f64>() / p as f64;
                let want = if lag == 0 { 1.0 } else { -1.0 / p as f64 };
                assert!((r - want).abs() < 1e-12, "order {order} lag {lag}: {r}");
            }
        }
    }

    #[test]
    fn shift_clocks_gives_a_shifted_copy() {
        let spec = |shift| Prbs {
            order: 6,
            clock_samples: 2,
            shift_clocks: shift,
            low: -1.0,
            high: 1.0,
        };
        let x = spec(0).generate(400);
        let y = spec(5).generate(390);
        assert_eq!(x[10..], y[..]);
        assert_eq!(spec(63 + 5).generate(390), y, "shift wraps at the period");
    }
}
