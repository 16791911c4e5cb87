//! The B/F recursion `y(t) = sum_{j>=0} b_j x(t-j) - sum_{j>=1} f_j y(t-j)` (F monic), the
//! only implementation of it: plants step it sample by sample with its own delay lines,
//! batch filtering runs the same recursion over a record (reading the record itself as the
//! delay line), so both give the same bits.

/// A last-`len` history, newest first, readable as one contiguous slice: every value is
/// stored twice, at `head` and `head + len`, so `buf[head..head + len]` is always in order
/// without shifting on each push.
#[derive(Clone, Debug)]
struct DelayLine {
    buf: Vec<f64>,
    head: usize,
    len: usize,
}

impl DelayLine {
    fn new(len: usize) -> Self {
        Self {
            buf: vec![0.0; 2 * len],
            head: 0,
            len,
        }
    }

    /// Makes `x` the newest value, dropping the oldest.
    fn push(&mut self, x: f64) {
        if self.len == 0 {
            return;
        }
        self.head = if self.head == 0 {
            self.len - 1
        } else {
            self.head - 1
        };
        self.buf[self.head] = x;
        self.buf[self.head + self.len] = x;
    }

    /// `[newest, .., oldest]`.
    fn values(&self) -> &[f64] {
        &self.buf[self.head..self.head + self.len]
    }

    fn clear(&mut self) {
        self.buf.iter_mut().for_each(|v| *v = 0.0);
        self.head = 0;
    }
}

/// `y = B/F x` as a running filter from rest, with `F` monic (`f[0] = 1`, not read).
/// Pre-start samples are zero, so a free run equals filtering with zero initial conditions.
#[derive(Clone, Debug)]
pub struct BfFilter {
    b: Vec<f64>,
    f: Vec<f64>,
    /// `x(t), x(t-1), .., x(t-len(B)+1)` once the current input is pushed.
    x: DelayLine,
    /// `y(t-1), .., y(t-len(F)+1)`.
    y: DelayLine,
}

impl BfFilter {
    /// The filter `b / f` at rest. `f` must be monic; callers validate it (model checks), as
    /// the recursion only reads `f[1..]`. An empty `f` is read as `1`.
    pub fn new(b: &[f64], f: &[f64]) -> Self {
        Self {
            b: b.to_vec(),
            f: f.to_vec(),
            x: DelayLine::new(b.len()),
            y: DelayLine::new(f.len().saturating_sub(1)),
        }
    }

    /// Advances one sample with input `x` and returns `y(t)`. The products are accumulated
    /// in the order `b_0 x(t), b_1 x(t-1), .., then - f_1 y(t-1), - f_2 y(t-2), ..`.
    pub fn step(&mut self, x: f64) -> f64 {
        self.x.push(x);
        let y = recursion(
            &self.b,
            &self.f,
            self.x.values().iter(),
            self.y.values().iter(),
        );
        self.y.push(y);
        y
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.x.clear();
        self.y.clear();
    }

    /// `b / f` applied to a whole record from rest (the recursion of [`BfFilter::step`]).
    pub fn filter(b: &[f64], f: &[f64], x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; x.len()];
        Self::filter_into(b, f, x, &mut out);
        out
    }

    /// [`BfFilter::filter`] into a preallocated buffer of the same length as `x` (extra
    /// entries of `out` are left untouched). The record is its own delay line: the same
    /// recursion reads `x(t), x(t-1), ..` and `y(t-1), ..` backwards from sample t, so the
    /// result is bit-for-bit that of [`BfFilter::step`] for finite coefficients (pre-start
    /// terms are skipped rather than added as `c * 0`, which leaves every sum unchanged).
    pub fn filter_into(b: &[f64], f: &[f64], x: &[f64], out: &mut [f64]) {
        let n = x.len().min(out.len());
        for t in 0..n {
            out[t] = recursion(b, f, x[..=t].iter().rev(), out[..t].iter().rev());
        }
    }
}

/// The B/F recursion of one sample from the histories `x(t), x(t-1), ..` and
/// `y(t-1), y(t-2), ..` (newest first; shorter histories stand for zeros before the start).
#[inline]
fn recursion<'a>(
    b: &[f64],
    f: &[f64],
    x_newest_first: impl Iterator<Item = &'a f64>,
    y_newest_first: impl Iterator<Item = &'a f64>,
) -> f64 {
    let mut acc = 0.0;
    for (c, v) in b.iter().zip(x_newest_first) {
        acc += c * v;
    }
    for (c, v) in f.iter().skip(1).zip(y_newest_first) {
        acc -= c * v;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Impulse response of `y(t) = 1.5 y(t-1) - 0.7 y(t-2) + x(t-1) + 0.5 x(t-2)`, worked
    /// by hand: h0 = 0, h1 = 1, h2 = 1.5 + 0.5 = 2, h3 = 1.5*2 - 0.7*1 = 2.3,
    /// h4 = 1.5*2.3 - 0.7*2 = 2.05, h5 = 1.5*2.05 - 0.7*2.3 = 1.465.
    #[test]
    fn impulse_response_of_a_second_order_system_matches_the_hand_computation() {
        let (b, f) = ([0.0, 1.0, 0.5], [1.0, -1.5, 0.7]);
        let mut s = BfFilter::new(&b, &f);
        let h: Vec<f64> = (0..6)
            .map(|t| s.step(if t == 0 { 1.0 } else { 0.0 }))
            .collect();
        let expected = [0.0, 1.0, 2.0, 2.3, 2.05, 1.465];
        for (t, (got, want)) in h.iter().zip(expected).enumerate() {
            assert!((got - want).abs() < 1e-12, "h{t} = {got}, expected {want}");
        }
    }

    /// Stepping, batch filtering and the textbook direct form (written out here with
    /// explicit indices) agree to the last bit on an irregular input, also after a reset.
    #[test]
    fn step_batch_and_direct_form_agree_bit_for_bit() {
        let (b, f) = ([0.2, -0.1, 0.05, 0.3], [1.0, -0.9, 0.2]);
        let x: Vec<f64> = (0..300)
            .map(|t| ((t * 7919) % 23) as f64 / 7.0 - 1.3)
            .collect();
        let mut direct = vec![0.0; x.len()];
        for t in 0..x.len() {
            let mut acc = 0.0;
            for (j, c) in b.iter().enumerate().take(t + 1) {
                acc += c * x[t - j];
            }
            for (j, c) in f.iter().enumerate().skip(1).take(t) {
                acc -= c * direct[t - j];
            }
            direct[t] = acc;
        }
        let batch = BfFilter::filter(&b, &f, &x);
        let mut s = BfFilter::new(&b, &f);
        let _ = s.step(5.0);
        s.reset();
        let stepped: Vec<f64> = x.iter().map(|v| s.step(*v)).collect();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&batch), bits(&direct));
        assert_eq!(bits(&stepped), bits(&direct));
    }

    #[test]
    fn fir_and_pure_gain_filters() {
        assert_eq!(
            BfFilter::filter(&[0.0, 2.0], &[1.0], &[1.0, 2.0, 3.0]),
            vec![0.0, 2.0, 4.0]
        );
        assert_eq!(BfFilter::filter(&[3.0], &[], &[1.0, -1.0]), vec![3.0, -3.0]);
        assert!(BfFilter::filter(&[], &[1.0, 0.5], &[1.0, 1.0])
            .iter()
            .all(|v| *v == 0.0));
    }
}
