//! Multisines: periodic sums of cosines at chosen harmonics of a base period. Energy only at
//! known frequencies allows leakage-free FRF estimates over whole periods; Schroeder phases
//! keep the crest factor low so the actuator's range is used well.

use std::f64::consts::PI;

use crate::scenario::signal::multisine::{Multisine, Normalize};

impl Multisine {
    /// Schroeder phase of the k-th (0-based `i`) of `count` harmonics.
    pub fn schroeder_phase(i: usize, count: usize) -> f64 {
        let k = (i + 1) as f64;
        -PI * k * (k - 1.0) / count as f64
    }

    /// Unscaled sum at sample `j` (phase kept exact over periods with `period_samples`).
    fn raw(&self, h: &[u32], a: &[f64], j: usize, ts_secs: f64) -> f64 {
        let count = h.len();
        h.iter()
            .zip(a)
            .enumerate()
            .map(|(i, (&hk, &ak))| {
                let cycles = match self.period_samples {
                    Some(p) => ((hk as usize * j) % p.max(1)) as f64 / p.max(1) as f64,
                    None => {
                        (hk as f64 * self.base_frequency_hz.unwrap_or(0.0) * j as f64 * ts_secs)
                            .fract()
                    }
                };
                ak * (2.0 * PI * cycles + Self::schroeder_phase(i, count)).cos()
            })
            .sum()
    }

    pub(super) fn generate(&self, n: usize, ts_secs: f64) -> Vec<f64> {
        let h = self.harmonic_list();
        let a = self
            .amplitudes
            .clone()
            .unwrap_or_else(|| vec![1.0; h.len()]);
        let x: Vec<f64> = (0..n).map(|j| self.raw(&h, &a, j, ts_secs)).collect();
        let c = match self.normalize {
            Normalize::Rms => {
                let rms = (a.iter().map(|v| v * v).sum::<f64>() / 2.0).sqrt();
                if rms > 0.0 {
                    self.amplitude / rms
                } else {
                    0.0
                }
            }
            Normalize::Peak => {
                let peak = match self.period_samples {
                    Some(p) if p <= n => peak(&x[..p]),
                    Some(p) => peak(
                        &(0..p)
                            .map(|j| self.raw(&h, &a, j, ts_secs))
                            .collect::<Vec<_>>(),
                    ),
                    None => peak(&x),
                };
                if peak > 0.0 {
                    self.amplitude / peak
                } else {
                    0.0
                }
            }
        };
        x.into_iter().map(|v| self.offset + c * v).collect()
    }
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Crest factor: peak `|x|` over RMS of `x` (NaN for an empty or all-zero signal). A single
/// sine has sqrt(2); white Gaussian noise about 3 to 4.
pub fn crest_factor(x: &[f64]) -> f64 {
    let rms = crate::linsys::mean_square(x).sqrt();
    peak(x) / rms
}

#[cfg(test)]
mod tests {
    use super::*;

    fn odd(up_to: u32, period: usize, normalize: Normalize) -> Multisine {
        Multisine {
            amplitude: 2.0,
            offset: 0.0,
            normalize,
            period_samples: Some(period),
            base_frequency_hz: None,
            harmonics: None,
            odd_up_to: Some(up_to),
            up_to: None,
            amplitudes: None,
        }
    }

    /// Magnitude of DFT bin `m` of `x` (direct sum).
    fn dft_mag(x: &[f64], m: usize) -> f64 {
        let n = x.len() as f64;
        let (re, im) = x.iter().enumerate().fold((0.0, 0.0), |(re, im), (j, v)| {
            let w = 2.0 * PI * (m * j % x.len()) as f64 / n;
            (re + v * w.cos(), im - v * w.sin())
        });
        re.hypot(im)
    }

    #[test]
    fn multisine_energy_only_at_chosen_harmonics() {
        let mut s = odd(1, 256, Normalize::Peak);
        s.odd_up_to = None;
        s.harmonics = Some(vec![1, 2, 5, 11, 12, 40, 90]);
        s.offset = 0.5;
        let x = s.generate(256 * 2, 0.01);
        assert_eq!(x[..256], x[256..], "periodic");
        let p: Vec<f64> = x[..256].iter().map(|v| v - 0.5).collect();
        let mags: Vec<f64> = (0..=128).map(|m| dft_mag(&p, m)).collect();
        let top = mags.iter().cloned().fold(0.0, f64::max);
        let set = s.harmonic_list();
        for (m, &mag) in mags.iter().enumerate() {
            if set.contains(&(m as u32)) {
                assert!(mag > 0.5 * top, "bin {m} carries a harmonic: {mag}");
            } else {
                assert!(mag < 1e-9 * top, "bin {m} should be empty: {mag} vs {top}");
            }
        }
    }

    #[test]
    fn schroeder_multisine_has_low_crest_factor() {
        for up_to in [61u32, 63, 99] {
            let x = odd(up_to, 1024, Normalize::Peak).generate(1024, 0.001);
            let cf = crest_factor(&x);
            assert!(
                cf < 1.8,
                "{} odd harmonics: crest factor {cf}",
                up_to.div_ceil(2)
            );
        }
        // Zero phases would give sqrt(2 K): far above.
        let sine = odd(1, 64, Normalize::Peak).generate(64, 0.001);
        assert!((crest_factor(&sine) - 2f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn multisine_peak_or_rms_equals_amplitude() {
        let x = odd(31, 512, Normalize::Peak).generate(512, 0.01);
        assert!((peak(&x) - 2.0).abs() < 1e-12);
        let y = odd(31, 512, Normalize::Rms).generate(512, 0.01);
        let rms = (y.iter().map(|v| v * v).sum::<f64>() / 512.0).sqrt();
        assert!((rms - 2.0).abs() < 1e-9, "{rms}");
        // A short record still uses the full period's peak.
        let z = odd(31, 512, Normalize::Peak).generate(100, 0.01);
        assert_eq!(z[..], x[..100]);
    }
}
