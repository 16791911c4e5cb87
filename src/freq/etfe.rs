//! `etfe`: the empirical transfer-function estimate, the ratio of the output's and the input's
//! discrete Fourier transforms, of a whole record or, for a periodic input, of the mean period.

use nalgebra::Complex;

use super::dft::{check_records, folded_dft, period_mean, PeriodDft};
use super::spa::GRID;
use super::Frf;
use crate::error::{Error, Result};

/// Periodic-input settings: period length and samples discarded first (transient).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodic {
    /// Samples per period of the input.
    pub period_samples: usize,
    /// Samples discarded at the start (the transient) before the first whole period.
    pub settle_samples: usize,
}

/// A bin is excited when its mean input DFT is at least this fraction of the largest one
/// (-40 dB): far above round-off and the leakage of whole periods, below every line of a
/// flat multisine.
const EXCITED: f64 = 1e-2;

/// MATLAB `etfe`: the ratio of the output's and input's DFTs, for one input.
///
/// Without `periodic`, MATLAB returns (unsmoothed by default) `Y/U` at its 128 frequencies
/// `(1..=128)/128 * pi/Ts` rad/s, the grid of `spa`; so does this, evaluating both DTFTs of
/// the whole record exactly at those frequencies (by folding the record onto 256 samples),
/// with no smoothing window and no coherence. With `periodic`, the DFTs of the whole periods
/// after the settling samples are averaged and `Y/U` is returned at the excited bins
/// `k / (P Ts)`, `1 <= k < P/2`, those whose mean `|U|` is at least 1 % of the largest: leakage
/// free. The coherence per bin is `|sum_p Y_p U_p*|^2 / (sum |Y_p|^2 sum |U_p|^2)` over the
/// periods `p` when there are at least two, else empty.
///
/// Several inputs cannot be told apart from one record: that is an error (use
/// [`super::bla`] with periodic inputs and several realisations of independent phases).
pub fn etfe(y: &[f64], u: &[&[f64]], ts_secs: f64, periodic: Option<Periodic>) -> Result<Frf> {
    let [u] = u else {
        return Err(Error::signal(
            "etfe",
            format!(
                "etfe needs one input, got {}: for several inputs use a periodic input with \
                 several realisations of independent random phases (bla)",
                u.len()
            ),
        ));
    };
    check_records("etfe", ts_secs, &[u, y])?;
    match periodic {
        None => Ok(whole_record(y, u, ts_secs)),
        Some(p) => periodic_etfe(y, u, ts_secs, p),
    }
}

/// `Y/U` of the whole record at the 128 `spa` frequencies (NaN where `U` is zero).
fn whole_record(y: &[f64], u: &[f64], ts_secs: f64) -> Frf {
    // pi k / 128 rad/sample is bin k of a 256-point DFT.
    let bins: Vec<usize> = (1..=GRID).collect();
    let yf = folded_dft(y, 2 * GRID, &bins);
    let uf = folded_dft(u, 2 * GRID, &bins);
    let response = yf.iter().zip(&uf).map(|(y, u)| ratio(*y, *u)).collect();
    Frf {
        method: format!(
            "etfe: Y/U of the whole record ({} samples), unsmoothed, at {GRID} frequencies",
            u.len()
        ),
        frequencies_hz: bins
            .iter()
            .map(|k| *k as f64 / (2 * GRID) as f64 / ts_secs)
            .collect(),
        response: vec![response],
        coherence: Vec::new(),
    }
}

/// `y / u`, NaN for a zero `u`.
fn ratio(y: Complex<f64>, u: Complex<f64>) -> Complex<f64> {
    if u.norm() > 0.0 {
        y / u
    } else {
        Complex::new(f64::NAN, f64::NAN)
    }
}

/// The periodic estimate at the excited bins.
fn periodic_etfe(y: &[f64], u: &[f64], ts_secs: f64, p: Periodic) -> Result<Frf> {
    let (len, start) = (p.period_samples, p.settle_samples);
    let periods = u.len().saturating_sub(start) / len.max(1);
    if len < 3 || periods == 0 {
        return Err(Error::signal(
            "etfe",
            format!(
                "a periodic estimate needs a period of at least 3 samples and one whole period \
                 after the {start} settling samples; got period {len} and {} samples",
                u.len()
            ),
        ));
    }
    let dft = PeriodDft::new(len);
    let bins: Vec<usize> = (1..len.div_ceil(2)).collect();
    let um = dft.at(&period_mean(u, start, len, periods), &bins);
    let ym = dft.at(&period_mean(y, start, len, periods), &bins);
    let peak = um.iter().map(|z| z.norm()).fold(0.0, f64::max);
    if peak <= 0.0 {
        return Err(Error::signal(
            "etfe",
            "the input has no periodic excitation at any bin",
        ));
    }
    let excited: Vec<usize> = (0..bins.len())
        .filter(|&i| um[i].norm() >= EXCITED * peak)
        .collect();
    let coherence = if periods >= 2 {
        vec![period_coherence(
            (y, u),
            (start, periods),
            &dft,
            &excited,
            &bins,
        )]
    } else {
        Vec::new()
    };
    Ok(Frf {
        method: format!(
            "etfe (periodic): Y/U of the DFTs averaged over {periods} periods of {len} samples \
             after {start} settling samples, at {} excited bins",
            excited.len()
        ),
        frequencies_hz: excited
            .iter()
            .map(|&i| bins[i] as f64 / (len as f64 * ts_secs))
            .collect(),
        response: vec![excited.iter().map(|&i| ratio(ym[i], um[i])).collect()],
        coherence,
    })
}

/// The squared coherence over the `periods` whole periods from `start` at each excited bin
/// (`excited` indexes `bins`).
fn period_coherence(
    (y, u): (&[f64], &[f64]),
    (start, periods): (usize, usize),
    dft: &PeriodDft,
    excited: &[usize],
    bins: &[usize],
) -> Vec<f64> {
    let chosen: Vec<usize> = excited.iter().map(|&i| bins[i]).collect();
    let mut cross = vec![Complex::new(0.0, 0.0); chosen.len()];
    let (mut yy, mut uu) = (vec![0.0; chosen.len()], vec![0.0; chosen.len()]);
    for p in 0..periods {
        let from = start + p * dft.len;
        let span = from..from + dft.len;
        let (Some(yp), Some(up)) = (y.get(span.clone()), u.get(span)) else {
            continue;
        };
        let (yf, uf) = (dft.at(yp, &chosen), dft.at(up, &chosen));
        for j in 0..chosen.len() {
            cross[j] += yf[j] * uf[j].conj();
            yy[j] += yf[j].norm_sqr();
            uu[j] += uf[j].norm_sqr();
        }
    }
    (0..chosen.len())
        .map(|j| {
            let d = yy[j] * uu[j];
            if d > 0.0 {
                (cross[j].norm_sqr() / d).clamp(0.0, 1.0)
            } else {
                f64::NAN
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn several_inputs_short_records_and_zero_inputs_are_errors() {
        let x = vec![1.0; 64];
        let e = etfe(&x, &[&x, &x], 0.1, None).unwrap_err().to_string();
        assert!(e.contains("etfe needs one input"), "{e}");
        let p = Periodic {
            period_samples: 32,
            settle_samples: 40,
        };
        assert!(etfe(&x, &[&x], 0.1, Some(p)).is_err());
        let z = vec![0.0; 64];
        let p = Periodic {
            period_samples: 32,
            settle_samples: 0,
        };
        assert!(etfe(&x, &[&z], 0.1, Some(p)).is_err());
    }

    #[test]
    fn a_pure_gain_is_recovered_at_every_excited_bin() {
        let u: Vec<f64> = (0..96)
            .map(|t| (std::f64::consts::TAU * 3.0 * t as f64 / 32.0).cos())
            .collect();
        let y: Vec<f64> = u.iter().map(|v| 2.5 * v).collect();
        let p = Periodic {
            period_samples: 32,
            settle_samples: 0,
        };
        let frf = etfe(&y, &[&u], 0.5, Some(p)).unwrap();
        assert_eq!(frf.frequencies_hz, [3.0 / 16.0]);
        assert!((frf.response[0][0] - 2.5).norm() < 1e-12);
        assert!((frf.coherence[0][0] - 1.0).abs() < 1e-12);
    }
}
