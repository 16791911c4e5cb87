//! Pearson cross-correlation over a lag window and input-to-output delay estimates, as the
//! tendon study uses to find the dead time between actuator and measured output.
//!
//! `r(k) = corr(x(t), y(t + k))` for `k = -L..=L`, each over the overlapping samples only
//! (`t` in `max(0, -k)..min(n, n - k)`) with that segment's own means and standard deviations,
//! so every `r(k)` is a true correlation coefficient in [-1, 1] (unlike MATLAB `xcorr`'s
//! `'coeff'` scaling, which divides by the whole-record energy). A positive lag means `y`
//! follows `x`.

use super::{check_sample_time, check_signal, Dataset, Role};
use crate::error::{Error, Result};

const STEP: &str = "cross-correlation";

/// Fewest overlapping samples a lag may leave (two points always correlate perfectly).
pub const MIN_OVERLAP: usize = 3;

/// Lags `-L..=L` in samples and the coefficient at each.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossCorrelation {
    /// Lags in samples, `-L..=L`; positive lags mean the output follows the input.
    pub lags: Vec<i64>,
    /// Normalised coefficient at each lag, in [-1, 1].
    pub coefficients: Vec<f64>,
}

/// The lag of largest `|r|` over `k >= 0` and its (signed) coefficient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delay {
    /// Lag in samples.
    pub lag_samples: usize,
    /// Signed coefficient at that lag.
    pub coefficient: f64,
}

/// A delay estimate from one input to one output of a dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelDelay {
    /// Input channel name.
    pub input: String,
    /// Output channel name.
    pub output: String,
    /// Estimated delay in samples.
    pub lag_samples: usize,
    /// The same delay [s].
    pub delay_secs: f64,
    /// Signed correlation coefficient at that lag.
    pub coefficient: f64,
}

/// Pearson coefficient of two equal-length segments, or an error naming the constant one.
fn pearson(a: &[f64], b: &[f64], names: (&str, &str), lag: i64) -> Result<f64> {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    for (name, seg, ss) in [(names.0, a, saa), (names.1, b, sbb)] {
        // Zero variance up to rounding: relative to the segment's magnitude.
        let scale = seg.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if ss.sqrt() <= 1e-12 * scale * n.sqrt() || ss == 0.0 {
            return Err(Error::signal(
                STEP,
                format!(
                    "signal `{name}` is constant over the {} samples compared at lag {lag}; a correlation needs variation \
                     (use an exciting input, or a shorter lag window if only the record's end is flat)",
                    a.len()
                ),
            ));
        }
    }
    Ok((sab / (saa.sqrt() * sbb.sqrt())).clamp(-1.0, 1.0))
}

fn correlate(
    x: &[f64],
    y: &[f64],
    max_lag: usize,
    names: (&str, &str),
    lags: impl Iterator<Item = i64>,
) -> Result<CrossCorrelation> {
    check_signal(STEP, names.0, x)?;
    check_signal(STEP, names.1, y)?;
    let n = x.len();
    if y.len() != n {
        return Err(Error::signal(
            STEP,
            format!(
                "`{}` has {n} samples and `{}` {}; pass equal-length records",
                names.0,
                names.1,
                y.len()
            ),
        ));
    }
    if n < MIN_OVERLAP || max_lag > n - MIN_OVERLAP {
        return Err(Error::signal(
            STEP,
            format!(
                "a lag window of +-{max_lag} samples leaves fewer than {MIN_OVERLAP} overlapping samples of the {n}; \
                 use a lag window of at most {} samples (well below the record length for reliable coefficients)",
                n.saturating_sub(MIN_OVERLAP)
            ),
        ));
    }
    let (mut out_lags, mut coefficients) = (Vec::new(), Vec::new());
    for k in lags {
        let (xs, ys) = if k >= 0 {
            let k = k as usize;
            (&x[..n - k], &y[k..])
        } else {
            let k = (-k) as usize;
            (&x[k..], &y[..n - k])
        };
        coefficients.push(pearson(xs, ys, names, k)?);
        out_lags.push(k);
    }
    Ok(CrossCorrelation {
        lags: out_lags,
        coefficients,
    })
}

/// `r(k) = corr(x(t), y(t + k))` for `k = -max_lag..=max_lag`. Errors: empty, non-finite or
/// unequal-length signals, a window leaving fewer than [`MIN_OVERLAP`] samples, a signal
/// constant over a compared segment.
pub fn cross_correlation(x: &[f64], y: &[f64], max_lag: usize) -> Result<CrossCorrelation> {
    let l = max_lag as i64;
    correlate(x, y, max_lag, ("x", "y"), -l..=l)
}

fn best(c: &CrossCorrelation) -> Delay {
    // The first maximum of |r| wins on ties, i.e. the shortest delay.
    let mut out: Option<Delay> = None;
    for (k, v) in c.lags.iter().zip(&c.coefficients) {
        if *k >= 0 && out.is_none_or(|d| v.abs() > d.coefficient.abs()) {
            out = Some(Delay {
                lag_samples: *k as usize,
                coefficient: *v,
            });
        }
    }
    // `correlate` always yields lag 0 for the delay search.
    out.unwrap_or(Delay {
        lag_samples: 0,
        coefficient: 0.0,
    })
}

/// The delay of `y` behind `x`: the lag `k` in `0..=max_lag` of largest `|r(k)|` (a negative
/// coefficient means an inverting path).
pub fn estimate_delay(x: &[f64], y: &[f64], max_lag: usize) -> Result<Delay> {
    let c = correlate(x, y, max_lag, ("x", "y"), 0..=max_lag as i64)?;
    Ok(best(&c))
}

/// `r(k) = corr(x(t), y(t + k))` for `k = 0..=max_lag`: the curve [`estimate_delay`] reads
/// the delay from.
pub fn causal_cross_correlation(x: &[f64], y: &[f64], max_lag: usize) -> Result<CrossCorrelation> {
    correlate(x, y, max_lag, ("x", "y"), 0..=max_lag as i64)
}

/// The delay from every input to every output of a dataset, inputs in the outer loop.
/// `max_lag_secs` is rounded down to whole samples.
pub fn dataset_delays(ds: &Dataset, max_lag_secs: f64) -> Result<Vec<ChannelDelay>> {
    check_sample_time(STEP, ds.sample_time_secs)?;
    if !(max_lag_secs.is_finite() && max_lag_secs >= 0.0) {
        return Err(Error::signal(
            STEP,
            format!("lag window {max_lag_secs} s must be a finite number >= 0"),
        ));
    }
    let max_lag = (max_lag_secs / ds.sample_time_secs + 1e-9).floor() as usize;
    let mut out = Vec::new();
    for u in ds.by_role(Role::Input) {
        for y in ds.by_role(Role::Output) {
            let c = correlate(
                &u.values,
                &y.values,
                max_lag,
                (&u.channel.name, &y.channel.name),
                0..=max_lag as i64,
            )
            .map_err(|e| Error::context(format!("{STEP}: dataset `{}`", ds.name), e))?;
            let d = best(&c);
            out.push(ChannelDelay {
                input: u.channel.name.clone(),
                output: y.channel.name.clone(),
                lag_samples: d.lag_samples,
                delay_secs: d.lag_samples as f64 * ds.sample_time_secs,
                coefficient: d.coefficient,
            });
        }
    }
    if out.is_empty() {
        return Err(Error::signal(
            STEP,
            format!(
                "dataset `{}` needs at least one input and one output series",
                ds.name
            ),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::{Channel, Unit};
    use crate::data::Series;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::StandardNormal;

    fn white(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| rng.sample::<f64, _>(StandardNormal))
            .collect()
    }

    /// y(t) = x(t - 7) + 0.05 noise.
    fn delayed(x: &[f64], d: usize) -> Vec<f64> {
        let e = white(x.len(), 99);
        (0..x.len())
            .map(|t| if t >= d { x[t - d] } else { 0.0 } + 0.05 * e[t])
            .collect()
    }

    #[test]
    fn correlation_finds_a_7_sample_delay() {
        let x = white(2000, 1);
        let y = delayed(&x, 7);
        let c = cross_correlation(&x, &y, 20).unwrap();
        assert_eq!(c.lags.len(), 41);
        assert_eq!((c.lags[0], c.lags[40]), (-20, 20));
        let (i, r) = c
            .coefficients
            .iter()
            .enumerate()
            .fold(
                (0, 0.0f64),
                |b, (i, v)| if v.abs() > b.1.abs() { (i, *v) } else { b },
            );
        assert_eq!(c.lags[i], 7);
        assert!(r > 0.99, "{r}");
        let d = estimate_delay(&x, &y, 20).unwrap();
        assert_eq!(d.lag_samples, 7);
        assert!(d.coefficient > 0.99);
        // An inverting path is found by |r|.
        let neg: Vec<f64> = y.iter().map(|v| -v).collect();
        let d = estimate_delay(&x, &neg, 20).unwrap();
        assert_eq!(d.lag_samples, 7);
        assert!(d.coefficient < -0.99);
    }

    #[test]
    fn correlation_coefficients_lie_in_minus_one_to_one() {
        let x = white(300, 3);
        let y: Vec<f64> = x
            .iter()
            .zip(white(300, 4))
            .map(|(a, b)| 0.5 * a + b)
            .collect();
        for c in [
            cross_correlation(&x, &y, 250).unwrap(),
            cross_correlation(&x, &x, 100).unwrap(),
        ] {
            assert!(c.coefficients.iter().all(|r| (-1.0..=1.0).contains(r)));
        }
        let auto = cross_correlation(&x, &x, 5).unwrap();
        assert!((auto.coefficients[5] - 1.0).abs() < 1e-12);
        // A line against itself shifted correlates perfectly at every lag.
        let ramp: Vec<f64> = (0..50).map(|k| k as f64).collect();
        assert!(cross_correlation(&ramp, &ramp, 10)
            .unwrap()
            .coefficients
            .iter()
            .all(|r| (r - 1.0).abs() < 1e-12));
    }

    #[test]
    fn correlation_rejects_constant_signals_bad_windows_and_bad_data() {
        let x = white(100, 5);
        let e = cross_correlation(&x, &[0.1; 100], 5)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`y` is constant"), "{e}");
        let e = estimate_delay(&[2.5; 100], &x, 5).unwrap_err().to_string();
        assert!(e.contains("`x` is constant"), "{e}");
        assert!(cross_correlation(&x, &x, 100).is_err());
        assert!(cross_correlation(&x, &x, 98).is_err());
        assert!(cross_correlation(&x, &x, 97).is_ok());
        assert!(cross_correlation(&x, &x[..99], 5).is_err());
        assert!(cross_correlation(&[], &[], 0).is_err());
        let mut bad = x.clone();
        bad[3] = f64::NAN;
        assert!(cross_correlation(&x, &bad, 5).is_err());
        // Flat only at the end: constant over the segment compared at the largest lags.
        let mut step = x.clone();
        step[40..].iter_mut().for_each(|v| *v = 1.0);
        assert!(cross_correlation(&step, &x, 50).is_err());
        assert!(cross_correlation(&step, &x, 10).is_ok());
    }

    #[test]
    fn dataset_delays_pair_every_input_with_every_output() {
        let u1 = white(1000, 7);
        let u2 = white(1000, 8);
        let ds = Dataset {
            name: "tendon".into(),
            sample_time_secs: 0.04,
            series: vec![
                Series {
                    channel: Channel::new("tau", Unit::Nm),
                    role: Role::Input,
                    values: u1.clone(),
                },
                Series {
                    channel: Channel::new("f", Unit::N),
                    role: Role::Input,
                    values: u2.clone(),
                },
                Series {
                    channel: Channel::new("phi", Unit::Rad),
                    role: Role::Output,
                    values: delayed(&u1, 7),
                },
                Series {
                    channel: Channel::new("flat", Unit::Rad),
                    role: Role::Reference,
                    values: vec![0.0; 1000],
                },
            ],
        };
        let d = dataset_delays(&ds, 0.6).unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(
            (d[0].input.as_str(), d[0].output.as_str(), d[0].lag_samples),
            ("tau", "phi", 7)
        );
        assert!((d[0].delay_secs - 0.28).abs() < 1e-12 && d[0].coefficient > 0.99);
        assert!(
            d[1].coefficient.abs() < 0.2,
            "unrelated input: {}",
            d[1].coefficient
        );
        let mut flat = ds.clone();
        flat.series[0].values = vec![1.0; 1000];
        let e = dataset_delays(&flat, 0.6).unwrap_err().report();
        assert!(e.contains("`tau` is constant"), "{e}");
        assert!(dataset_delays(&ds, 100.0).is_err());
    }
}
