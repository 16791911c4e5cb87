//! The best linear approximation of a plant (Pintelon and Schoukens) from periodic multisine
//! experiments: the references' cross spectra make it consistent in closed loop and with
//! coupled inputs, where `Y/U` would return the controller's inverse.

use nalgebra::{Complex, DMatrix};

use super::dft::{period_mean, PeriodDft};
use super::spa::MAX_SVD_ITERATIONS;
use super::Frf;
use crate::error::{Error, Result};

/// One multisine experiment on a plant: the excited signals r (the references or the
/// open-loop inputs), the plant inputs u the model maps and the output y, each the whole
/// record (settling periods first, then whole periods).
#[derive(Clone, Debug, PartialEq)]
pub struct Realisation {
    /// The excited signals, one record each.
    pub references: Vec<Vec<f64>>,
    /// The plant inputs, one record each.
    pub inputs: Vec<Vec<f64>>,
    /// The plant output.
    pub output: Vec<f64>,
}

/// `Phi_ur` is singular at a bin when its smallest singular value is below this fraction
/// of its largest.
const SINGULAR: f64 = 1e-10;

/// Best linear approximation (Pintelon & Schoukens) from several realisations with
/// independent random phases: per realisation, the DFTs averaged over the whole periods after
/// `settle_periods`, at `bins` (`1 <= k <= P/2`); then per bin `G = Phi_yr Phi_ur^+` with
/// `Phi_yr = sum_r Y R^H` (1 x nr) and `Phi_ur = sum_r U R^H` (nu x nr), `^+` the right
/// pseudo-inverse (least squares over the references; the inverse when nu = nr). The sums
/// over realisations are of rank-one terms, so `Phi_ur` has rank nu only with at least nu
/// references and nu realisations: fewer is an error, and so is a singular `Phi_ur` at a bin
/// (named by its frequency). Handles feedback (u depends on y) and coupled inputs. The
/// coherence is left empty.
pub fn bla(
    realisations: &[Realisation],
    period_samples: usize,
    settle_periods: usize,
    bins: &[usize],
    ts_secs: f64,
) -> Result<Frf> {
    let (nr, nu, periods) = check(realisations, period_samples, settle_periods, bins, ts_secs)?;
    let dft = PeriodDft::new(period_samples);
    let start = settle_periods * period_samples;
    // Per realisation: rows r..., u..., y of DFTs at the bins.
    let spectra: Vec<Vec<Vec<Complex<f64>>>> = realisations
        .iter()
        .map(|r| {
            let p = periods(r);
            r.references
                .iter()
                .chain(&r.inputs)
                .chain(std::iter::once(&r.output))
                .map(|x| dft.at(&period_mean(x, start, period_samples, p), bins))
                .collect()
        })
        .collect();
    let mut response = vec![Vec::with_capacity(bins.len()); nu];
    let df = 1.0 / (period_samples as f64 * ts_secs);
    for (j, &k) in bins.iter().enumerate() {
        let phi_ur = DMatrix::from_fn(nu, nr, |a, b| {
            spectra
                .iter()
                .map(|s| s[nr + a][j] * s[b][j].conj())
                .sum::<Complex<f64>>()
        });
        let phi_yr = DMatrix::from_fn(1, nr, |_, b| {
            spectra
                .iter()
                .map(|s| s[nr + nu][j] * s[b][j].conj())
                .sum::<Complex<f64>>()
        });
        let g = phi_yr * right_inverse(phi_ur, k as f64 * df)?;
        for (i, row) in response.iter_mut().enumerate() {
            row.push(g[(0, i)]);
        }
    }
    let method = format!(
        "BLA: G = Phi_yr Phi_ur^+ from {} realisations x {nr} references, DFTs averaged over \
         the whole periods of {period_samples} samples after {settle_periods} settling periods, \
         at {} bins",
        realisations.len(),
        bins.len()
    );
    Ok(Frf {
        method,
        frequencies_hz: bins.iter().map(|&k| k as f64 * df).collect(),
        response,
        coherence: Vec::new(),
    })
}

/// `M^+ = M^H (M M^H)^-1` of a full-row-rank `M` (by SVD), or an error naming `hz`.
fn right_inverse(m: DMatrix<Complex<f64>>, hz: f64) -> Result<DMatrix<Complex<f64>>> {
    let finite = m.iter().all(|z| z.re.is_finite() && z.im.is_finite());
    let svd = finite
        .then(|| m.try_svd(true, true, f64::EPSILON, MAX_SVD_ITERATIONS))
        .flatten()
        .ok_or_else(|| {
            Error::signal(
                "bla",
                format!("Phi_ur at {hz:.6} Hz is not finite or its SVD did not converge"),
            )
        })?;
    let (lo, hi) = svd
        .singular_values
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let singular = || {
        Error::signal(
            "bla",
            format!(
                "Phi_ur is singular at {hz:.6} Hz (condition {:.3e}): the references do not \
                 excite every input independently there; use more realisations of \
                 independent random phases",
                hi / lo
            ),
        )
    };
    if hi.is_nan() || hi <= 0.0 || lo <= SINGULAR * hi {
        return Err(singular());
    }
    svd.pseudo_inverse(0.0).map_err(|_| singular())
}

/// Checks the experiments' shapes; returns (references, inputs, and a function giving a
/// realisation's number of whole periods after the settling ones).
fn check(
    realisations: &[Realisation],
    period: usize,
    settle: usize,
    bins: &[usize],
    ts_secs: f64,
) -> Result<(usize, usize, impl Fn(&Realisation) -> usize)> {
    let err = |m: String| Err(Error::signal("bla", m));
    let Some(first) = realisations.first() else {
        return err("no realisation given".into());
    };
    let (nr, nu) = (first.references.len(), first.inputs.len());
    if !(ts_secs.is_finite() && ts_secs > 0.0) {
        return err(format!(
            "sample time {ts_secs} s is not positive and finite"
        ));
    }
    if bins.is_empty() || bins.iter().any(|&k| k == 0 || 2 * k > period) {
        return err(format!(
            "bins must be given and lie in 1..={} for a period of {period} samples",
            period / 2
        ));
    }
    if nu == 0 || nr < nu || realisations.len() < nu {
        return err(format!(
            "{} realisations x {nr} references cannot separate {nu} inputs: give at least as \
             many references and realisations (independent random phases) as inputs",
            realisations.len()
        ));
    }
    let periods = move |r: &Realisation| (r.output.len() / period.max(1)).saturating_sub(settle);
    for (i, r) in realisations.iter().enumerate() {
        let n = r.output.len();
        let series = r.references.iter().chain(&r.inputs);
        if r.references.len() != nr || r.inputs.len() != nu {
            return err(format!(
                "realisation {} has {} references and {} inputs, the first {nr} and {nu}",
                i + 1,
                r.references.len(),
                r.inputs.len()
            ));
        }
        if series.clone().any(|x| x.len() != n) || periods(r) == 0 {
            return err(format!(
                "realisation {}: every record must have the output's {n} samples, at least \
                 {} periods of {period} ({settle} settling and one more)",
                i + 1,
                settle + 1
            ));
        }
        let finite = |x: &Vec<f64>| x.iter().all(|v| v.is_finite());
        if !series.chain(std::iter::once(&r.output)).all(finite) {
            return err(format!("realisation {} has non-finite samples", i + 1));
        }
    }
    Ok((nr, nu, periods))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_checked() {
        let r = Realisation {
            references: vec![vec![1.0; 64]],
            inputs: vec![vec![1.0; 64], vec![1.0; 64]],
            output: vec![1.0; 64],
        };
        let e = bla(&[r.clone(), r.clone()], 32, 0, &[1], 0.1).unwrap_err();
        assert!(e.to_string().contains("cannot separate 2 inputs"), "{e}");
        let one = Realisation {
            inputs: vec![vec![1.0; 64]],
            ..r.clone()
        };
        assert!(bla(std::slice::from_ref(&one), 32, 2, &[1], 0.1).is_err());
        assert!(bla(std::slice::from_ref(&one), 32, 0, &[17], 0.1).is_err());
        assert!(bla(&[], 32, 0, &[1], 0.1).is_err());
        // A constant reference excites nothing at bin 1: singular, named by frequency.
        let e = bla(&[one], 32, 0, &[1], 0.1).unwrap_err().to_string();
        assert!(e.contains("0.312500 Hz"), "{e}");
    }
}
