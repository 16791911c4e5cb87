//! `spa`: Blackman-Tukey spectral analysis as MATLAB's `spa` does it. Covariances are taken to
//! the lag window's size only, so the cost is `O(N M)` per signal pair, never `O(N^2)`.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix};

use super::dft::check_records;
use super::Frf;
use crate::error::{Error, Result};

/// MATLAB's frequency grid: `(1..=128)/128 * pi/Ts` rad/s.
pub(crate) const GRID: usize = 128;

/// A per-frequency matrix is singular when its smallest singular value is below this
/// fraction of its largest (round-off of a rank-deficient matrix sits near 1e-16).
const SINGULAR: f64 = 1e-12;

/// MATLAB `spa`: Blackman-Tukey spectral analysis of output `y` against inputs `u` with a Hann
/// lag window of size `M = lag_size` (default MATLAB's `min(30, N/10)`), at MATLAB's 128
/// frequencies `(1..=128)/128 * pi/Ts` rad/s, returned in Hz. The covariances are the biased
/// ones of the signals as given (not re-centred: detrend first). With several inputs,
/// `G = Phi_yu Phi_uu^-1` at each frequency (MISO), and every input's coherence row holds the
/// squared multiple coherence `Phi_yu Phi_uu^-1 Phi_uy / Phi_yy`. Where `Phi_uu` is singular
/// the response and coherence are NaN; an error if that is so at every frequency, or if the
/// record is shorter than the window.
pub fn spa(y: &[f64], u: &[&[f64]], ts_secs: f64, lag_size: Option<usize>) -> Result<Frf> {
    if u.is_empty() {
        return Err(Error::signal("spa", "no input signal given"));
    }
    let mut records: Vec<&[f64]> = u.to_vec();
    records.push(y);
    let n = check_records("spa", ts_secs, &records)?;
    let m = lag_size.unwrap_or((n / 10).min(30));
    if m == 0 || m >= n {
        return Err(Error::signal(
            "spa",
            format!("lag window size {m} needs 1 <= M < N = {n} samples: give a longer record"),
        ));
    }
    let spectra = Spectra::new(&records, m);
    let nu = u.len();
    let mut response = vec![Vec::with_capacity(GRID); nu];
    let mut coherence = vec![Vec::with_capacity(GRID); nu];
    for w in 0..GRID {
        let (g, c) = solve_at(&spectra, w, nu);
        for i in 0..nu {
            response[i].push(
                g.get(i)
                    .copied()
                    .unwrap_or(Complex::new(f64::NAN, f64::NAN)),
            );
            coherence[i].push(c);
        }
    }
    if coherence
        .first()
        .is_some_and(|c| c.iter().all(|v| v.is_nan()))
    {
        return Err(Error::signal(
            "spa",
            "the input spectrum is singular at every frequency: the inputs are zero or collinear",
        ));
    }
    let nyquist = 0.5 / ts_secs;
    Ok(Frf {
        method: format!(
            "spa: Blackman-Tukey, Hann lag window M = {m}, biased covariances of {n} samples, \
             {GRID} frequencies"
        ),
        frequencies_hz: (1..=GRID)
            .map(|k| k as f64 / GRID as f64 * nyquist)
            .collect(),
        response,
        coherence,
    })
}

/// `G` (one value per input) and the squared (multiple) coherence at grid frequency `w`;
/// NaN where `Phi_uu` is singular.
fn solve_at(s: &Spectra, w: usize, nu: usize) -> (Vec<Complex<f64>>, f64) {
    let y = nu;
    let phi_uu = DMatrix::from_fn(nu, nu, |j, i| s.at(j, i, w));
    let phi_yu = DMatrix::from_fn(1, nu, |_, i| s.at(y, i, w));
    let phi_yy = s.at(y, y, w).re;
    let sv = phi_uu.clone().svd(true, true);
    let (lo, hi) = sv
        .singular_values
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let inverse = match sv.pseudo_inverse(0.0) {
        Ok(inv) if hi > 0.0 && lo > SINGULAR * hi => inv,
        _ => return (vec![Complex::new(f64::NAN, f64::NAN); nu], f64::NAN),
    };
    let g = &phi_yu * inverse;
    let explained = (&g * phi_yu.adjoint())[(0, 0)].re;
    let c = if phi_yy > 0.0 {
        (explained / phi_yy).clamp(0.0, 1.0)
    } else {
        f64::NAN
    };
    (g.iter().copied().collect(), c)
}

/// The windowed cross spectra `Phi_ab(w) = sum_{|k| <= M} W(k) R_ab(k) e^{-i w k}` of every
/// pair of signals at the grid frequencies, with `R_ab(k) = 1/N sum_t a(t+k) b(t)`.
struct Spectra {
    signals: usize,
    /// `Phi_ab` for `a <= b`, `GRID` values each, row-major over the pairs.
    upper: Vec<Vec<Complex<f64>>>,
}

impl Spectra {
    fn new(signals: &[&[f64]], m: usize) -> Self {
        let n = signals.first().map_or(0, |s| s.len()) as f64;
        let window: Vec<f64> = (0..=m)
            .map(|k| 0.5 * (1.0 + (PI * k as f64 / m as f64).cos()))
            .collect();
        // e^{-i w k} for each grid frequency w_j = pi j / GRID and lag k <= M.
        let phase: Vec<Vec<Complex<f64>>> = (1..=GRID)
            .map(|j| {
                (0..=m)
                    .map(|k| Complex::from_polar(1.0, -PI * (j * k) as f64 / GRID as f64))
                    .collect()
            })
            .collect();
        let mut upper = Vec::new();
        for (a, sa) in signals.iter().enumerate() {
            for sb in &signals[a..] {
                // R_ab(k) and R_ab(-k) = R_ba(k), windowed.
                let plus: Vec<f64> = (0..=m).map(|k| window[k] * dot(&sa[k..], sb) / n).collect();
                let minus: Vec<f64> = (0..=m).map(|k| window[k] * dot(&sb[k..], sa) / n).collect();
                let spectrum = phase
                    .iter()
                    .map(|e| {
                        (1..=m).fold(Complex::new(plus[0], 0.0), |acc, k| {
                            acc + e[k] * plus[k] + e[k].conj() * minus[k]
                        })
                    })
                    .collect();
                upper.push(spectrum);
            }
        }
        Self {
            signals: signals.len(),
            upper,
        }
    }

    /// `Phi_ab` at grid frequency `w` (`Phi_ba` is its conjugate for real signals).
    fn at(&self, a: usize, b: usize, w: usize) -> Complex<f64> {
        let (lo, hi, flip) = if a <= b { (a, b, false) } else { (b, a, true) };
        // Pairs before row `lo`: signals + (signals - 1) + .. (lo rows).
        let row = lo * self.signals - lo * (lo.saturating_sub(1)) / 2;
        let v = self
            .upper
            .get(row + hi - lo)
            .and_then(|s| s.get(w))
            .copied()
            .unwrap_or(Complex::new(f64::NAN, f64::NAN));
        if flip {
            v.conj()
        } else {
            v
        }
    }
}

/// `sum_t a_t b_t` over the shorter of the two, in four lanes (the compiler keeps strict
/// order for one accumulator, which would make `spa` several times slower).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut lanes = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            lanes[l] += x[l] * y[l];
        }
    }
    lanes.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_indexing_and_dot() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(dot(&a, &a), 55.0);
        assert_eq!(dot(&a[1..], &a), 40.0);
        let s: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..50).map(|t| ((t * (i + 3)) % 7) as f64).collect())
            .collect();
        let refs: Vec<&[f64]> = s.iter().map(Vec::as_slice).collect();
        let spectra = Spectra::new(&refs, 5);
        for a in 0..3 {
            for b in 0..3 {
                let direct = Spectra::new(&[refs[a], refs[b]], 5).at(0, 1, 17);
                assert!((spectra.at(a, b, 17) - direct).norm() < 1e-9, "{a} {b}");
            }
        }
    }

    #[test]
    fn too_short_or_zero_inputs_are_errors() {
        assert!(spa(&[1.0; 5], &[&[1.0; 5]], 0.1, None).is_err());
        assert!(spa(&[1.0; 100], &[&[0.0; 100]], 0.1, None).is_err());
        assert!(spa(&[1.0; 100], &[], 0.1, None).is_err());
    }
}
