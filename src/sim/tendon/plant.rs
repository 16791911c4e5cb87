//! The tendon plant as a [`Plant`] and a [`Scene`].

use nalgebra::{Isometry3, Vector3};

use super::step::pcc_of;
use super::TendonPlant;
use crate::channel::Channel;
use crate::error::Result;
use crate::plant::{check_inputs, LinkPose, Overlay, Plant, Scene, VisualShape};
use crate::scenario::robot::tendon::TendonOutput;

impl Plant for TendonPlant {
    fn name(&self) -> &str {
        &self.desc.file.name
    }

    fn inputs(&self) -> &[Channel] {
        &self.inputs
    }

    fn outputs(&self) -> &[Channel] {
        &self.outputs
    }

    fn sample_time_secs(&self) -> f64 {
        self.options.physics_dt_secs * self.substeps as f64
    }

    fn observe(&mut self) -> Vec<f64> {
        let frame = self.camera_frame();
        let tip = frame[frame.len() - 1];
        let measured = pcc_of(&tip);
        let phi = self.phi_measured.update(measured.theta, measured.phi);
        let truth = self.true_pcc();
        let phi_true = self.phi_true.update(truth.theta, truth.phi);
        let mut per_spring = Vec::with_capacity(frame.len());
        let mut prev = Isometry3::identity();
        for (i, pose) in frame.iter().enumerate() {
            let p = pcc_of(&(prev.inverse() * pose));
            per_spring.push((p.theta, self.phi_springs[i].update(p.theta, p.phi)));
            prev = *pose;
        }
        let spring =
            |i: usize, pick: fn(&(f64, f64)) -> f64| per_spring.get(i).map_or(f64::NAN, pick);
        self.output_kinds
            .iter()
            .map(|kind| match *kind {
                TendonOutput::Theta => measured.theta,
                TendonOutput::Phi => phi,
                TendonOutput::Curvature => measured.curvature(),
                TendonOutput::ArcLength => measured.length,
                TendonOutput::ThetaTrue => truth.theta,
                TendonOutput::PhiTrue => phi_true,
                TendonOutput::TipX => tip.translation.x,
                TendonOutput::TipY => tip.translation.y,
                TendonOutput::TipZ => tip.translation.z,
                TendonOutput::Length(i) => self.path_m.get(i).copied().unwrap_or(f64::NAN),
                TendonOutput::Tension(i) => self.tension_n.get(i).copied().unwrap_or(f64::NAN),
                TendonOutput::SpringTheta(i) => spring(i, |s| s.0),
                TendonOutput::SpringPhi(i) => spring(i, |s| s.1),
            })
            .collect()
    }

    fn step(&mut self, u: &[f64]) -> Result<Vec<f64>> {
        check_inputs(self, u, self.time_secs)?;
        for _ in 0..self.substeps {
            self.physics_step(u);
        }
        self.update_cables();
        self.check_finite()?;
        if let Some(drift) = self.disturbances.drift.as_mut() {
            drift.advance();
        }
        Ok(self.observe())
    }

    fn scene(&self) -> Option<&dyn Scene> {
        Some(self)
    }
}

impl Scene for TendonPlant {
    fn shapes(&self) -> Vec<VisualShape> {
        self.shapes.clone()
    }

    fn link_poses(&self) -> Vec<LinkPose> {
        self.bodies
            .iter()
            .filter_map(|b| {
                let p = self.world.bodies.get(b.handle)?.position();
                let (t, r) = (p.translation, p.rotation);
                Some(LinkPose {
                    link: b.name.clone(),
                    translation: [t.x, t.y, t.z],
                    rotation_xyzw: [r.x, r.y, r.z, r.w],
                })
            })
            .collect()
    }

    fn overlays(&self) -> Vec<Overlay> {
        let f32s = |p: &Vector3<f64>| [p.x as f32, p.y as f32, p.z as f32];
        let mut out = Vec::new();
        // The backbone through the link origins and the tip: the springs.
        let mut backbone: Vec<[f32; 3]> = self
            .bodies
            .iter()
            .filter_map(|b| self.world.bodies.get(b.handle))
            .map(|b| {
                let t = b.position().translation;
                [t.x, t.y, t.z]
            })
            .collect();
        backbone.push(f32s(
            &self.disk_pose(self.disks.len() - 1).translation.vector,
        ));
        out.push(Overlay {
            name: "springs".into(),
            points: backbone,
            color_rgb: [170, 170, 180],
            radius_m: 0.002,
        });
        // Tendons coloured from grey (slack) to red (at the motor's torque limit).
        let full = self.desc.file.motor.max_torque_nm / self.desc.file.motor.pulley_radius_m;
        for (i, points) in self.eyelet_positions().iter().enumerate() {
            let s = (self.tension_n[i] / full).clamp(0.0, 1.0);
            let color = [
                (120.0 + 135.0 * s) as u8,
                (120.0 * (1.0 - s)) as u8,
                (120.0 * (1.0 - s)) as u8,
            ];
            out.push(Overlay {
                name: format!("tendon{}", i + 1),
                points: points.iter().map(f32s).collect(),
                color_rgb: color,
                radius_m: 0.001,
            });
        }
        // The PCC arc fitted to the true tip pose.
        let mut pcc = self.true_pcc();
        if pcc.phi.is_nan() {
            pcc.phi = 0.0;
        }
        let base = self.disk_pose(0);
        let arc = (0..=24)
            .map(|k| f32s(&(base * nalgebra::Point3::from(pcc.point_at(k as f64 / 24.0))).coords))
            .collect();
        out.push(Overlay {
            name: "pcc_arc".into(),
            points: arc,
            color_rgb: [80, 200, 120],
            radius_m: 0.0015,
        });
        out
    }
}
