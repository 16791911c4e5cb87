//! Decimation by an integer factor with anti-aliasing, like MATLAB `decimate(x, r, 'fir')`
//! but zero-phase.
//!
//! Filter: a Hamming windowed-sinc low-pass with cut-off at 0.8 of the new Nyquist frequency,
//! `0.4 / r` cycles per (old) sample, and a transition band reaching exactly the new Nyquist
//! `0.5 / r` (width `0.2 / r`, so `3.3 r / 0.2 = 16.5 r` order: 35 taps for r = 2). It is
//! applied forward-backward ([`apply_zero_phase`], odd-reflection edges), so nothing is delayed
//! and everything above the new Nyquist is attenuated by at least 2 x 46 = 92 dB (typically
//! 106 dB, see [`super::fir`]); the pass band, flat to about 0.1 dB, reaches 0.6 of the new
//! Nyquist. Then samples `0, r, 2r, ...` are
//! kept: new sample `i` is old sample `i r`, at `t = i r ts`.

use super::fir::{apply_zero_phase, LowPass, Window};
use super::{check_sample_time, Dataset, Series};
use crate::error::{Error, Result};

const STEP: &str = "decimate";

fn check_factor(factor: usize) -> Result<()> {
    if factor == 0 {
        return Err(Error::signal(
            STEP,
            "factor 0: the decimation factor must be an integer >= 1",
        ));
    }
    Ok(())
}

/// The anti-aliasing filter for decimation by `factor` (>= 2), designed at a unit sample time
/// (so its frequencies are in cycles per old sample).
pub fn decimation_filter(factor: usize) -> Result<LowPass> {
    check_factor(factor)?;
    if factor < 2 {
        return Err(Error::signal(
            STEP,
            "factor 1 needs no anti-aliasing filter; use a factor >= 2",
        ));
    }
    let r = factor as f64;
    LowPass::with_transition(0.4 / r, 0.2 / r, 1.0, Window::Hamming)
}

/// Low-pass `x` zero-phase and keep every `factor`-th sample starting with the first;
/// `factor = 1` returns `x` unchanged. The output has `ceil(n / factor)` samples. Needs at least
/// as many samples as the filter has taps (about `16.5 factor`).
pub fn decimate(x: &[f64], factor: usize) -> Result<Vec<f64>> {
    check_factor(factor)?;
    super::check_signal(STEP, "x", x)?;
    if factor == 1 {
        return Ok(x.to_vec());
    }
    let f = decimation_filter(factor)?;
    if x.len() < f.taps.len() {
        return Err(Error::signal(
            STEP,
            format!(
                "the signal has {} samples; decimating by {factor} needs at least {} (the anti-aliasing filter's taps); \
                 use a smaller factor or a longer record",
                x.len(),
                f.taps.len()
            ),
        ));
    }
    let y = apply_zero_phase(&f.taps, x)?;
    Ok(y.into_iter().step_by(factor).collect())
}

/// Decimate every series of a dataset (inputs and outputs alike, so their relation is
/// unchanged) and multiply the sample time by `factor`.
pub fn decimate_dataset(ds: &Dataset, factor: usize) -> Result<Dataset> {
    check_sample_time(STEP, ds.sample_time_secs)?;
    let series = ds
        .series
        .iter()
        .map(|s| {
            let values = decimate(&s.values, factor)
                .map_err(|e| Error::context(format!("{STEP}: series `{}`", s.channel.name), e))?;
            Ok(Series {
                channel: s.channel.clone(),
                role: s.role,
                values,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Dataset {
        name: ds.name.clone(),
        sample_time_secs: ds.sample_time_secs * factor as f64,
        series,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::{Channel, Unit};
    use crate::data::Role;
    use std::f64::consts::PI;

    fn sine(n: usize, cycles_per_sample: f64) -> Vec<f64> {
        (0..n)
            .map(|k| (2.0 * PI * cycles_per_sample * k as f64 + 0.7).sin())
            .collect()
    }

    #[test]
    fn decimate_keeps_a_pass_band_sine_sample_for_sample() {
        for r in [2, 3, 5] {
            let n = 3000;
            // 0.25 of the new Nyquist, well inside the pass band.
            let x = sine(n, 0.25 * 0.5 / r as f64);
            let y = decimate(&x, r).unwrap();
            assert_eq!(y.len(), n.div_ceil(r));
            let taps = decimation_filter(r).unwrap().taps.len();
            let err = (taps / r..y.len() - taps / r)
                .map(|i| (y[i] - x[i * r]).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-3, "r = {r}: {err}");
        }
    }

    #[test]
    fn decimate_attenuates_a_sine_above_the_new_nyquist() {
        for r in [2, 4] {
            let n = 4000;
            // Between the new Nyquist and the old one: would alias to 0.3 / r without filtering.
            let x = sine(n, 0.7 * 0.5 / r as f64 + 0.5 / r as f64);
            let y = decimate(&x, r).unwrap();
            let taps = decimation_filter(r).unwrap().taps.len();
            let peak = (taps / r..y.len() - taps / r)
                .map(|i| y[i].abs())
                .fold(0.0, f64::max);
            assert!(peak < 1e-5, "r = {r}: aliased amplitude {peak}");
            // Naive sub-sampling would have kept the full amplitude.
            let naive = x.iter().step_by(r).fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(naive > 0.9);
        }
    }

    #[test]
    fn decimate_filter_meets_its_bands() {
        let f = decimation_filter(2).unwrap();
        assert_eq!(f.taps.len(), 35);
        assert!(
            (f.stop_band_edge_hz() - 0.25).abs() < 0.01 && f.stop_band_edge_hz() <= 0.25 + 1e-12
        );
        assert!(crate::data::gain_db(&f.taps, 0.25, 1.0) < -f.attenuation_db());
    }

    #[test]
    fn decimate_rejects_bad_factors_and_short_signals() {
        assert!(decimate(&[1.0; 100], 0).is_err());
        assert_eq!(decimate(&[1.0, 2.0], 1).unwrap(), vec![1.0, 2.0]);
        assert!(decimate(&[1.0; 10], 2).is_err());
        assert!(decimate(&[], 2).is_err());
        assert!(decimation_filter(1).is_err());
    }

    #[test]
    fn decimate_dataset_scales_the_sample_time_and_keeps_channels() {
        let ds = Dataset {
            name: "d".into(),
            sample_time_secs: 0.01,
            series: vec![
                Series {
                    channel: Channel::new("u", Unit::V),
                    role: Role::Input,
                    values: sine(200, 0.01),
                },
                Series {
                    channel: Channel::new("q", Unit::Rad),
                    role: Role::Output,
                    values: sine(200, 0.02),
                },
            ],
        };
        let d = decimate_dataset(&ds, 3).unwrap();
        assert!((d.sample_time_secs - 0.03).abs() < 1e-15);
        assert_eq!(d.len(), 67);
        assert_eq!(d.series[1].channel, ds.series[1].channel);
        assert_eq!(d.series[0].role, Role::Input);
    }
}
