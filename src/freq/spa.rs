//! `spa`: Blackman-Tukey spectral analysis as MATLAB's `spa` does it. Covariances are taken to
//! the lag window's size only, so the cost is `O(N M)` per signal pair, never `O(N^2)`.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix};

use super::dft::check_records;
use super::Frf;
use crate::error::{Error, Result};

/// MATLAB's frequency grid: `(1..=128)/128 * pi/Ts` rad/s.
pub(crate) const GRID: usize = 128;

/// A per-frequency matrix is singular when its smallest singular value (or Cholesky pivot)
/// is below this fraction of its largest (round-off of a rank-deficient matrix sits near
/// 1e-16).
const SINGULAR: f64 = 1e-12;

/// Sweeps allowed to a small SVD (they converge in a few dozen).
pub(crate) const MAX_SVD_ITERATIONS: usize = 1000;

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
    if response
        .first()
        .is_some_and(|g| g.iter().all(|v| v.re.is_nan()))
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
    // G Phi_uu = Phi_yu with Phi_uu Hermitian, so Phi_uu G^H = Phi_yu^H.
    let phi_uy = DMatrix::from_fn(nu, 1, |i, _| s.at(i, y, w));
    let phi_yy = s.at(y, y, w).re;
    let Some(g_adjoint) = hermitian_solve(phi_uu, &phi_uy) else {
        return (vec![Complex::new(f64::NAN, f64::NAN); nu], f64::NAN);
    };
    let explained = (g_adjoint.adjoint() * &phi_uy)[(0, 0)].re;
    let c = if phi_yy > 0.0 {
        (explained / phi_yy).clamp(0.0, 1.0)
    } else {
        f64::NAN
    };
    (g_adjoint.iter().map(|z| z.conj()).collect(), c)
}

/// `A^-1 b` for a Hermitian `A`: by Cholesky when it is positive definite (the usual case:
/// a lag-windowed spectrum of inputs), else by SVD; `None` when `A` is singular.
fn hermitian_solve(
    a: DMatrix<Complex<f64>>,
    b: &DMatrix<Complex<f64>>,
) -> Option<DMatrix<Complex<f64>>> {
    if a.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return None;
    }
    if let Some(chol) = a.clone().cholesky() {
        let d: Vec<f64> = chol
            .l_dirty()
            .diagonal()
            .iter()
            .map(|z| z.norm_sqr())
            .collect();
        let (lo, hi) = range(&d);
        if hi > 0.0 && lo > SINGULAR * hi {
            return Some(chol.solve(b));
        }
        return None;
    }
    // A bounded iteration count: an SVD that does not converge is read as singular.
    let sv = a.try_svd(true, true, f64::EPSILON, MAX_SVD_ITERATIONS)?;
    let (lo, hi) = range(sv.singular_values.as_slice());
    if !(hi > 0.0 && lo > SINGULAR * hi) {
        return None;
    }
    sv.pseudo_inverse(0.0).ok().map(|inv| inv * b)
}

/// The smallest and largest of `v`.
fn range(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), x| {
        (lo.min(*x), hi.max(*x))
    })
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
        // W(k) / N at lags -M..=M (index k + M).
        let window: Vec<f64> = (0..=2 * m)
            .map(|j| {
                let k = j.abs_diff(m) as f64;
                0.5 * (1.0 + (PI * k / m as f64).cos()) / n
            })
            .collect();
        // cos and sin of pi j k / GRID, by (j k) mod 2 GRID so that the angles stay exact.
        let table: Vec<(f64, f64)> = (0..2 * GRID)
            .map(|r| (PI * r as f64 / GRID as f64).sin_cos())
            .map(|(sin, cos)| (cos, sin))
            .collect();
        let mut upper = Vec::new();
        for (a, sa) in signals.iter().enumerate() {
            for (b, sb) in signals.iter().enumerate().skip(a) {
                let r = windowed_covariance(sa, sb, a == b, &window);
                // R(k) e^{-iwk} + R(-k) e^{iwk} = (R(k) + R(-k)) cos wk - i (R(k) - R(-k)) sin wk.
                let even: Vec<f64> = (1..=m).map(|k| r[m + k] + r[m - k]).collect();
                let odd: Vec<f64> = (1..=m).map(|k| r[m + k] - r[m - k]).collect();
                let spectrum = (1..=GRID)
                    .map(|j| {
                        let (mut re, mut im) = (r[m], 0.0);
                        for (k, (e, o)) in even.iter().zip(&odd).enumerate() {
                            let (cos, sin) = table[j * (k + 1) % (2 * GRID)];
                            re += e * cos;
                            im -= o * sin;
                        }
                        Complex::new(re, im)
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

/// `W(k) R_ab(k)` at lags `-M..=M` (entry `k + M`) for `window[k + M] = W(k) / N`. The Hann
/// window is zero at `|k| = M`, so those lags are not summed; an auto-covariance is even, so
/// only its lags `k >= 0` are.
fn windowed_covariance(a: &[f64], b: &[f64], auto: bool, window: &[f64]) -> Vec<f64> {
    let m = window.len() / 2;
    let inner = m.saturating_sub(1);
    let lag = |j: usize| -> usize { j.abs_diff(m) };
    let raw: Vec<f64> = if auto {
        let half = cross_covariance(a, b, 0, inner);
        (0..=2 * m)
            .map(|j| if lag(j) < m { half[lag(j)] } else { 0.0 })
            .collect()
    } else {
        let full = cross_covariance(a, b, inner, inner);
        (0..=2 * m)
            .map(|j| if lag(j) < m { full[j - 1] } else { 0.0 })
            .collect()
    };
    raw.iter().zip(window).map(|(c, w)| c * w).collect()
}

/// `N R_ab(k) = sum_t a(t+k) b(t)` for `k = -back..=ahead` (entry `k + back`), over the
/// samples both records hold. The inner loops run over the lags, contiguous in `a` and
/// independent of each other, so they vectorise; four samples of `b` share one pass over the
/// accumulators, which halves the memory traffic. The cost is `(back + ahead + 1) N`.
fn cross_covariance(a: &[f64], b: &[f64], back: usize, ahead: usize) -> Vec<f64> {
    let n = a.len().min(b.len());
    let width = back + ahead + 1;
    let mut acc = vec![0.0; width];
    let mut t = 0;
    while t < n {
        // Samples whose whole window a[t-back ..= t+ahead] (and the next three's) is inside.
        if t >= back && t + 3 + ahead < n {
            let (b0, b1, b2, b3) = (b[t], b[t + 1], b[t + 2], b[t + 3]);
            let w = &a[t - back..t + ahead + 4];
            let lanes = acc.iter_mut().zip(w).zip(&w[1..]).zip(&w[2..]).zip(&w[3..]);
            for ((((c, x0), x1), x2), x3) in lanes {
                *c += x0 * b0 + x1 * b1 + x2 * b2 + x3 * b3;
            }
            t += 4;
            continue;
        }
        // Lags with 0 <= t + k < n: entries lo..=hi, reading a from t + lo - back.
        let lo = back.saturating_sub(t);
        let hi = (n - 1 - t + back).min(width - 1);
        let start = t + lo - back;
        if let (Some(out), Some(window)) = (acc.get_mut(lo..=hi), a.get(start..=start + hi - lo)) {
            for (c, x) in out.iter_mut().zip(window) {
                *c += x * b[t];
            }
        }
        t += 1;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covariances_and_pair_indexing() {
        // Small integers: every sum is exact, whatever the order.
        let a: Vec<f64> = (0..23).map(|t| ((t * 7) % 5) as f64 - 2.0).collect();
        let b: Vec<f64> = (0..23).map(|t| ((t * 3) % 7) as f64 - 3.0).collect();
        // sum_t a(t+k) b(t) by hand for k = -3..=3.
        let direct = |k: i64| -> f64 {
            (0..23_i64)
                .filter(|t| (0..23).contains(&(t + k)))
                .map(|t| a[(t + k) as usize] * b[t as usize])
                .sum()
        };
        let r = cross_covariance(&a, &b, 3, 3);
        for (j, k) in (-3..=3).enumerate() {
            assert_eq!(r[j], direct(k), "lag {k}");
        }
        assert_eq!(cross_covariance(&a, &b, 1, 2), r[2..6]);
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
        // A zero output is a zero response, its coherence undefined.
        let u: Vec<f64> = (0..100).map(|t| ((t * 37) % 11) as f64 - 5.0).collect();
        let frf = spa(&[0.0; 100], &[&u], 0.1, None).unwrap();
        assert!(frf.response[0].iter().all(|g| g.norm() == 0.0));
        assert!(frf.coherence[0].iter().all(|c| c.is_nan()));
    }
}
