//! Estimation/validation splits of a dataset: a model is fitted on one part and judged on
//! data it has not seen (MATLAB `z(1:500)` / `z(501:end)`).

use std::ops::Range;

use super::{Dataset, Series};
use crate::error::{Error, Result};

const STEP: &str = "split";

/// The two parts of a split and where they came from in the original record. Each part keeps
/// the channels, roles, units and sample time; its time restarts at 0 (sample `k` of a part is
/// sample `range.start + k` of the original). Names get `_est` / `_val` suffixes.
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    /// The first part, for estimation (`<name>_est`).
    pub estimation: Dataset,
    /// The second part, for validation (`<name>_val`).
    pub validation: Dataset,
    /// Samples of the original record in the estimation part.
    pub estimation_range: Range<usize>,
    /// Samples of the original record in the validation part.
    pub validation_range: Range<usize>,
}

fn check_lengths(ds: &Dataset) -> Result<usize> {
    let n = ds.len();
    if let Some(s) = ds.series.iter().find(|s| s.values.len() != n) {
        return Err(Error::signal(
            STEP,
            format!(
                "dataset `{}`: series `{}` has {} samples, the first has {n}; all series must have equal length",
                ds.name,
                s.channel.name,
                s.values.len()
            ),
        ));
    }
    if n == 0 {
        return Err(Error::signal(
            STEP,
            format!("dataset `{}` has no samples to split", ds.name),
        ));
    }
    Ok(n)
}

fn part(ds: &Dataset, range: &Range<usize>, suffix: &str) -> Dataset {
    Dataset {
        name: format!("{}_{suffix}", ds.name),
        sample_time_secs: ds.sample_time_secs,
        series: ds
            .series
            .iter()
            .map(|s| Series {
                channel: s.channel.clone(),
                role: s.role,
                values: s.values[range.clone()].to_vec(),
            })
            .collect(),
    }
}

/// First `round(fraction n)` samples for estimation, the rest for validation; `fraction` in
/// (0, 1) and both parts non-empty.
pub fn split_fraction(ds: &Dataset, estimation_fraction: f64) -> Result<Split> {
    let n = check_lengths(ds)?;
    if !(estimation_fraction.is_finite() && estimation_fraction > 0.0 && estimation_fraction < 1.0)
    {
        return Err(Error::signal(
            STEP,
            format!("estimation fraction {estimation_fraction} must lie strictly between 0 and 1 (e.g. 0.7)"),
        ));
    }
    let cut = (estimation_fraction * n as f64).round() as usize;
    if cut == 0 || cut >= n {
        return Err(Error::signal(
            STEP,
            format!(
                "a fraction of {estimation_fraction} of {n} samples leaves one part empty; use a longer record or a fraction nearer 0.5"
            ),
        ));
    }
    split_ranges(ds, 0..cut, cut..n)
}

/// Split by half-open, 0-based sample ranges. Both must be non-empty, inside the record and
/// disjoint; gaps and either order are allowed.
pub fn split_ranges(
    ds: &Dataset,
    estimation: Range<usize>,
    validation: Range<usize>,
) -> Result<Split> {
    let n = check_lengths(ds)?;
    for (what, r) in [("estimation", &estimation), ("validation", &validation)] {
        if r.start >= r.end {
            return Err(Error::signal(
                STEP,
                format!(
                    "{what} range {}..{} is empty; give start < end (half-open, 0-based)",
                    r.start, r.end
                ),
            ));
        }
        if r.end > n {
            return Err(Error::signal(
                STEP,
                format!(
                    "{what} range {}..{} ends past the {n} samples of dataset `{}`; the end may be at most {n}",
                    r.start, r.end, ds.name
                ),
            ));
        }
    }
    if estimation.start < validation.end && validation.start < estimation.end {
        return Err(Error::signal(
            STEP,
            format!(
                "estimation range {}..{} and validation range {}..{} overlap; validation data must not be used for estimation",
                estimation.start, estimation.end, validation.start, validation.end
            ),
        ));
    }
    Ok(Split {
        estimation: part(ds, &estimation, "est"),
        validation: part(ds, &validation, "val"),
        estimation_range: estimation,
        validation_range: validation,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::{Channel, Unit};
    use crate::data::Role;

    fn ds(n: usize) -> Dataset {
        Dataset {
            name: "run".into(),
            sample_time_secs: 0.04,
            series: vec![
                Series {
                    channel: Channel::new("u", Unit::V),
                    role: Role::Input,
                    values: (0..n).map(|k| k as f64).collect(),
                },
                Series {
                    channel: Channel::new("q", Unit::Rad),
                    role: Role::Output,
                    values: (0..n).map(|k| -(k as f64)).collect(),
                },
            ],
        }
    }

    #[test]
    fn split_fraction_lengths_and_contents() {
        let s = split_fraction(&ds(10), 0.7).unwrap();
        assert_eq!((s.estimation.len(), s.validation.len()), (7, 3));
        assert_eq!(
            s.estimation.series[0].values,
            vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
        );
        assert_eq!(s.validation.series[1].values, vec![-7.0, -8.0, -9.0]);
        assert_eq!(s.validation.series[1].channel, Channel::new("q", Unit::Rad));
        assert_eq!(s.validation.series[1].role, Role::Output);
        assert_eq!(s.estimation.sample_time_secs, 0.04);
        assert_eq!(
            (s.estimation.name.as_str(), s.validation.name.as_str()),
            ("run_est", "run_val")
        );
        assert_eq!((s.estimation_range, s.validation_range), (0..7, 7..10));
    }

    #[test]
    fn split_ranges_with_gap_and_reversed_order() {
        let s = split_ranges(&ds(20), 12..20, 2..5).unwrap();
        assert_eq!(
            s.estimation.series[0].values,
            (12..20).map(|k| k as f64).collect::<Vec<_>>()
        );
        assert_eq!(s.validation.series[0].values, vec![2.0, 3.0, 4.0]);
        // Touching half-open ranges do not overlap.
        assert!(split_ranges(&ds(20), 0..10, 10..20).is_ok());
    }

    #[test]
    fn split_rejects_bad_ranges_and_fractions() {
        let d = ds(20);
        let e = split_ranges(&d, 0..10, 9..20).unwrap_err().to_string();
        assert!(e.contains("overlap"), "{e}");
        assert!(split_ranges(&d, 3..15, 5..8).is_err()); // contained
        let e = split_ranges(&d, 0..10, 10..21).unwrap_err().to_string();
        assert!(e.contains("past the 20 samples"), "{e}");
        assert!(split_ranges(&d, 5..5, 10..20).is_err());
        #[allow(clippy::reversed_empty_ranges)]
        let r = split_ranges(&d, 6..4, 10..20);
        assert!(r.is_err());
        for f in [0.0, 1.0, -0.5, 1.5, f64::NAN, 0.01, 0.99] {
            assert!(split_fraction(&d, f).is_err(), "{f}");
        }
        assert!(split_fraction(&ds(0), 0.5).is_err());
        let mut bad = ds(5);
        bad.series[1].values.pop();
        assert!(split_fraction(&bad, 0.5).is_err());
    }
}
