//! Integrating outputs (a joint position driven by a voltage): fit on the differenced output
//! `dy(t) = y(t) - y(t-1)`, then put the known integrator `1 / (1 - q^-1)` back into the
//! model's denominator. Fitting the difference keeps a slow drift of the integral from
//! dominating the simulation error, and the integrator is known a priori (MATLAB: estimate
//! on `diff(y)`, or fix a pole at 1).

use super::data::IdData;
use super::hw::HwModel;
use super::model::PolyModel;
use crate::error::{Error, Result};
use crate::linsys::poly;

const INTEGRATOR: [f64; 2] = [1.0, -1.0];

/// `y(t) - y(t-1)` with `y(-1) = y(0)` (a record that starts at rest).
pub fn difference(d: &IdData) -> IdData {
    let mut out = d.clone();
    out.output = d
        .output
        .iter()
        .enumerate()
        .map(|(t, y)| if t == 0 { 0.0 } else { y - d.output[t - 1] })
        .collect();
    out
}

/// The model of `y` from a model of its difference: A (or each F_i) times `1 - q^-1`.
pub fn integrated(m: &PolyModel) -> Result<PolyModel> {
    let mut parts = m.parts().clone();
    let s = parts.structure;
    if s.uses_a() {
        parts.a = poly::mul(&parts.a, &INTEGRATOR);
    } else if s.uses_f() {
        parts.f = parts.f.iter().map(|f| poly::mul(f, &INTEGRATOR)).collect();
    } else {
        return Err(Error::ident(
            m.label(),
            format!("{s} has no A or F to carry the integrator; search arx, armax or oe"),
        ));
    }
    PolyModel::new(parts)
}

/// The same for a Hammerstein-Wiener model, whose output nonlinearity must be the identity
/// (it would act on the difference, before the integrator).
pub fn integrated_hw(m: &HwModel) -> Result<HwModel> {
    if m.output_nl != super::hw::Nonlinearity::Identity {
        return Err(Error::ident(
            m.label(),
            "an integrating output takes an identity output nonlinearity",
        ));
    }
    let mut out = m.clone();
    out.f = m.f.iter().map(|f| poly::mul(f, &INTEGRATOR)).collect();
    out.check()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrating_the_model_of_the_difference_simulates_the_sum() {
        let m = PolyModel::arx(vec![1.0, -0.5], vec![vec![0.0, 0.4]], vec![1], 0.1).expect("model");
        let u: Vec<f64> = (0..50).map(|k| ((k as f64) * 0.3).sin()).collect();
        let dy = m
            .simulate(std::slice::from_ref(&u), crate::ident::Initial::Zero)
            .expect("simulates");
        let y = integrated(&m)
            .expect("integrates")
            .simulate(&[u], crate::ident::Initial::Zero)
            .expect("simulates");
        let mut sum = 0.0;
        for (a, b) in dy.iter().zip(&y) {
            sum += a;
            assert!((sum - b).abs() < 1e-12, "{sum} vs {b}");
        }
        let d = IdData::new("y", y.clone(), vec![("u".into(), vec![0.0; 50])], 0.1);
        let back = difference(&d);
        assert!(back.output[1..]
            .iter()
            .zip(&dy[1..])
            .all(|(a, b)| (a - b).abs() < 1e-12));
    }
}
