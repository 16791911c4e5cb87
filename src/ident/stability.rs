//! Keeping noise and input-filter denominators stable: a monic polynomial in `q^-1` whose
//! roots leave the unit circle gets them reflected to `1/conj(z)`. For C this leaves the
//! noise spectrum unchanged up to a constant (the spectral-factor argument), and for D/F it
//! is a cheap projection back into the admissible set; PEM applies it to trial parameters
//! before their cost is evaluated.

use nalgebra::Complex;

use crate::linsys::analysis;

/// Largest root radius kept after reflection: roots on (or reflected onto) the unit circle are
/// pulled in to this radius so the inverse filters stay strictly stable.
const MAX_RADIUS: f64 = 0.999;

/// Reflects roots of the monic `p` with `|z| >= 1` to `1/conj(z)` (and pulls roots at
/// `|z| > MAX_RADIUS` in to it). Leaves `p` untouched, bit for bit, when it is already stable.
/// `Some(true)` if `p` changed, `None` if the roots could not be computed.
pub(crate) fn reflect_into_unit_circle(p: &mut [f64]) -> Option<bool> {
    if p.len() <= 1 {
        return Some(false);
    }
    let roots = analysis::roots(p)?;
    if roots.iter().all(|z| z.norm() < MAX_RADIUS) {
        return Some(false);
    }
    let fixed: Vec<Complex<f64>> = roots
        .iter()
        .map(|z| {
            let r = z.norm();
            let z = if r >= 1.0 { *z / (r * r) } else { *z };
            let r = z.norm();
            if r > MAX_RADIUS {
                z * (MAX_RADIUS / r)
            } else {
                z
            }
        })
        .collect();
    let q = from_roots(&fixed);
    if q.len() != p.len() || q.iter().any(|c| !c.is_finite()) {
        return None;
    }
    p.copy_from_slice(&q);
    Some(true)
}

/// `prod_i (1 - z_i q^-1)`, real part (roots come in conjugate pairs).
fn from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for z in roots {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (j, cj) in c.iter().enumerate() {
            next[j] += cj;
            next[j + 1] -= cj * z;
        }
        c = next;
    }
    c.iter().map(|x| x.re).collect()
}

/// True when every root of the monic `p` is strictly inside the unit circle.
#[cfg(test)]
pub(crate) fn is_stable(p: &[f64]) -> bool {
    p.len() <= 1 || analysis::roots(p).is_some_and(|r| r.iter().all(|z| z.norm() < 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unstable_roots_are_reflected_and_stable_polynomials_untouched() {
        // Roots 2 and 0.5: 1 - 2.5 q^-1 + q^-2 becomes (1 - 0.5 q^-1)^2.
        let mut p = vec![1.0, -2.5, 1.0];
        assert_eq!(reflect_into_unit_circle(&mut p), Some(true));
        assert!(
            (p[1] + 1.0).abs() < 1e-12 && (p[2] - 0.25).abs() < 1e-12,
            "{p:?}"
        );
        assert!(is_stable(&p));
        let mut s = vec![1.0, -0.9, 0.2];
        let before = s.clone();
        assert_eq!(reflect_into_unit_circle(&mut s), Some(false));
        assert_eq!(s, before);
        // A complex pair at radius 1.25 goes to radius 0.8.
        let mut c = vec![1.0, -2.0 * 1.25 * 0.4f64.cos(), 1.5625];
        reflect_into_unit_circle(&mut c);
        assert!((c[2] - 0.64).abs() < 1e-12, "{c:?}");
        assert!(!is_stable(&[1.0, -1.5]));
    }
}
