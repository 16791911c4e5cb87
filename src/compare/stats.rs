//! Statistics over cases: mean, Student-t 95 % interval of the mean, and paired
//! differences (two methods that saw the same records, matched by case).

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Coverage of every interval reported.
pub const CONFIDENCE: f64 = 0.95;

/// Mean and 95 % interval of `n` values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Number of values.
    pub n: usize,
    /// Sample mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1 in the denominator); 0 for one value.
    pub std: f64,
    /// `t_{0.975, n-1} std / sqrt(n)`; `None` for a single value (no interval).
    pub half_width: Option<f64>,
}

impl Stats {
    /// Statistics of `values` (at least one, all finite), or `None`.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        if n == 1 {
            return Some(Self {
                n,
                mean,
                std: 0.0,
                half_width: None,
            });
        }
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let std = var.sqrt();
        let half_width = t_quantile(n - 1).map(|t| t * std / (n as f64).sqrt());
        Some(Self {
            n,
            mean,
            std,
            half_width,
        })
    }

    /// Lower end of the interval (the mean when there is none).
    pub fn low(&self) -> f64 {
        self.mean - self.half_width.unwrap_or(0.0)
    }

    /// Upper end of the interval (the mean when there is none).
    pub fn high(&self) -> f64 {
        self.mean + self.half_width.unwrap_or(0.0)
    }

    /// Where the interval lies against 0: what a paired difference says.
    pub fn verdict(&self) -> Verdict {
        match self.half_width {
            None => Verdict::OneCase,
            Some(_) if self.low() > 0.0 => Verdict::AboveZero,
            Some(_) if self.high() < 0.0 => Verdict::BelowZero,
            Some(_) => Verdict::ContainsZero,
        }
    }
}

/// Where a 95 % interval lies against 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The whole interval lies above 0: the difference is positive at 95 %.
    AboveZero,
    /// The whole interval lies below 0: the difference is negative at 95 %.
    BelowZero,
    /// The interval contains 0: no difference shown.
    ContainsZero,
    /// One case: no interval.
    OneCase,
}

impl Verdict {
    /// As the reports write it.
    pub fn text(self) -> &'static str {
        match self {
            Self::AboveZero => "interval above 0",
            Self::BelowZero => "interval below 0",
            Self::ContainsZero => "interval contains 0",
            Self::OneCase => "one case, no interval",
        }
    }
}

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom.
pub fn t_quantile(dof: usize) -> Option<f64> {
    let t = StudentsT::new(0.0, 1.0, dof as f64).ok()?;
    Some(t.inverse_cdf(0.5 + CONFIDENCE / 2.0))
}

/// Statistics of `b - a` over the keys both have (e.g. case folders), in `a`'s order.
pub fn paired<K: PartialEq>(a: &[(K, f64)], b: &[(K, f64)]) -> Option<Stats> {
    let d: Vec<f64> = a
        .iter()
        .filter_map(|(k, x)| b.iter().find(|(kb, _)| kb == k).map(|(_, y)| y - x))
        .collect();
    Stats::of(&d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_printed_tables() {
        // Student t, two-sided 95 %, from standard tables.
        for (dof, t) in [
            (1, 12.706_204_736),
            (4, 2.776_445_105),
            (9, 2.262_157_163),
            (29, 2.045_229_642),
        ] {
            let got = t_quantile(dof).unwrap();
            assert!((got - t).abs() < 1e-8, "dof {dof}: {got} vs {t}");
        }
    }

    #[test]
    fn intervals_and_paired_differences() {
        let s = Stats::of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(s.mean, 2.5);
        let sd = (5.0f64 / 3.0).sqrt();
        assert!((s.std - sd).abs() < 1e-15);
        let hw = 3.182_446_305 * sd / 2.0;
        assert!((s.half_width.unwrap() - hw).abs() < 1e-8);
        assert_eq!(Stats::of(&[5.0]).unwrap().verdict(), Verdict::OneCase);
        assert!(Stats::of(&[]).is_none());
        assert!(Stats::of(&[1.0, f64::NAN]).is_none());
        // Pairing removes the between-case spread that an unpaired interval keeps.
        let a = [("s1", 50.0), ("s2", 60.0), ("s3", 70.0)];
        let b = [("s3", 71.0), ("s1", 51.2), ("s2", 60.9)];
        let d = paired(&a, &b).unwrap();
        assert!((d.mean - 1.033_333_333_333).abs() < 1e-9);
        assert_eq!(d.verdict(), Verdict::AboveZero);
    }
}
