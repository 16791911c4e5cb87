//! One physics step of the plant: cable paths and tensions, motors, the camera frame and the
//! divergence check.

use nalgebra::{Isometry3, Rotation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use rapier3d::math::Pose;

use super::geometry::v;
use super::joints::{hold_ball_springs_on_rotation, BendingJoint};
use super::{Frame, TendonPlant};
use crate::bounded::{saturate, Probability};
use crate::error::{Error, Result};
use crate::scenario::robot::tendon::TendonInput;
use crate::sim::pcc::Pcc;

impl TendonPlant {
    /// Eyelet world positions per tendon, base to tip.
    pub(super) fn eyelet_positions(&self) -> [Vec<Vector3<f64>>; 3] {
        let poses: Vec<Pose> = self
            .disks
            .iter()
            .map(|d| {
                self.world
                    .bodies
                    .get(d.body)
                    .map_or(Pose::IDENTITY, |b| *b.position())
            })
            .collect();
        [0, 1, 2].map(|i| {
            self.disks
                .iter()
                .zip(&poses)
                .map(|(d, p)| {
                    let w = p.transform_point(d.center_local + self.eyelets[i]);
                    Vector3::new(w.x as f64, w.y as f64, w.z as f64)
                })
                .collect()
        })
    }

    /// Recompute path lengths and one-sided tensions from the current pose and motor angles.
    pub(super) fn update_cables(&mut self) -> [Vec<Vector3<f64>>; 3] {
        let eyelets = self.eyelet_positions();
        let k = self.desc.file.tendons.stiffness_n_per_m;
        let r = self.desc.file.motor.pulley_radius_m;
        let base_axis = self.disk_pose(0).rotation * Vector3::z();
        for (i, points) in eyelets.iter().enumerate() {
            self.path_m[i] = path_length(points);
            let free = self.rest_path_m - r * self.motor_angle_rad[i];
            let mut tension = (k * (self.path_m[i] - free)).max(0.0);
            if let Some(f) = self.disturbances.friction.as_mut() {
                tension = f.update(
                    i,
                    points,
                    &base_axis,
                    tension,
                    self.path_m[i],
                    k,
                    self.time_secs,
                );
            }
            if (tension > 0.0) != (self.tension_n[i] > 0.0) {
                self.tension_switches[i] += 1;
            }
            self.tension_n[i] = tension;
        }
        eyelets
    }

    pub(super) fn physics_step(&mut self, u: &[f64]) {
        let dt = self.options.physics_dt_secs;
        for b in &self.bodies {
            if let Some(body) = self.world.bodies.get_mut(b.handle) {
                body.reset_forces(false);
                // add_force_at_point also adds a torque, which reset_forces keeps.
                body.reset_torques(false);
            }
        }
        let eyelets = self.update_cables();
        for (i, points) in eyelets.iter().enumerate() {
            let t = self.tension_n[i];
            if t <= 0.0 {
                continue;
            }
            // With eyelet friction each piece has its own tension; else all carry t.
            let pieces = self.disturbances.friction.as_ref().map(|f| f.segments_n(i));
            let piece = |j: usize| pieces.and_then(|p| p.get(j)).copied().unwrap_or(t);
            for k in 1..points.len() {
                let mut force = (points[k - 1] - points[k]).normalize() * piece(k - 1);
                if k + 1 < points.len() {
                    force += (points[k + 1] - points[k]).normalize() * piece(k);
                }
                if let Some(body) = self.world.bodies.get_mut(self.disks[k].body) {
                    let p = points[k];
                    body.add_force_at_point(v(force.x, force.y, force.z), v(p.x, p.y, p.z), false);
                }
            }
        }
        let m = &self.desc.file.motor;
        let ripple = self
            .disturbances
            .ripple
            .as_mut()
            .map(|r| (r.step(self.motor_angle_rad), r.servo_stiffness_nm_per_rad()));
        for i in 0..3 {
            let holding = self.tension_n[i] * m.pulley_radius_m;
            match m.input {
                TendonInput::Length => {
                    let mut target = (self.rest_path_m - u[i]) / m.pulley_radius_m;
                    // The position loop holds a disturbance torque at tau / stiffness.
                    if let Some((tau, stiffness)) = ripple {
                        target += tau[i] / stiffness;
                    }
                    // `saturate`: total where `f64::clamp` panics on a negative or NaN limit.
                    let mut w = saturate(
                        (target - self.motor_angle_rad[i]) / m.time_constant_secs,
                        m.max_speed_rad_s,
                    );
                    // A motor at its torque limit cannot wind further.
                    if w > 0.0 && holding >= m.max_torque_nm {
                        w = 0.0;
                    }
                    self.motor_speed_rad_s[i] = w;
                }
                TendonInput::Torque => {
                    let mut tau = saturate(u[i], m.max_torque_nm);
                    if let Some((ripple, _)) = ripple {
                        tau += ripple[i];
                    }
                    let w = self.motor_speed_rad_s[i];
                    let acc = (tau - holding - m.viscous_nm_s_per_rad * w) / m.inertia_kg_m2;
                    self.motor_speed_rad_s[i] = saturate(w + acc * dt, m.max_speed_rad_s);
                }
            }
            self.motor_angle_rad[i] += self.motor_speed_rad_s[i] * dt;
        }
        if self.options.bending_joint == BendingJoint::Ball {
            hold_ball_springs_on_rotation(&mut self.world, self.multibody);
        }
        self.world.step();
        self.time_secs += dt;
    }

    pub(super) fn check_finite(&self) -> Result<()> {
        let section = self.desc.section_length_m();
        let tip = self.disk_pose(self.disks.len() - 1).translation.vector;
        let speed = self
            .world
            .multibody_joints
            .get(self.multibody)
            .map_or(0.0, |(mb, _)| mb.generalized_velocity().amax() as f64);
        if !tip.iter().all(|x| x.is_finite())
            || tip.norm() > 10.0 * section
            || !speed.is_finite()
            || speed > 1e4
        {
            return Err(Error::Diverged {
                time_secs: self.time_secs,
                what: format!(
                    "the chain ran away (tip at {:.3e} m, fastest joint {speed:.3e}); the time step is likely too large \
                     for the cable stiffness (tendons.stiffness_n_per_m) or the spring stiffness",
                    tip.norm()
                ),
            });
        }
        Ok(())
    }

    /// Disk tag poses relative to the base, through the camera: noise, dropped frames.
    pub(super) fn camera_frame(&mut self) -> Frame {
        let cam = self.desc.file.camera.clone();
        if let Some(last) = &self.last_frame {
            // An out-of-range probability (unvalidated description) drops nothing.
            let drop = Probability::new(cam.drop_probability).filter(|p| p.get() > 0.0);
            if drop.is_some_and(|p| p.sample(&mut self.drop_rng)) {
                return last.clone();
            }
        }
        let base_inv = self.disk_pose(0).inverse();
        let mut frame = Vec::with_capacity(self.disks.len() - 1);
        for k in 1..self.disks.len() {
            let mut pose = base_inv * self.disk_pose(k);
            if cam.position_noise_m > 0.0 {
                let n: [f64; 3] =
                    std::array::from_fn(|_| self.noise_rng.sample::<f64, _>(StandardNormal));
                pose.translation.vector += Vector3::from(n) * cam.position_noise_m;
            }
            if cam.orientation_noise_rad > 0.0 {
                let n: [f64; 3] =
                    std::array::from_fn(|_| StandardNormal.sample(&mut self.noise_rng));
                pose.rotation =
                    UnitQuaternion::from_scaled_axis(Vector3::from(n) * cam.orientation_noise_rad)
                        * pose.rotation;
            }
            if let Some(drift) = &self.disturbances.drift {
                pose = drift.apply(&pose);
            }
            frame.push(pose);
        }
        self.last_frame = Some(frame.clone());
        frame
    }
}

pub(super) fn path_length(points: &[Vector3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

pub(super) fn pcc_of(pose: &Isometry3<f64>) -> Pcc {
    let r: Rotation3<f64> = pose.rotation.to_rotation_matrix();
    Pcc::from_tip(&r, &pose.translation.vector)
}
