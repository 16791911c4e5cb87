//! Poles, zeros, static gains and frequency responses of a [`PolyModel`] (the shared
//! computations are in [`crate::linsys::analysis`]).

use nalgebra::Complex;

use super::PolyModel;
use crate::error::Result;
use crate::linsys::{analysis, poly};

impl PolyModel {
    /// Poles per input: roots of `A F_i` (of A alone for a time-series model).
    pub fn poles(&self) -> Result<Vec<Vec<Complex<f64>>>> {
        let p = self.parts();
        let dens: Vec<Vec<f64>> = if self.n_inputs() == 0 {
            vec![p.a.clone()]
        } else {
            p.f.iter().map(|f| poly::mul(&p.a, f)).collect()
        };
        analysis::poles(&dens).map_err(|e| self.err(e.message()))
    }

    /// Zeros per input: roots of `B_i` without its delay.
    pub fn zeros(&self) -> Result<Vec<Vec<Complex<f64>>>> {
        analysis::zeros(self.b(), self.nk()).map_err(|e| self.err(e.message()))
    }

    /// Static gain `B_i(1) / (A(1) F_i(1))` of one input; infinite for an integrator.
    pub fn dc_gain(&self, input: usize) -> Option<f64> {
        let b = self.b().get(input)?;
        let f = self.f().get(input)?;
        Some(analysis::dc_gain(b, &[self.a(), f]))
    }

    /// `G_i(e^{i omega Ts})` at angular frequencies `omegas` in rad/s, as
    /// `(magnitude, phase in rad)`; the phase is unwrapped along `omegas`.
    pub fn frequency_response(&self, input: usize, omegas: &[f64]) -> Result<Vec<(f64, f64)>> {
        let (b, f) = match (self.parts.b.get(input), self.parts.f.get(input)) {
            (Some(b), Some(f)) => (b, f),
            _ => {
                return Err(self.err(format!(
                    "input index {input} out of range (model has {} inputs)",
                    self.n_inputs()
                )))
            }
        };
        let ts = self.parts.sample_time_secs;
        let mut out: Vec<(f64, f64)> = Vec::with_capacity(omegas.len());
        let mut prev: Option<f64> = None;
        for w in omegas {
            let q_inv = Complex::from_polar(1.0, -w * ts);
            let g =
                poly::eval(b, q_inv) / (poly::eval(&self.parts.a, q_inv) * poly::eval(f, q_inv));
            let mut ph = g.arg();
            if let Some(p) = prev {
                let tau = std::f64::consts::TAU;
                ph -= tau * ((ph - p) / tau).round();
            }
            prev = Some(ph);
            out.push((g.norm(), ph));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_zeros_and_dc_frequency_response() {
        let a = poly::mul(&[1.0, -0.5], &[1.0, -0.8]);
        let m = PolyModel::arx(a, vec![vec![0.0, 0.0, 1.0, -0.3]], vec![2], 0.05).unwrap();
        let p = m.poles().unwrap();
        assert!((p[0][0].re - 0.5).abs() < 1e-12 && (p[0][1].re - 0.8).abs() < 1e-12);
        let z = m.zeros().unwrap();
        assert_eq!(z[0].len(), 1);
        assert!((z[0][0].re - 0.3).abs() < 1e-12 && z[0][0].im.abs() < 1e-12);
        let dc = m.dc_gain(0).unwrap();
        assert!((dc - 0.7 / (0.5 * 0.2)).abs() < 1e-12);
        let fr = m.frequency_response(0, &[0.0, 1.0, 10.0]).unwrap();
        assert!((fr[0].0 - dc).abs() < 1e-12 && fr[0].1.abs() < 1e-12);
        assert!(fr[2].1 < 0.0, "a low-pass with delay lags");
        assert!(m.frequency_response(1, &[0.0]).is_err());
        let s = m.step_response(400);
        assert!((s[0][399] - dc).abs() < 1e-9);
    }
}
