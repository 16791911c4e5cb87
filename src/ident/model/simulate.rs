//! Simulation and k-step prediction of a [`PolyModel`], and its step and impulse responses.

use super::{is_one, Initial, PolyModel};
use crate::error::Result;
use crate::linsys::{poly, BfFilter};

impl PolyModel {
    /// Samples a free run needs from the past before the ARX recursion is fully defined:
    /// `max(na, max_i(len(B_i) - 1))`.
    pub fn simulation_lag(&self) -> usize {
        let b = self
            .parts
            .b
            .iter()
            .map(|b| b.len().saturating_sub(1))
            .max()
            .unwrap_or(0);
        self.orders().na.max(b)
    }

    /// Noise-free output `y = sum_i B_i/(A F_i) u_i` (a free run, no measured outputs used
    /// except for `Initial::PastData`'s first `simulation_lag()` samples).
    pub fn simulate(&self, u: &[Vec<f64>], initial: Initial<'_>) -> Result<Vec<f64>> {
        let n = self.check_inputs(u, None)?;
        match initial {
            Initial::Zero => {
                let mut y = vec![0.0; n];
                for (i, ui) in u.iter().enumerate() {
                    let den = poly::mul(&self.parts.a, &self.parts.f[i]);
                    for (acc, v) in y
                        .iter_mut()
                        .zip(BfFilter::filter(&self.parts.b[i], &den, ui))
                    {
                        *acc += v;
                    }
                }
                Ok(y)
            }
            Initial::PastData(measured) => {
                if !self.parts.f.iter().all(|f| is_one(f)) {
                    return Err(self.err(
                        "past-data initial conditions for simulation need F = 1 (one common \
                         denominator A); simulate with Initial::Zero",
                    ));
                }
                if measured.len() != n {
                    return Err(self.err(format!(
                        "measured output has {} samples, inputs have {n}; give equally long signals",
                        measured.len()
                    )));
                }
                let n0 = self.simulation_lag().min(n);
                let mut y = measured[..n0].to_vec();
                y.resize(n, 0.0);
                let a = &self.parts.a;
                for t in n0..n {
                    let mut acc = 0.0;
                    for (bi, ui) in self.parts.b.iter().zip(u) {
                        for (j, c) in bi.iter().enumerate() {
                            acc += c * ui[t - j];
                        }
                    }
                    for (j, c) in a.iter().enumerate().skip(1) {
                        acc -= c * y[t - j];
                    }
                    y[t] = acc;
                }
                Ok(y)
            }
        }
    }

    /// The k-step predictor polynomials `(N_y, C, [N_u_i], [C F_i])` of
    /// `yhat(t|t-k) = N_y/C y + sum_i N_u_i/(C F_i) u_i`, where with `H = C/(A D)` and
    /// `Hbar_k` its first k impulse-response terms: `N_y = C - Hbar_k A D` (first k
    /// coefficients exactly zero, so only `y(t-k)` and older are used) and
    /// `N_u_i = Hbar_k D B_i`. This is `W_k G u + (1 - W_k) y` with `W_k = Hbar_k H^-1`
    /// (Ljung, eq. 3.31), valid for every structure of the family.
    fn predictor(&self, k: usize) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let p = &self.parts;
        let ad = poly::mul(&p.a, &p.d);
        let hbar = poly::impulse(&p.c, &ad, k);
        let mut ny = poly::sub(&p.c, &poly::mul(&hbar, &ad));
        for c in ny.iter_mut().take(k) {
            *c = 0.0;
        }
        let hd = poly::mul(&hbar, &p.d);
        let nu = p.b.iter().map(|b| poly::mul(&hd, b)).collect();
        let den_u = p.f.iter().map(|f| poly::mul(&p.c, f)).collect();
        (ny, nu, den_u)
    }

    /// Samples after which the k-step predictor no longer reaches before the data: the
    /// largest degree of its polynomials. When C = F = 1 (ARX, FIR, ARARX) the predictor is
    /// FIR in the data and is exact from this sample on; otherwise transients of the
    /// zero pre-sample state decay with the roots of C and F.
    pub fn prediction_lag(&self, k: usize) -> usize {
        let (ny, nu, den_u) = self.predictor(k.max(1));
        let deg = |p: &[f64]| p.len().saturating_sub(1);
        nu.iter()
            .chain(&den_u)
            .map(|p| deg(p))
            .chain([deg(&ny), deg(&self.parts.c)])
            .max()
            .unwrap_or(0)
    }

    /// k-step-ahead prediction `yhat(t | t-k)` from measured `y` and `u` (k >= 1; k = 1 is the
    /// one-step predictor, for ARX/FIR exactly the regression `yhat = phi^T theta`).
    /// Signals before the first sample are taken as zero.
    pub fn predict(&self, y: &[f64], u: &[Vec<f64>], k: usize) -> Result<Vec<f64>> {
        if k == 0 {
            return Err(self.err("prediction horizon k must be at least 1 (k = 1: one step ahead)"));
        }
        let n = self.check_inputs(u, Some(y.len()))?;
        let (ny, nu, den_u) = self.predictor(k);
        let mut out = BfFilter::filter(&ny, &self.parts.c, y);
        for ((num, den), ui) in nu.iter().zip(&den_u).zip(u) {
            for (acc, v) in out.iter_mut().zip(BfFilter::filter(num, den, ui)) {
                *acc += v;
            }
        }
        out.truncate(n);
        Ok(out)
    }

    fn response(&self, x: &[f64]) -> Vec<Vec<f64>> {
        (0..self.n_inputs())
            .map(|i| {
                BfFilter::filter(
                    &self.parts.b[i],
                    &poly::mul(&self.parts.a, &self.parts.f[i]),
                    x,
                )
            })
            .collect()
    }

    /// First `n` samples of the unit-step response of each input's `B_i/(A F_i)`.
    pub fn step_response(&self, n: usize) -> Vec<Vec<f64>> {
        self.response(&vec![1.0; n])
    }

    /// First `n` samples of the unit-pulse response of each input's `B_i/(A F_i)`.
    pub fn impulse_response(&self, n: usize) -> Vec<Vec<f64>> {
        let mut x = vec![0.0; n];
        if let Some(v) = x.first_mut() {
            *v = 1.0;
        }
        self.response(&x)
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::ident::model::PolyParts;
    use crate::ident::structure::Structure;

    pub(in crate::ident::model) fn first_order() -> PolyModel {
        // y(t) - 0.7 y(t-1) = 0.5 u(t-1)
        PolyModel::arx(vec![1.0, -0.7], vec![vec![0.0, 0.5]], vec![1], 0.1).unwrap()
    }

    #[test]
    fn simulate_first_order_matches_closed_form_step() {
        let m = first_order();
        let y = m.simulate(&[vec![1.0; 30]], Initial::Zero).unwrap();
        for (t, yt) in y.iter().enumerate() {
            // y(t) = 0.5 (1 - 0.7^t) / 0.3 for a unit step applied at t = 0, delay 1.
            let exact = 0.5 * (1.0 - 0.7f64.powi(t as i32)) / 0.3;
            assert!((yt - exact).abs() < 1e-12, "t={t}: {yt} vs {exact}");
        }
        let s = m.step_response(200);
        assert!((s[0][199] - m.dc_gain(0).unwrap()).abs() < 1e-12);
        assert!((m.dc_gain(0).unwrap() - 0.5 / 0.3).abs() < 1e-12);
        let h = m.impulse_response(5);
        assert_eq!(h[0][0], 0.0);
        assert!((h[0][3] - 0.5 * 0.49).abs() < 1e-15);
    }

    /// For any structure, `y - yhat(t|t-k) = Hbar_k e` when `y = G u + H e` from rest: the
    /// one-step errors are the innovations, the k-step errors their first k-term MA.
    #[test]
    fn general_predictor_errors_are_the_innovations_for_armax_and_bj() {
        let n = 200;
        let u: Vec<f64> = (0..n).map(|t| ((t * 7919) % 11) as f64 - 5.0).collect();
        let e: Vec<f64> = (0..n)
            .map(|t| ((t * 104729) % 7) as f64 * 0.1 - 0.3)
            .collect();
        let armax = PolyParts {
            structure: Structure::Armax,
            c: vec![1.0, 0.5, 0.2],
            ..PolyParts::arx(
                vec![1.0, -1.3, 0.6],
                vec![vec![0.0, 1.0, 0.5]],
                vec![1],
                1.0,
            )
        };
        let bj = PolyParts {
            structure: Structure::Bj,
            c: vec![1.0, 0.4],
            d: vec![1.0, -0.7],
            f: vec![vec![1.0, -0.9, 0.2]],
            ..PolyParts::arx(vec![1.0], vec![vec![0.0, 0.0, 1.0]], vec![2], 1.0)
        };
        for parts in [armax, bj] {
            let m = PolyModel::new(parts).unwrap();
            let ad = poly::mul(m.a(), m.d());
            let mut y = m.simulate(std::slice::from_ref(&u), Initial::Zero).unwrap();
            for (yt, v) in y.iter_mut().zip(BfFilter::filter(m.c(), &ad, &e)) {
                *yt += v;
            }
            for k in [1, 3] {
                let p = m.predict(&y, std::slice::from_ref(&u), k).unwrap();
                let hbar = poly::impulse(m.c(), &ad, k);
                let expected = BfFilter::filter(&hbar, &[1.0], &e);
                for t in 0..n {
                    assert!(
                        (y[t] - p[t] - expected[t]).abs() < 1e-9,
                        "{} k={k} t={t}",
                        m.label()
                    );
                }
            }
        }
    }

    #[test]
    fn predictor_k_steps_matches_iterating_the_arx_model() {
        let m = PolyModel::arx(
            vec![1.0, -1.2, 0.5],
            vec![vec![0.0, 1.0, 0.4]],
            vec![1],
            1.0,
        )
        .unwrap();
        let n = 60;
        let u: Vec<f64> = (0..n).map(|t| ((t * 7919) % 13) as f64 - 6.0).collect();
        let y: Vec<f64> = (0..n).map(|t| ((t * 104729) % 17) as f64 * 0.1).collect();
        // One step: the regression.
        let p1 = m.predict(&y, std::slice::from_ref(&u), 1).unwrap();
        for t in 2..n {
            let r = 1.2 * y[t - 1] - 0.5 * y[t - 2] + u[t - 1] + 0.4 * u[t - 2];
            assert!((p1[t] - r).abs() < 1e-12);
        }
        // k steps: iterate the noise-free recursion from measured data up to t-k.
        let k = 3;
        let pk = m.predict(&y, std::slice::from_ref(&u), k).unwrap();
        for t in 10..n {
            let mut z = y.clone();
            for s in (t - k + 1)..=t {
                z[s] = 1.2 * z[s - 1] - 0.5 * z[s - 2] + u[s - 1] + 0.4 * u[s - 2];
            }
            assert!((pk[t] - z[t]).abs() < 1e-10, "t={t}");
        }
        assert!(m.predict(&y, std::slice::from_ref(&u), 0).is_err());
        // Past-data simulation reproduces a noise-free record exactly.
        let sim = m.simulate(std::slice::from_ref(&u), Initial::Zero).unwrap();
        let again = m.simulate(&[u], Initial::PastData(&sim)).unwrap();
        assert!(sim.iter().zip(&again).all(|(a, b)| (a - b).abs() < 1e-9));
    }
}
