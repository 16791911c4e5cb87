//! Piecewise-constant-curvature kinematics of one section (Webster & Jones 2010): bending
//! angle theta, bending-plane direction phi and arc length L, with the base frame's z along
//! the section at rest.

use nalgebra::{Rotation3, Vector3};

/// Below this bending angle phi is undefined and the arc formulas use their limits [rad].
pub const STRAIGHT_RAD: f64 = 1e-9;

/// Constant-curvature parameters of a section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pcc {
    /// Bending angle [rad], >= 0.
    pub theta: f64,
    /// Direction of the bending plane from the base x axis [rad].
    pub phi: f64,
    /// Arc length [m].
    pub length: f64,
}

impl Pcc {
    /// Curvature [1/m].
    pub fn curvature(&self) -> f64 {
        self.theta / self.length
    }

    /// Tip rotation and position relative to the base: R = Rz(phi) Ry(theta) Rz(-phi),
    /// p = (L / theta) ((1 - cos theta) cos phi, (1 - cos theta) sin phi, sin theta).
    pub fn tip(&self) -> (Rotation3<f64>, Vector3<f64>) {
        let z = Vector3::z_axis();
        let y = Vector3::y_axis();
        let r = Rotation3::from_axis_angle(&z, self.phi)
            * Rotation3::from_axis_angle(&y, self.theta)
            * Rotation3::from_axis_angle(&z, -self.phi);
        (r, self.point_at(1.0))
    }

    /// Point at fraction `s` (0..1) of the arc.
    pub fn point_at(&self, s: f64) -> Vector3<f64> {
        let a = self.theta * s;
        let l = self.length * s;
        // (1 - cos a)/a and sin(a)/a, with their limits at a -> 0.
        let (radial, axial) = if a.abs() < 1e-6 {
            (l * a / 2.0, l * (1.0 - a * a / 6.0))
        } else {
            (l * (1.0 - a.cos()) / a, l * a.sin() / a)
        };
        Vector3::new(radial * self.phi.cos(), radial * self.phi.sin(), axial)
    }

    /// Recover the parameters from a tip pose: theta and phi from the rotation, the arc length
    /// from the chord (|p| = 2 L sin(theta/2) / theta). Returns phi = NaN when straight.
    pub fn from_tip(r: &Rotation3<f64>, p: &Vector3<f64>) -> Self {
        let (theta, phi) = angles_from_rotation(r);
        Self {
            theta,
            phi,
            length: arc_length(theta, p.norm()),
        }
    }
}

/// theta = atan2(sqrt(R13^2 + R23^2), R33), phi = atan2(R23, R13); phi is NaN when straight.
pub fn angles_from_rotation(r: &Rotation3<f64>) -> (f64, f64) {
    let m = r.matrix();
    let (r13, r23, r33) = (m[(0, 2)], m[(1, 2)], m[(2, 2)]);
    let s = r13.hypot(r23);
    let theta = s.atan2(r33);
    let phi = if theta < STRAIGHT_RAD {
        f64::NAN
    } else {
        r23.atan2(r13)
    };
    (theta, phi)
}

/// From the tip position alone: phi = atan2(y, x), theta = 2 atan2(sqrt(x^2 + y^2), z).
pub fn angles_from_position(p: &Vector3<f64>) -> (f64, f64) {
    let radial = p.x.hypot(p.y);
    let theta = 2.0 * radial.atan2(p.z);
    let phi = if theta < STRAIGHT_RAD {
        f64::NAN
    } else {
        p.y.atan2(p.x)
    };
    (theta, phi)
}

/// Arc length of a constant-curvature arc of bending `theta` and chord `chord`.
pub fn arc_length(theta: f64, chord: f64) -> f64 {
    if theta < 1e-6 {
        chord * (1.0 + theta * theta / 24.0)
    } else {
        chord * theta / (2.0 * (theta / 2.0).sin())
    }
}

/// Makes phi a usable signal: holds the last defined value while the section is straight
/// (phi is undefined there, so readouts never carry NaN; it starts at 0), and unwraps it, so
/// a bend turning through +-pi reads as continuous (phi may then leave (-pi, pi]).
#[derive(Clone, Copy, Debug, Default)]
pub struct PhiHold {
    last: Option<f64>,
}

impl PhiHold {
    pub fn update(&mut self, phi: f64) -> f64 {
        use std::f64::consts::TAU;
        if phi.is_finite() {
            let unwrapped = match self.last {
                Some(last) => phi + TAU * ((last - phi) / TAU).round(),
                None => phi,
            };
            self.last = Some(unwrapped);
        }
        self.last.unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn forward_and_inverse_round_trip() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..10_000 {
            let pcc = Pcc {
                theta: rng.random_range(1e-4..3.0),
                phi: rng.random_range(-3.1..3.1),
                length: rng.random_range(0.01..1.0),
            };
            let (r, p) = pcc.tip();
            let back = Pcc::from_tip(&r, &p);
            assert!((back.theta - pcc.theta).abs() < 1e-9, "{pcc:?} -> {back:?}");
            assert!((back.phi - pcc.phi).abs() < 1e-9, "{pcc:?} -> {back:?}");
            assert!(
                (back.length - pcc.length).abs() < 1e-9 * pcc.length.max(1.0),
                "{pcc:?} -> {back:?}"
            );
            let (tp, pp) = angles_from_position(&p);
            assert!((tp - pcc.theta).abs() < 1e-9 && (pp - pcc.phi).abs() < 1e-9);
        }
    }

    #[test]
    fn straight_section_has_undefined_phi_and_full_length() {
        let pcc = Pcc {
            theta: 0.0,
            phi: 0.3,
            length: 0.2,
        };
        let (r, p) = pcc.tip();
        let back = Pcc::from_tip(&r, &p);
        assert!(back.theta.abs() < 1e-12 && back.phi.is_nan() && (back.length - 0.2).abs() < 1e-12);
        let mut hold = PhiHold::default();
        assert_eq!(hold.update(f64::NAN), 0.0);
        assert_eq!(hold.update(0.5), 0.5);
        assert_eq!(hold.update(f64::NAN), 0.5);
        // Through +-pi the readout stays continuous.
        hold.update(3.1);
        assert!((hold.update(-3.1) - (2.0 * std::f64::consts::PI - 3.1)).abs() < 1e-12);
    }
}
