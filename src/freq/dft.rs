//! The discrete Fourier transforms the estimators need: a record's transform at the bins of a
//! short grid (by folding the record onto the grid's length), one period's transform by FFT,
//! the mean of whole periods, and the checks every estimator makes of its records.

use std::f64::consts::TAU;

use nalgebra::Complex;

use crate::error::{Error, Result};

/// `X(k) = sum_t x_t e^{-2 pi i k t / n}` at each of `bins`, for a record `x` of any length:
/// the record is folded modulo `n` first, which is exact (the DTFT of the whole record at the
/// frequencies `k / n` cycles per sample) and costs `O(len + n |bins|)`.
pub(crate) fn folded_dft(x: &[f64], n: usize, bins: &[usize]) -> Vec<Complex<f64>> {
    if n == 0 {
        return vec![Complex::new(0.0, 0.0); bins.len()];
    }
    let mut folded = vec![0.0; n];
    for (t, v) in x.iter().enumerate() {
        folded[t % n] += v;
    }
    // Exact twiddles by integer index: no drift from a rotating phasor.
    let twiddle: Vec<Complex<f64>> = (0..n)
        .map(|m| Complex::from_polar(1.0, -TAU * m as f64 / n as f64))
        .collect();
    bins.iter()
        .map(|&k| {
            folded
                .iter()
                .enumerate()
                .map(|(t, v)| twiddle[(k % n) * t % n] * *v)
                .sum()
        })
        .collect()
}

/// A forward DFT of one length by FFT, planned once and reused: radix 2 for powers of two,
/// Bluestein's chirp transform (through a power-of-two FFT) for every other length. Written
/// here rather than taken from an FFT crate, whose dependency on `num-complex`'s default
/// features would rebuild every crate using it.
pub(crate) struct PeriodDft {
    /// The transform's length.
    pub(crate) len: usize,
    /// Radix-2 twiddles `e^{-2 pi i k / M}`, `k < M/2`, of the power-of-two length `M` used.
    twiddles: Vec<Complex<f64>>,
    /// Bluestein's chirp `e^{-i pi n^2 / len}` and the FFT of its conjugate's padded
    /// circulant; empty for a power-of-two length.
    chirp: Vec<Complex<f64>>,
    kernel: Vec<Complex<f64>>,
}

impl PeriodDft {
    /// A transform of `len` samples.
    pub(crate) fn new(len: usize) -> Self {
        let m = if len.is_power_of_two() {
            len
        } else {
            (2 * len.max(1) - 1).next_power_of_two()
        };
        let twiddles = (0..m / 2)
            .map(|k| Complex::from_polar(1.0, -TAU * k as f64 / m as f64))
            .collect();
        let mut dft = Self {
            len,
            twiddles,
            chirp: Vec::new(),
            kernel: Vec::new(),
        };
        if m != len {
            // n^2 mod 2 len keeps the chirp's angle exact for long records.
            let two_len = 2 * len as u128;
            dft.chirp = (0..len)
                .map(|n| {
                    let r = (n as u128 * n as u128 % two_len) as f64;
                    Complex::from_polar(1.0, -TAU * r / two_len as f64)
                })
                .collect();
            let mut kernel = vec![Complex::new(0.0, 0.0); m];
            for (n, c) in dft.chirp.iter().enumerate() {
                kernel[n] = c.conj();
                if n > 0 {
                    kernel[m - n] = c.conj();
                }
            }
            dft.radix2(&mut kernel);
            dft.kernel = kernel;
        }
        dft
    }

    /// In-place radix-2 FFT of a buffer of the planned power-of-two length.
    fn radix2(&self, x: &mut [Complex<f64>]) {
        let m = x.len();
        let bits = m.trailing_zeros();
        for i in 0..m {
            let j = i.reverse_bits() >> ((usize::BITS - bits) % usize::BITS);
            if m > 1 && j > i {
                x.swap(i, j);
            }
        }
        let mut half = 1;
        while half < m {
            let stride = m / (2 * half);
            for start in (0..m).step_by(2 * half) {
                for k in 0..half {
                    let t = self.twiddles[k * stride] * x[start + k + half];
                    x[start + k + half] = x[start + k] - t;
                    x[start + k] += t;
                }
            }
            half *= 2;
        }
    }

    /// `X(k) = sum_t x_t e^{-2 pi i k t / len}` for every `k < len` (`x` shorter than `len` is
    /// zero-padded, longer is cut).
    pub(crate) fn full(&self, x: &[f64]) -> Vec<Complex<f64>> {
        let sample = |t: usize| Complex::new(x.get(t).copied().unwrap_or(0.0), 0.0);
        if self.chirp.is_empty() {
            let mut buf: Vec<Complex<f64>> = (0..self.len).map(sample).collect();
            self.radix2(&mut buf);
            return buf;
        }
        // X(k) = chirp_k sum_n (x_n chirp_n) conj(chirp_{k-n}): a circular convolution.
        let m = self.kernel.len();
        let mut buf = vec![Complex::new(0.0, 0.0); m];
        for (n, c) in self.chirp.iter().enumerate() {
            buf[n] = sample(n) * c;
        }
        self.radix2(&mut buf);
        for (b, k) in buf.iter_mut().zip(&self.kernel) {
            // Conjugating around a forward FFT inverts it (the 1/m comes below).
            *b = (*b * k).conj();
        }
        self.radix2(&mut buf);
        let scale = 1.0 / m as f64;
        self.chirp
            .iter()
            .zip(&buf)
            .map(|(c, b)| c * b.conj() * scale)
            .collect()
    }

    /// [`PeriodDft::full`] at `bins` only (bins past the length are zero).
    pub(crate) fn at(&self, x: &[f64], bins: &[usize]) -> Vec<Complex<f64>> {
        let all = self.full(x);
        bins.iter()
            .map(|&k| all.get(k).copied().unwrap_or_default())
            .collect()
    }
}

/// The sample-wise mean of `count` whole periods of `period` samples starting at `start`.
/// The DFT is linear, so the DFT of this mean is the mean of the periods' DFTs.
pub(crate) fn period_mean(x: &[f64], start: usize, period: usize, count: usize) -> Vec<f64> {
    let mut mean = vec![0.0; period];
    for p in 0..count {
        let from = start + p * period;
        if let Some(chunk) = x.get(from..from + period) {
            for (m, v) in mean.iter_mut().zip(chunk) {
                *m += v;
            }
        }
    }
    let scale = 1.0 / count.max(1) as f64;
    mean.iter_mut().for_each(|m| *m *= scale);
    mean
}

/// Checks a sample time and records for `step`: the time positive and finite, each record
/// non-empty, finite and as long as the first. Returns that length.
pub(crate) fn check_records(step: &'static str, ts_secs: f64, records: &[&[f64]]) -> Result<usize> {
    if !(ts_secs.is_finite() && ts_secs > 0.0) {
        return Err(Error::signal(
            step,
            format!("sample time {ts_secs} s is not positive and finite"),
        ));
    }
    let n = records.first().map_or(0, |r| r.len());
    for (i, r) in records.iter().enumerate() {
        if r.len() != n {
            return Err(Error::signal(
                step,
                format!(
                    "signal {} has {} samples, the first has {n}: give records of one length",
                    i + 1,
                    r.len()
                ),
            ));
        }
        if let Some(t) = r.iter().position(|v| !v.is_finite()) {
            return Err(Error::signal(
                step,
                format!("signal {} is not finite at sample {t}", i + 1),
            ));
        }
    }
    if n == 0 {
        return Err(Error::signal(step, "the records are empty"));
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folded_and_fft_transforms_match_the_direct_sum() {
        let x: Vec<f64> = (0..1000)
            .map(|t| ((t * 7919) % 113) as f64 - 56.0)
            .collect();
        // The sum over the first `len` samples at k / n cycles per sample.
        let sum = |k: usize, n: usize, len: usize| -> Complex<f64> {
            x.iter()
                .take(len)
                .enumerate()
                .map(|(t, v)| Complex::from_polar(*v, -TAU * (k * t) as f64 / n as f64))
                .sum()
        };
        let bins = [1, 5, 64, 128];
        for (k, z) in bins.iter().zip(folded_dft(&x, 256, &bins)) {
            assert!((z - sum(*k, 256, x.len())).norm() < 1e-9 * (1.0 + z.norm()));
        }
        // Bluestein (1000, 997 prime), radix 2 (1024, and 1 and 2), against the direct sum,
        // relative to the round-off's scale sum |x|.
        let scale: f64 = x.iter().map(|v| v.abs()).sum();
        for n in [1000, 997, 1024] {
            let dft = PeriodDft::new(n);
            let bins: Vec<usize> = (0..n).step_by(37).collect();
            let worst = bins
                .iter()
                .zip(dft.at(&x, &bins))
                .map(|(k, z)| (z - sum(*k, n, n)).norm() / scale)
                .fold(0.0, f64::max);
            // Measured: 1.0e-14 (1000), 9.3e-15 (997), 7.7e-15 (1024).
            assert!(worst < 1e-13, "{n}: {worst}");
        }
        assert_eq!(PeriodDft::new(1).full(&[3.0]), [Complex::new(3.0, 0.0)]);
        let two = PeriodDft::new(2).full(&[3.0, 1.0]);
        assert_eq!(two, [Complex::new(4.0, 0.0), Complex::new(2.0, 0.0)]);
        assert!(PeriodDft::new(3).full(&[1.0, 1.0, 1.0])[1].norm() < 1e-15);
        assert_eq!(
            period_mean(&[1.0, 2.0, 3.0, 5.0, 6.0, 7.0], 0, 3, 2),
            [3.0, 4.0, 5.0]
        );
        assert!(check_records("t", 0.01, &[&[1.0], &[1.0, 2.0]]).is_err());
        assert!(check_records("t", 0.0, &[&[1.0]]).is_err());
        assert!(check_records("t", 0.01, &[&[f64::NAN]]).is_err());
        assert_eq!(check_records("t", 0.01, &[&[1.0, 2.0]]).unwrap(), 2);
    }
}
