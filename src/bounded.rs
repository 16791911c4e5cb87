//! Bounded values that cannot be invalid once constructed: a probability, and a clamp that is
//! total where `f64::clamp` panics (`min > max` or a NaN bound).

use rand::Rng;

/// A probability in `[0, 1]`, never NaN. The only constructor, [`Probability::new`], checks
/// the value, so [`Probability::sample`] cannot panic the way `Rng::random_bool` does on a
/// value outside `[0, 1]`.
///
/// ```compile_fail,E0603
/// // The field is private: a probability cannot be built without the check.
/// let p = plantbench::bounded::Probability(1.5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct Probability(f64);

impl Probability {
    /// `Some` for `p` in `[0, 1]`; `None` for anything else, NaN included.
    pub fn new(p: f64) -> Option<Self> {
        (0.0..=1.0).contains(&p).then_some(Self(p))
    }

    /// The value, in `[0, 1]`.
    pub fn get(self) -> f64 {
        self.0
    }

    /// `true` with this probability. Draws exactly what `rng.random_bool(p)` draws, so
    /// results are unchanged from code that called it directly.
    pub fn sample(self, rng: &mut impl Rng) -> bool {
        rng.random_bool(self.0)
    }
}

/// `x` limited to `[min, max]`, bit-identical to `x.clamp(min, max)` whenever that does not
/// panic. Total: a NaN bound does not limit, and with `min > max` the upper bound wins (as
/// the two comparisons fall). A NaN `x` stays NaN.
pub fn clamp(x: f64, min: f64, max: f64) -> f64 {
    let mut v = x;
    if v < min {
        v = min;
    }
    if v > max {
        v = max;
    }
    v
}

/// `x` limited to `[-limit, limit]`: [`clamp`] with a symmetric bound, so a negative or NaN
/// limit never panics. A value at or beyond a limit gives exactly that limit (`+inf` gives
/// `+limit`, `-inf` gives `-limit`). A NaN `x` stays NaN rather than becoming a full negative
/// command, so a non-finite controller output stays visible to the closed loop's divergence
/// check.
pub fn saturate(x: f64, limit: f64) -> f64 {
    clamp(x, -limit, limit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn saturate_keeps_nan_and_gives_exactly_the_limit_at_or_beyond_it() {
        assert!(saturate(f64::NAN, 2.0).is_nan());
        assert_eq!(saturate(f64::INFINITY, 2.0), 2.0);
        assert_eq!(saturate(f64::NEG_INFINITY, 2.0), -2.0);
        assert_eq!(saturate(2.0, 2.0), 2.0);
        assert_eq!(saturate(-2.0, 2.0), -2.0);
        assert_eq!(saturate(2.5, 2.0), 2.0);
        assert_eq!(saturate(-2.5, 2.0), -2.0);
        let inside = 2.0f64.next_down();
        assert_eq!(saturate(inside, 2.0), inside);
        assert_eq!(saturate(-inside, 2.0), -inside);
    }

    #[test]
    fn probability_rejects_everything_outside_the_unit_interval() {
        for p in [-0.1, 1.5, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(Probability::new(p).is_none(), "{p}");
        }
        for p in [0.0, 0.25, 1.0] {
            assert_eq!(Probability::new(p).map(Probability::get), Some(p));
        }
    }

    #[test]
    fn probability_draws_what_random_bool_draws() {
        let mut a = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut b = a.clone();
        for p in [0.0, 0.05, 0.5, 1.0] {
            let q = Probability::new(p).unwrap();
            for _ in 0..200 {
                assert_eq!(q.sample(&mut a), b.random_bool(p));
            }
        }
        assert_eq!(a.random::<u64>(), b.random::<u64>());
    }

    #[test]
    fn clamp_matches_std_where_std_is_defined_and_never_panics() {
        let xs = [
            -3.0,
            -1.0,
            -0.0,
            0.0,
            0.5,
            1.0,
            7.0,
            f64::NAN,
            f64::INFINITY,
        ];
        for &x in &xs {
            for (lo, hi) in [(-1.0, 1.0), (0.0, 0.0), (-2.0, 5.0)] {
                assert_eq!(clamp(x, lo, hi).to_bits(), x.clamp(lo, hi).to_bits());
            }
            for (lo, hi) in [(1.0, -1.0), (f64::NAN, 1.0), (-1.0, f64::NAN)] {
                let _ = clamp(x, lo, hi);
            }
            let _ = saturate(x, -2.0);
            let _ = saturate(x, f64::NAN);
        }
        assert_eq!(saturate(5.0, f64::NAN), 5.0);
        assert_eq!(clamp(0.0, 1.0, -1.0), -1.0);
    }
}
