//! Polynomials in the backward shift `q^-1`, stored as coefficient vectors
//! `p[0] + p[1] q^-1 + ... + p[n] q^-n` (MATLAB's row-vector convention), and the few
//! operations models need: products, evaluation on the unit circle, impulse responses and
//! MATLAB-like printing. Filtering is [`super::BfFilter`], roots are in [`super::analysis`].

use nalgebra::Complex;

use super::BfFilter;

/// `p * r` (convolution of coefficient vectors).
pub fn mul(p: &[f64], r: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    mul_into(p, r, &mut out);
    out
}

/// [`mul`] into a reused buffer (cleared first); empty if either factor is empty.
pub fn mul_into(p: &[f64], r: &[f64], out: &mut Vec<f64>) {
    out.clear();
    if p.is_empty() || r.is_empty() {
        return;
    }
    out.resize(p.len() + r.len() - 1, 0.0);
    for (i, a) in p.iter().enumerate() {
        for (j, b) in r.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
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
    BfFilter::filter(num, den, &x)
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
    fn impulse_products_and_matlab_like_formatting() {
        assert_eq!(
            impulse(&[0.0, 1.0], &[1.0, -0.5], 4),
            vec![0.0, 1.0, 0.5, 0.25]
        );
        assert_eq!(mul(&[1.0, -0.5], &[1.0, 2.0]), vec![1.0, 1.5, -1.0]);
        assert_eq!(sub(&[1.0, 2.0], &[0.5]), vec![0.5, 2.0]);
        assert_eq!(at_one(&[1.0, -0.5, 0.25]), 0.75);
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
