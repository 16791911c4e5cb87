//! Trend removal before identification, like MATLAB `detrend(x, 0)` (mean) and
//! `detrend(x, 1)` (least-squares line). Linear models describe deviations from an operating
//! point, so offsets and drifts must go; the removed trend is returned so an identified model
//! can be mapped back to absolute signals.

use super::check_signal;
use crate::error::{Error, Result};
use crate::scenario::preprocess::TrendKind;

/// A removed trend `offset + slope_per_sample * k` at sample index `k` (0-based). For
/// [`TrendKind::Mean`] the slope is 0 and the offset is the mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trend {
    /// Value of the trend at sample 0, in the channel's unit.
    pub offset: f64,
    /// Change of the trend per sample, in the channel's unit.
    pub slope_per_sample: f64,
}

impl Trend {
    /// The trend at sample `k`.
    pub fn at(&self, k: usize) -> f64 {
        self.offset + self.slope_per_sample * k as f64
    }

    /// The slope in signal units per second.
    pub fn slope_per_sec(&self, sample_time_secs: f64) -> f64 {
        self.slope_per_sample / sample_time_secs
    }

    /// Add the trend back to a detrended (or model-simulated) signal starting at sample 0.
    pub fn restore(&self, detrended: &[f64]) -> Vec<f64> {
        detrended
            .iter()
            .enumerate()
            .map(|(k, v)| v + self.at(k))
            .collect()
    }
}

/// Remove the mean or the least-squares line from `x`; returns the residual and the trend.
/// The line is fitted against the index centred at `(n - 1) / 2`, which decouples offset and
/// slope and keeps the sums well conditioned for long records.
pub fn detrend(x: &[f64], kind: TrendKind) -> Result<(Vec<f64>, Trend)> {
    const STEP: &str = "detrend";
    check_signal(STEP, "x", x)?;
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let trend = match kind {
        TrendKind::Mean => Trend {
            offset: mean,
            slope_per_sample: 0.0,
        },
        TrendKind::Linear => {
            if x.len() < 2 {
                return Err(Error::signal(
                    STEP,
                    "a line needs at least 2 samples, got 1; use `mean` detrending or a longer record",
                ));
            }
            let mid = (n - 1.0) / 2.0;
            let (sxy, sxx) = x.iter().enumerate().fold((0.0, 0.0), |(sxy, sxx), (k, v)| {
                let t = k as f64 - mid;
                (sxy + t * (v - mean), sxx + t * t)
            });
            let slope = sxy / sxx;
            Trend {
                offset: mean - slope * mid,
                slope_per_sample: slope,
            }
        }
    };
    let residual = x.iter().enumerate().map(|(k, v)| v - trend.at(k)).collect();
    Ok((residual, trend))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detrend_linear_removes_an_exact_line() {
        let x: Vec<f64> = (0..1000).map(|k| 3.5 - 0.0125 * k as f64).collect();
        let (r, t) = detrend(&x, TrendKind::Linear).unwrap();
        assert!(
            r.iter().all(|v| v.abs() < 1e-12),
            "max residual {}",
            r.iter().fold(0.0f64, |m, v| m.max(v.abs()))
        );
        assert!(
            (t.offset - 3.5).abs() < 1e-12 && (t.slope_per_sample + 0.0125).abs() < 1e-15,
            "{t:?}"
        );
        assert!((t.slope_per_sec(0.04) + 0.3125).abs() < 1e-12);
    }

    #[test]
    fn detrend_linear_keeps_the_deviation_and_restores() {
        let x: Vec<f64> = (0..501)
            .map(|k| 1.0 + 0.01 * k as f64 + (0.3 * k as f64).sin())
            .collect();
        let (r, t) = detrend(&x, TrendKind::Linear).unwrap();
        // The residual is orthogonal to the constant and to the index.
        let s0: f64 = r.iter().sum();
        let s1: f64 = r.iter().enumerate().map(|(k, v)| k as f64 * v).sum();
        assert!(s0.abs() < 1e-9 && s1.abs() < 1e-6, "{s0} {s1}");
        let back = t.restore(&r);
        assert!(back.iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-12));
    }

    #[test]
    fn detrend_mean_leaves_zero_mean() {
        let x: Vec<f64> = (0..777)
            .map(|k| 42.0 + (0.05 * k as f64).cos() + 1e-3 * k as f64)
            .collect();
        let (r, t) = detrend(&x, TrendKind::Mean).unwrap();
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        assert!(mean.abs() < 1e-12, "{mean}");
        assert_eq!(t.slope_per_sample, 0.0);
        assert!((t.offset - x.iter().sum::<f64>() / 777.0).abs() < 1e-12);
    }

    #[test]
    fn detrend_rejects_empty_nan_and_a_single_sample_line() {
        assert!(detrend(&[], TrendKind::Mean).is_err());
        let e = detrend(&[1.0, f64::NAN], TrendKind::Mean)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sample 1"), "{e}");
        assert!(detrend(&[1.0], TrendKind::Linear).is_err());
        assert!(detrend(&[1.0], TrendKind::Mean).is_ok());
    }
}
