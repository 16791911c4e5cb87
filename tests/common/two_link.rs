//! Closed-form planar two-link dynamics `M(q) qdd + C(q, qd) qd = tau`, with parameters taken
//! from the URDF (not from Rapier): link 1 alone, and link 2 lumped with every distal link at
//! its locked zero position (composite mass, planar centre of mass, inertia about z).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly
#![allow(dead_code)]

use plantbench::robot::RobotModel;

/// Planar parameters: masses [kg], COM offsets in the link frame [m], z inertia about the COM
/// [kg m^2], and the elbow position in the link 1 frame [m].
#[derive(Clone, Debug)]
pub struct TwoLink {
    pub m1: f64,
    pub c1: [f64; 2],
    pub i1: f64,
    pub m2: f64,
    pub c2: [f64; 2],
    pub i2: f64,
    pub a: [f64; 2],
}

impl TwoLink {
    /// From a SCARA-like model: joints 1 and 2 are the first two joints, links after joint 2 lumped.
    pub fn from_model(model: &RobotModel) -> Self {
        let poses = model.forward_kinematics(&vec![0.0; model.joints.len()]);
        let j1 = &model.joints[0];
        let j2 = &model.joints[1];
        let l1 = &model.links[j1.child];
        let c1 = l1.inertial.com_m;
        // Every link downstream of joint 2 (everything except base and link 1).
        let frame2 = poses[j2.child];
        let distal: Vec<usize> = (0..model.links.len())
            .filter(|&i| i != model.root && i != j1.child)
            .collect();
        let m2: f64 = distal
            .iter()
            .map(|&i| model.links[i].inertial.mass_kg)
            .sum();
        let mut com = nalgebra::Vector3::zeros();
        for &i in &distal {
            let l = &model.links[i];
            let p = frame2.inverse() * poses[i] * nalgebra::Point3::from(l.inertial.com_m);
            com += p.coords * l.inertial.mass_kg;
        }
        com /= m2;
        let mut i2 = 0.0;
        for &i in &distal {
            let l = &model.links[i];
            let rel = frame2.inverse() * poses[i];
            let r = rel.rotation.to_rotation_matrix();
            let ic = r.matrix() * l.inertial.inertia_kg_m2 * r.matrix().transpose();
            let p = rel * nalgebra::Point3::from(l.inertial.com_m);
            let (dx, dy) = (p.x - com.x, p.y - com.y);
            i2 += ic[(2, 2)] + l.inertial.mass_kg * (dx * dx + dy * dy);
        }
        let a = j2.origin.translation.vector;
        Self {
            m1: l1.inertial.mass_kg,
            c1: [c1.x, c1.y],
            i1: l1.inertial.inertia_kg_m2[(2, 2)],
            m2,
            c2: [com.x, com.y],
            i2,
            a: [a.x, a.y],
        }
    }

    /// h(q2) = a . R(q2) c2 and its derivative.
    fn h(&self, q2: f64) -> (f64, f64) {
        let (s, c) = q2.sin_cos();
        let [ax, ay] = self.a;
        let [cx, cy] = self.c2;
        let h = ax * (cx * c - cy * s) + ay * (cx * s + cy * c);
        let dh = ax * (-cx * s - cy * c) + ay * (cx * c - cy * s);
        (h, dh)
    }

    pub fn mass_matrix(&self, q2: f64) -> [[f64; 2]; 2] {
        let (h, _) = self.h(q2);
        let c1sq = self.c1[0].powi(2) + self.c1[1].powi(2);
        let c2sq = self.c2[0].powi(2) + self.c2[1].powi(2);
        let asq = self.a[0].powi(2) + self.a[1].powi(2);
        let m22 = self.i2 + self.m2 * c2sq;
        let m12 = m22 + self.m2 * h;
        let m11 = self.i1 + self.m1 * c1sq + m22 + self.m2 * (asq + 2.0 * h);
        [[m11, m12], [m12, m22]]
    }

    /// Joint accelerations for state `x = [q1, q2, qd1, qd2]` under torques `tau`.
    pub fn accel(&self, x: [f64; 4], tau: [f64; 2]) -> [f64; 2] {
        let [_, q2, w1, w2] = x;
        let m = self.mass_matrix(q2);
        let (_, dh) = self.h(q2);
        let c1 = self.m2 * dh * (2.0 * w1 * w2 + w2 * w2);
        let c2 = -self.m2 * dh * w1 * w1;
        let (b1, b2) = (tau[0] - c1, tau[1] - c2);
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [
            (m[1][1] * b1 - m[0][1] * b2) / det,
            (m[0][0] * b2 - m[1][0] * b1) / det,
        ]
    }

    /// Kinetic energy 1/2 qd' M qd [J].
    pub fn kinetic_energy(&self, x: [f64; 4]) -> f64 {
        let m = self.mass_matrix(x[1]);
        0.5 * (m[0][0] * x[2] * x[2] + 2.0 * m[0][1] * x[2] * x[3] + m[1][1] * x[3] * x[3])
    }

    /// One RK4 step of length `h` with torques from `tau(t)`.
    pub fn rk4(&self, x: [f64; 4], t: f64, h: f64, tau: &dyn Fn(f64) -> [f64; 2]) -> [f64; 4] {
        let f = |x: [f64; 4], t: f64| {
            let a = self.accel(x, tau(t));
            [x[2], x[3], a[0], a[1]]
        };
        let add = |x: [f64; 4], k: [f64; 4], s: f64| {
            [
                x[0] + s * k[0],
                x[1] + s * k[1],
                x[2] + s * k[2],
                x[3] + s * k[3],
            ]
        };
        let k1 = f(x, t);
        let k2 = f(add(x, k1, h / 2.0), t + h / 2.0);
        let k3 = f(add(x, k2, h / 2.0), t + h / 2.0);
        let k4 = f(add(x, k3, h), t + h);
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }
}
