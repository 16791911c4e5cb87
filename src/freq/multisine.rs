//! Excitation for frequency-response measurements: the DFT bins of a band, random-phase
//! multisines on them (independent phases per realisation make the best linear approximation
//! separable from noise and nonlinear distortion), and the band a measured signal excites.

use std::f64::consts::TAU;

use super::dft::{check_records, PeriodDft};
use crate::error::{Error, Result};

/// DFT bins `k` (`1 <= k < P/2`) whose frequency `k / (P Ts)` lies in `band_hz` (inclusive, to
/// within 1e-9 of a bin's spacing so that a band edge on a bin keeps it). Empty for a
/// non-positive or non-finite sample time.
pub fn multisine_bins(period_samples: usize, ts_secs: f64, band_hz: (f64, f64)) -> Vec<usize> {
    if !(ts_secs.is_finite() && ts_secs > 0.0) || period_samples == 0 {
        return Vec::new();
    }
    let df = 1.0 / (period_samples as f64 * ts_secs);
    let tol = 1e-9 * df;
    (1..period_samples.div_ceil(2))
        .filter(|&k| {
            let f = k as f64 * df;
            f >= band_hz.0 - tol && f <= band_hz.1 + tol
        })
        .collect()
}

/// One period of a random-phase multisine: equal amplitude at `bins`, phases uniform in
/// `[0, 2 pi)` drawn from `rng` (one per bin, in order), scaled so that its RMS about the
/// offset equals `rms`, plus `offset`. Bins outside `1 <= k < P/2` are ignored; with none
/// left (or `rms` zero) the period is the constant `offset`.
pub fn random_phase_multisine(
    period_samples: usize,
    bins: &[usize],
    rms: f64,
    offset: f64,
    rng: &mut impl rand::Rng,
) -> Vec<f64> {
    let p = period_samples;
    // cos and sin of 2 pi m / P by integer index: the period repeats exactly.
    let table: Vec<(f64, f64)> = (0..p)
        .map(|m| (TAU * m as f64 / p as f64).sin_cos())
        .map(|(s, c)| (c, s))
        .collect();
    let mut x = vec![0.0; p];
    for &k in bins.iter().filter(|&&k| k >= 1 && 2 * k < p) {
        let (s, c) = (rng.random::<f64>() * TAU).sin_cos();
        // cos(2 pi k t / P + phi) = cos phi cos(.) - sin phi sin(.).
        for (t, v) in x.iter_mut().enumerate() {
            let (ct, st) = table[k * t % p];
            *v += c * ct - s * st;
        }
    }
    let mean = x.iter().sum::<f64>() / p.max(1) as f64;
    let actual = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / p.max(1) as f64).sqrt();
    let scale = if actual > 0.0 { rms / actual } else { 0.0 };
    x.iter().map(|v| (v - mean) * scale + offset).collect()
}

/// The band of a signal's excitation: `(lowest, highest)` frequency [Hz] holding the central
/// part of its AC power. `lowest = 1/(N Ts)`, the record's resolution; `highest` is the lowest
/// periodogram frequency `k/(N Ts)` at or below which `fraction` of the AC power (mean
/// removed; bins `1..=N/2`, each positive frequency with its negative twin) lies.
pub fn excitation_band(u: &[f64], ts_secs: f64, fraction: f64) -> Result<(f64, f64)> {
    let n = check_records("excitation band", ts_secs, &[u])?;
    if fraction.is_nan() || fraction <= 0.0 || fraction > 1.0 {
        return Err(Error::signal(
            "excitation band",
            format!("power fraction {fraction} is not in (0, 1]"),
        ));
    }
    let mean = u.iter().sum::<f64>() / n as f64;
    let centred: Vec<f64> = u.iter().map(|v| v - mean).collect();
    let spectrum = PeriodDft::new(n).full(&centred);
    // One-sided power: bins below N/2 stand for their negative twins too.
    let power: Vec<f64> = (1..=n / 2)
        .map(|k| {
            let twin = if 2 * k == n { 1.0 } else { 2.0 };
            twin * spectrum[k].norm_sqr()
        })
        .collect();
    let total: f64 = power.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return Err(Error::signal(
            "excitation band",
            format!("the signal ({n} samples) has no AC power: it is constant or too short"),
        ));
    }
    let mut cumulative = 0.0;
    let k = power
        .iter()
        .position(|p| {
            cumulative += p;
            cumulative >= fraction * total * (1.0 - 1e-12)
        })
        .map_or(power.len(), |i| i + 1);
    let df = 1.0 / (n as f64 * ts_secs);
    Ok((df, k as f64 * df))
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::linsys::BfFilter;

    #[test]
    fn bins_of_a_band_are_inclusive_and_below_nyquist() {
        // P Ts = 10 s: bins every 0.1 Hz, Nyquist 50 Hz at k = 500 (excluded).
        assert_eq!(multisine_bins(1000, 0.01, (1.0, 1.3)), [10, 11, 12, 13]);
        assert_eq!(multisine_bins(1000, 0.01, (49.9, 60.0)), [499]);
        assert_eq!(multisine_bins(1001, 0.01, (0.0, 1e9)).len(), 500);
        assert!(multisine_bins(1000, 0.0, (1.0, 2.0)).is_empty());
    }

    #[test]
    fn a_random_phase_multisine_has_its_rms_and_energy_only_at_its_bins() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let bins = multisine_bins(512, 0.01, (2.0, 30.0));
        let x = random_phase_multisine(512, &bins, 0.3, 1.5, &mut rng);
        let mean = x.iter().sum::<f64>() / 512.0;
        let rms = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 512.0).sqrt();
        // Measured: |mean - 1.5| 8.9e-16, |rms - 0.3| 5.6e-17.
        assert!((mean - 1.5).abs() < 1e-14 && (rms - 0.3).abs() < 1e-15);
        let spectrum = PeriodDft::new(512).full(&x);
        let line = spectrum[bins[0]].norm();
        for (k, z) in spectrum.iter().enumerate().take(256).skip(1) {
            if bins.contains(&k) {
                // Equal amplitudes, to round-off (measured 5.3e-15 relative).
                assert!((z.norm() - line).abs() < 5e-14 * line, "bin {k}");
            } else {
                // No energy elsewhere (measured 1.3e-15 of a line).
                assert!(z.norm() < 1e-14 * line, "bin {k}: {}", z.norm());
            }
        }
        // A different draw gives different phases, the same RMS.
        let y = random_phase_multisine(512, &bins, 0.3, 1.5, &mut rng);
        assert!(x.iter().zip(&y).any(|(a, b)| (a - b).abs() > 1e-3));
        assert_eq!(
            random_phase_multisine(8, &[0, 4, 9], 1.0, 2.0, &mut rng),
            [2.0; 8]
        );
    }

    #[test]
    fn the_band_of_a_low_passed_signal_is_where_its_power_ends() {
        // White noise through four poles at 0.9: |H|^2 falls fast above ~0.017 cycles/sample.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise: Vec<f64> = (0..20000).map(|_| rng.random::<f64>() - 0.5).collect();
        let f = crate::linsys::poly::mul(
            &crate::linsys::poly::mul(&[1.0, -0.9], &[1.0, -0.9]),
            &crate::linsys::poly::mul(&[1.0, -0.9], &[1.0, -0.9]),
        );
        let x: Vec<f64> = BfFilter::filter(&[1.0], &f, &noise)
            .iter()
            .map(|v| v + 4.0)
            .collect();
        let (lo, hi) = excitation_band(&x, 0.01, 0.95).unwrap();
        assert!((lo - 1.0 / 200.0).abs() < 1e-12);
        // The 95 % point of |H|^2 itself, by quadrature over (0, 50] Hz.
        let h2 = |f: f64| {
            let w = TAU * f * 0.01;
            let d = 1.0 - 2.0 * 0.9 * w.cos() + 0.81;
            1.0 / (d * d * d * d)
        };
        let grid: Vec<f64> = (1..=50000).map(|i| i as f64 * 0.001).collect();
        let total: f64 = grid.iter().map(|f| h2(*f)).sum();
        let mut acc = 0.0;
        let truth = grid
            .iter()
            .find(|f| {
                acc += h2(**f);
                acc >= 0.95 * total
            })
            .copied()
            .unwrap();
        // Measured: truth 1.501 Hz, estimate 1.49 Hz (0.7 % low).
        assert!((hi / truth - 1.0).abs() < 0.07, "{hi} vs {truth}");
        assert!(excitation_band(&[2.0; 100], 0.01, 0.95).is_err());
        assert!(excitation_band(&x, 0.01, 1.5).is_err());
    }
}
