//! The linear-systems core shared by identification, simulation and control: polynomials in
//! `q^-1` ([`poly`]), the one B/F recursion ([`BfFilter`]: stepped sample by sample by plants,
//! or over a whole record), lagged regressor matrices ([`regressor`]), poles, zeros and static
//! gains ([`analysis`]), and the zero-order-hold discretisation of a continuous state space
//! ([`zoh`]).

pub mod analysis;
mod filter;
pub mod poly;
pub mod regressor;
mod zoh;

pub use filter::BfFilter;
pub use zoh::zoh;

/// Arithmetic mean `sum(x) / N`, summed in order; 0 for an empty slice (so callers that treat
/// "no samples" separately need not guard a division by zero).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// Mean square `sum(x^2) / N`, summed in order; 0 for an empty slice.
pub fn mean_square(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_mean_square_of_known_values() {
        assert_eq!(mean(&[1.0, 2.0, 3.0, 6.0]), 3.0);
        assert_eq!(mean_square(&[3.0, -4.0]), 12.5);
        assert_eq!(mean(&[]), 0.0);
        assert_eq!(mean_square(&[]), 0.0);
    }
}
