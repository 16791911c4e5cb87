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

/// How many noise scales of theta a camera's bend must exceed before its phi counts as
/// defined. On a straight section a noisy tag tilts by the x-y part of its orientation-noise
/// rotation vector, so the measured theta is Rayleigh distributed with the per-axis noise
/// sigma as scale: P(theta > k sigma) = exp(-k^2 / 2). At k = 5 that is 3.7e-6 per frame,
/// one spurious direction in about 3 hours of a 25 Hz camera; below it phi would be the
/// direction of the noise, anywhere in (-pi, pi].
pub const PHI_NOISE_MULTIPLE: f64 = 5.0;

/// Bending angle below which a camera readout's phi is undefined [rad]: `PHI_NOISE_MULTIPLE`
/// times theta's noise scale on a straight section, `orientation_noise_rad * sqrt(noisy_tags)`
/// for a readout relative between `noisy_tags` independently noisy tags (1: a tag against
/// the noise-free base; 2: between two tags). Never below `STRAIGHT_RAD`.
pub fn phi_undefined_below_rad(orientation_noise_rad: f64, noisy_tags: usize) -> f64 {
    (PHI_NOISE_MULTIPLE * orientation_noise_rad * (noisy_tags as f64).sqrt()).max(STRAIGHT_RAD)
}

/// Makes phi a usable signal: treats it as undefined while theta is below a threshold (the
/// section is straight, or bent less than the camera's noise), holds the last defined value
/// there (readouts never carry NaN; it starts at 0), and unwraps it, so a bend turning through
/// +-pi reads as continuous (phi may then leave (-pi, pi]).
#[derive(Clone, Copy, Debug)]
pub struct PhiHold {
    last: Option<f64>,
    undefined_below_rad: f64,
}

impl Default for PhiHold {
    /// Undefined only where the geometry leaves it undefined (`STRAIGHT_RAD`): for noise-free
    /// readouts.
    fn default() -> Self {
        Self::new(STRAIGHT_RAD)
    }
}

impl PhiHold {
    /// A hold that treats phi as undefined while theta < `undefined_below_rad` [rad].
    pub fn new(undefined_below_rad: f64) -> Self {
        Self {
            last: None,
            undefined_below_rad,
        }
    }

    /// The threshold on theta below which phi is held [rad].
    pub fn undefined_below_rad(&self) -> f64 {
        self.undefined_below_rad
    }

    /// The readout of `phi` [rad] at bending angle `theta` [rad].
    pub fn update(&mut self, theta: f64, phi: f64) -> f64 {
        use std::f64::consts::TAU;
        if phi.is_finite() && theta >= self.undefined_below_rad {
            let unwrapped = match self.last {
                Some(last) => phi + TAU * ((last - phi) / TAU).round(),
                None => phi,
            };
            self.last = Some(unwrapped);
        }
        self.last.unwrap_or(0.0)
    }

    /// How the readout treats an undefined phi, for a dataset's column metadata; `theta` names
    /// the bending angle it is gated on and `why` says where the threshold comes from.
    pub fn note(&self, theta: &str, why: &str) -> String {
        format!(
            "undefined while {theta} < {:.3e} rad ({why}): the last defined value is held, 0 before \
             any; unwrapped, so it may leave (-pi, pi]",
            self.undefined_below_rad
        )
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
        assert_eq!(hold.update(0.0, f64::NAN), 0.0);
        assert_eq!(hold.update(0.1, 0.5), 0.5);
        assert_eq!(hold.update(0.0, f64::NAN), 0.5);
        // Through +-pi the readout stays continuous.
        hold.update(0.1, 3.1);
        assert!((hold.update(0.1, -3.1) - (2.0 * std::f64::consts::PI - 3.1)).abs() < 1e-12);
        // Below the threshold a finite phi is noise: held.
        let mut gated = PhiHold::new(0.02);
        assert_eq!(gated.update(0.019, 2.0), 0.0);
        assert_eq!(gated.update(0.021, 0.4), 0.4);
        assert_eq!(gated.update(0.01, -2.5), 0.4);
        assert!(gated
            .note("theta", "why")
            .contains("theta < 2.000e-2 rad (why)"));
    }

    /// The straight-section theta of a tag with per-axis orientation noise sigma is Rayleigh
    /// with scale sigma (sigma sqrt(2) between two noisy tags): the threshold's tail
    /// probability exp(-k^2 / 2) holds.
    #[test]
    fn straight_section_theta_noise_is_rayleigh_with_the_orientation_noise_as_scale() {
        use nalgebra::UnitQuaternion;
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let sigma = 0.005;
        let n = 200_000;
        let draw = |rng: &mut rand_chacha::ChaCha8Rng| {
            let w: [f64; 3] = std::array::from_fn(|_| StandardNormal.sample(rng));
            UnitQuaternion::from_scaled_axis(Vector3::from(w) * sigma).to_rotation_matrix()
        };
        for tags in [1, 2] {
            let (mut above_2, mut above_k, mut sum_sq) = (0usize, 0usize, 0.0);
            for _ in 0..n {
                let r = if tags == 1 {
                    draw(&mut rng)
                } else {
                    draw(&mut rng).transpose() * draw(&mut rng)
                };
                let (theta, _) = angles_from_rotation(&r);
                let scale = sigma * (tags as f64).sqrt();
                sum_sq += theta * theta;
                above_2 += usize::from(theta > 2.0 * scale);
                above_k += usize::from(theta > phi_undefined_below_rad(sigma, tags));
            }
            // Rayleigh: E[theta^2] = 2 scale^2, P(theta > 2 scale) = exp(-2) = 0.1353.
            let scale = sigma * (tags as f64).sqrt();
            let ms = sum_sq / n as f64 / (2.0 * scale * scale);
            let p2 = above_2 as f64 / n as f64;
            println!("{tags} noisy tag(s): E[theta^2] / 2 scale^2 = {ms:.4}, P(> 2 scale) = {p2:.4}, above the phi threshold {above_k} of {n}");
            assert!((ms - 1.0).abs() < 0.01, "{ms}");
            assert!((p2 - (-2.0f64).exp()).abs() < 0.003, "{p2}");
            // Expected 0.7 of 200000 at k = 5.
            assert!(above_k <= 5, "{above_k}");
        }
        assert_eq!(phi_undefined_below_rad(0.0, 1), STRAIGHT_RAD);
        assert!((phi_undefined_below_rad(0.005, 1) - 0.025).abs() < 1e-15);
    }
}
