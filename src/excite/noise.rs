//! Band-limited Gaussian noise: white noise through a linear-phase low-pass FIR, so the
//! excitation stays inside the band the model should cover and spares the actuator.

use std::f64::consts::PI;

use rand::Rng;
use rand_distr::StandardNormal;

use crate::scenario::signal::noise::FilteredNoise;

impl FilteredNoise {
    /// Filter coefficients for sample time `ts_secs`.
    pub fn coefficients(&self, ts_secs: f64) -> Vec<f64> {
        let m = self.taps.max(1);
        let fc = (self.cutoff_hz * ts_secs).clamp(0.0, 0.5);
        let mid = (m - 1) as f64 / 2.0;
        let h: Vec<f64> = (0..m)
            .map(|j| {
                let x = j as f64 - mid;
                let sinc = if x == 0.0 {
                    2.0 * fc
                } else {
                    (2.0 * PI * fc * x).sin() / (PI * x)
                };
                let a = if m > 1 {
                    2.0 * PI * j as f64 / (m - 1) as f64
                } else {
                    0.0
                };
                sinc * (0.42 - 0.5 * a.cos() + 0.08 * (2.0 * a).cos())
            })
            .collect();
        let dc: f64 = h.iter().sum();
        if dc.abs() > 0.0 {
            h.iter().map(|v| v / dc).collect()
        } else {
            h
        }
    }

    /// Output standard deviation the filter predicts.
    pub fn output_std(&self, ts_secs: f64) -> f64 {
        self.std
            * self
                .coefficients(ts_secs)
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
    }

    pub(super) fn generate(&self, n: usize, ts_secs: f64, rng: &mut impl Rng) -> Vec<f64> {
        let h = self.coefficients(ts_secs);
        let m = h.len();
        let w: Vec<f64> = (0..n + m - 1)
            .map(|_| self.std * rng.sample::<f64, _>(StandardNormal))
            .collect();
        // Output k uses w[k + m - 1 - j] for j = 0..m: the newest white sample first.
        (0..n)
            .map(|k| {
                self.offset
                    + h.iter()
                        .enumerate()
                        .map(|(j, hj)| hj * w[k + m - 1 - j])
                        .sum::<f64>()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn spec() -> FilteredNoise {
        FilteredNoise {
            std: 2.0,
            cutoff_hz: 5.0,
            taps: 101,
            offset: 0.0,
        }
    }

    #[test]
    fn filtered_noise_variance_matches_the_filter() {
        let ts = 0.01;
        let x = spec().generate(400_000, ts, &mut ChaCha8Rng::seed_from_u64(4));
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
        let want = spec().output_std(ts).powi(2);
        assert!(
            (var / want - 1.0).abs() < 0.03,
            "variance {var}, predicted {want}"
        );
        // Somewhat below the ideal low-pass value 2 fc / fs of the white variance: the
        // transition band passes less than a brick wall.
        let ratio = want / (4.0 * 2.0 * 5.0 * ts);
        assert!((0.85..1.0).contains(&ratio), "{ratio}");
    }

    #[test]
    fn filtered_noise_spectrum_is_attenuated_above_cutoff() {
        let ts = 0.01; // fs = 100 Hz, cut-off 5 Hz
        let seg = 1024;
        let x = spec().generate(seg * 64, ts, &mut ChaCha8Rng::seed_from_u64(5));
        let hann: Vec<f64> = (0..seg)
            .map(|j| 0.5 - 0.5 * (2.0 * PI * j as f64 / seg as f64).cos())
            .collect();
        let mut psd = vec![0.0; seg / 2 + 1];
        for s in x.chunks_exact(seg) {
            for (m, p) in psd.iter_mut().enumerate() {
                let (re, im) =
                    s.iter()
                        .zip(&hann)
                        .enumerate()
                        .fold((0.0, 0.0), |(re, im), (j, (v, w))| {
                            let a = 2.0 * PI * (m * j % seg) as f64 / seg as f64;
                            (re + v * w * a.cos(), im - v * w * a.sin())
                        });
                *p += re * re + im * im;
            }
        }
        let bin_hz = 1.0 / (seg as f64 * ts);
        let band = |lo: f64, hi: f64| {
            let b: Vec<f64> = psd
                .iter()
                .enumerate()
                .filter(|(m, _)| (lo..hi).contains(&(*m as f64 * bin_hz)))
                .map(|(_, p)| *p)
                .collect();
            b.iter().sum::<f64>() / b.len() as f64
        };
        let pass = band(0.5, 4.0);
        let stop = band(10.0, 50.0);
        assert!(
            stop < 1e-5 * pass,
            "stop-band / pass-band power {}",
            stop / pass
        );
    }

    #[test]
    fn filtered_noise_same_seed_same_samples_other_seed_differs() {
        let a = spec().generate(500, 0.01, &mut ChaCha8Rng::seed_from_u64(1));
        let b = spec().generate(500, 0.01, &mut ChaCha8Rng::seed_from_u64(1));
        let c = spec().generate(500, 0.01, &mut ChaCha8Rng::seed_from_u64(2));
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_ne!(a, c);
    }
}
