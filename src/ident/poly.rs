//! Polynomials in the backward shift `q^-1`, stored as coefficient vectors
//! `p[0] + p[1] q^-1 + ... + p[n] q^-n` (MATLAB's row-vector convention), and the few
//! operations models need: products, filtering, evaluation on the unit circle, roots.

use nalgebra::{Complex, DMatrix};

/// `p * r` (convolution of coefficient vectors).
pub fn mul(p: &[f64], r: &[f64]) -> Vec<f64> {
    if p.is_empty() || r.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0.0; p.len() + r.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in r.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// `p - r`, padding the shorter with zeros.
pub fn sub(p: &[f64], r: &[f64]) -> Vec<f64> {
    let n = p.len().max(r.len());
    (0..n)
        .map(|i| p.get(i).copied().unwrap_or(0.0) - r.get(i).copied().unwrap_or(0.0))
        .collect()
}

/// `p(1)`, i.e. the sum of the coefficients (the DC value of `p(q^-1)`).
pub fn at_one(p: &[f64]) -> f64 {
    p.iter().sum()
}

/// `p` evaluated at `q^-1 = w`.
pub fn eval(p: &[f64], w: Complex<f64>) -> Complex<f64> {
    // Horner in w.
    p.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, c| acc * w + c)
}

/// The first `n` impulse-response coefficients of `num / den` (`den[0] = 1`).
pub fn impulse(num: &[f64], den: &[f64], n: usize) -> Vec<f64> {
    let mut x = vec![0.0; n];
    if let Some(first) = x.first_mut() {
        *first = 1.0;
    }
    filter(num, den, &x)
}

/// `y = num/den x` with zero initial conditions; `den` is monic (`den[0] = 1`).
/// Direct form: `y(t) = sum_j num_j x(t-j) - sum_{j>=1} den_j y(t-j)`.
pub fn filter(num: &[f64], den: &[f64], x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; x.len()];
    for t in 0..x.len() {
        let mut acc = 0.0;
        for (j, c) in num.iter().enumerate().take(t + 1) {
            acc += c * x[t - j];
        }
        for (j, c) in den.iter().enumerate().skip(1).take(t) {
            acc -= c * y[t - j];
        }
        y[t] = acc;
    }
    y
}

/// Roots in `z` of `p(q^-1)` multiplied through by `z^n`, i.e. of
/// `p0 z^n + p1 z^(n-1) + ... + pn`, from the eigenvalues of the companion matrix.
/// Leading zero coefficients (roots at infinity) are dropped. `None` if the eigenvalue
/// iteration does not converge or the coefficients are not finite.
pub fn roots(p: &[f64]) -> Option<Vec<Complex<f64>>> {
    if p.iter().any(|c| !c.is_finite()) {
        return None;
    }
    let start = p.iter().position(|c| *c != 0.0)?;
    let p = &p[start..];
    let n = p.len() - 1;
    if n == 0 {
        return Some(Vec::new());
    }
    let lead = p[0];
    let mut m = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        m[(0, j)] = -p[j + 1] / lead;
    }
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    // A bounded iteration count so a pathological polynomial yields None, not a hang.
    let schur = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 10_000 * n.max(1))?;
    let mut r: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    r.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Some(r)
}

/// MATLAB-like `%.4g` formatting of a coefficient.
pub fn fmt_g4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-5..4).contains(&e) {
        let s = format!("{x:.3e}");
        // Trim mantissa zeros: 1.500e-6 -> 1.5e-6.
        return match s.split_once('e') {
            Some((m, ex)) if m.contains('.') => {
                format!("{}e{ex}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        };
    }
    let decimals = (3 - e).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `1 - 1.274 q^-1 + 0.3935 q^-2`: exact zero coefficients are skipped (B's delay zeros).
pub fn format_q(p: &[f64]) -> String {
    let mut out = String::new();
    for (j, &c) in p.iter().enumerate() {
        if c == 0.0 {
            continue;
        }
        let mag = fmt_g4(c.abs());
        let term = if j == 0 { mag } else { format!("{mag} q^-{j}") };
        if out.is_empty() {
            if c < 0.0 {
                out.push('-');
            }
            out.push_str(&term);
        } else {
            out.push_str(if c < 0.0 { " - " } else { " + " });
            out.push_str(&term);
        }
    }
    if out.is_empty() {
        out.push('0');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_a_product_of_first_order_factors() {
        let a = mul(&[1.0, -0.5], &[1.0, -0.8]);
        let r = roots(&a).unwrap_or_default();
        assert_eq!(r.len(), 2);
        assert!((r[0].re - 0.5).abs() < 1e-12 && r[0].im.abs() < 1e-12);
        assert!((r[1].re - 0.8).abs() < 1e-12 && r[1].im.abs() < 1e-12);
        // Complex pair: 1 - 2 r cos(w) q^-1 + r^2 q^-2.
        let r = roots(&[1.0, -2.0 * 0.9 * 0.3f64.cos(), 0.81]).unwrap_or_default();
        assert!((r[0].norm() - 0.9).abs() < 1e-12 && (r[0].arg().abs() - 0.3).abs() < 1e-12);
        // Leading zeros (delay) are not roots; trailing zeros are roots at the origin.
        assert_eq!(roots(&[0.0, 0.0, 2.0, 1.0]).unwrap_or_default().len(), 1);
        assert!(roots(&[1.0, f64::NAN]).is_none());
    }

    #[test]
    fn filter_matches_the_recursion_and_formatting_is_matlab_like() {
        let y = filter(&[0.0, 1.0], &[1.0, -0.5], &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(y, vec![0.0, 1.0, 0.5, 0.25]);
        assert_eq!(fmt_g4(0.0666), "0.0666");
        assert_eq!(fmt_g4(0.0444819), "0.04448");
        assert_eq!(fmt_g4(2.18649), "2.186");
        assert_eq!(fmt_g4(12340.0), "1.234e4");
        assert_eq!(
            format_q(&[1.0, -2.186, 1.586]),
            "1 - 2.186 q^-1 + 1.586 q^-2"
        );
        assert_eq!(
            format_q(&[0.0, 0.0, 0.0, 0.0666, 0.04448]),
            "0.0666 q^-3 + 0.04448 q^-4"
        );
        assert_eq!(format_q(&[0.0, -0.5]), "-0.5 q^-1");
    }
}
