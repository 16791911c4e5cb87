//! The DC servomotor of the SCARA study (equations (7)-(9)): its description file and its
//! continuous-time model. The plant that simulates it is `sim::servomotor`.
//!
//! State x = [theta_m, omega_m, i, xi] (motor angle, speed, current, integral of the error):
//!   J omega_m' = km i - f omega_m,   L i' = V - R i - ke omega_m,   xi' = r - n theta_m,
//!   V = kp ((r - n theta_m) + kI xi),   output theta = n theta_m.
//! In closed loop this is (9): (r1 s^4 + r2 s^3 + r3 s^2 + r4 s + r5) Theta = (r4 s + r5) R(s)
//! with r1 = JL/(n km), r2 = (JR + fL)/(n km), r3 = (fR + km ke)/(n km), r4 = kp, r5 = kp kI.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix4, Vector4};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::{parse_toml, Check};
use crate::error::{Error, Result};

/// What the input is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ServoInput {
    /// Position set-point [rad] of the internal PI loop, as in the study.
    #[default]
    ClosedLoop,
    /// Armature voltage [V], no loop.
    Voltage,
}

/// The servomotor file (`robots/servomotor/servomotor.toml`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ServomotorFile {
    /// Must be `"servomotor"`.
    pub kind: String,
    /// Robot name, as [`Robot::name`](super::Robot::name) returns it.
    pub name: String,
    /// One line for `plantbench list`.
    #[serde(default)]
    pub description: String,
    /// What the input channel commands (default `closed_loop`).
    #[serde(default)]
    pub input: ServoInput,
    /// Rotor inertia J [kg m^2].
    pub inertia_kg_m2: f64,
    /// Viscous friction f [N m s/rad].
    pub viscous_nm_s_per_rad: f64,
    /// Armature inductance L [H].
    pub inductance_h: f64,
    /// Armature resistance R [ohm].
    pub resistance_ohm: f64,
    /// Torque constant km [N m/A].
    pub torque_constant_nm_per_a: f64,
    /// Back-EMF constant ke [V s/rad].
    pub back_emf_v_s_per_rad: f64,
    /// Output angle per motor angle n (1/100 for a 100:1 reduction).
    pub gear_ratio: f64,
    /// Proportional gain kp [V/rad].
    pub kp_v_per_rad: f64,
    /// Integral gain kI [1/s] (V = kp (e + kI int e)).
    pub ki_per_s: f64,
    /// Standard deviation of Gaussian position noise [rad].
    #[serde(default)]
    pub noise_std_rad: f64,
}

/// A loaded, validated servomotor.
#[derive(Clone, Debug)]
pub struct ServomotorDescription {
    /// Path of the servomotor file.
    pub path: PathBuf,
    /// The file as read and validated.
    pub file: ServomotorFile,
}

impl ServomotorDescription {
    /// Read and validate a servomotor file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
        Self::from_text(path, text)
    }

    /// Validate a robot file's text; `path` names it in errors and anchors relative paths.
    pub fn from_text(path: &Path, text: String) -> Result<Self> {
        let file: ServomotorFile = parse_toml(&text, path)?;
        let c = Check {
            path,
            text: Some(&text),
        };
        if file.kind != "servomotor" {
            return Err(c.error("kind", "must be \"servomotor\""));
        }
        c.positive("inertia_kg_m2", file.inertia_kg_m2)?;
        c.non_negative("viscous_nm_s_per_rad", file.viscous_nm_s_per_rad)?;
        c.positive("inductance_h", file.inductance_h)?;
        c.positive("resistance_ohm", file.resistance_ohm)?;
        c.positive("torque_constant_nm_per_a", file.torque_constant_nm_per_a)?;
        c.non_negative("back_emf_v_s_per_rad", file.back_emf_v_s_per_rad)?;
        c.positive("gear_ratio", file.gear_ratio)?;
        c.finite("kp_v_per_rad", file.kp_v_per_rad)?;
        c.non_negative("ki_per_s", file.ki_per_s)?;
        c.non_negative("noise_std_rad", file.noise_std_rad)?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Continuous-time (A, B) of the state x = [theta_m, omega_m, i, xi] with input r or V.
    pub fn state_space(&self) -> (Matrix4<f64>, Vector4<f64>) {
        let p = &self.file;
        let (j, f, l, r) = (
            p.inertia_kg_m2,
            p.viscous_nm_s_per_rad,
            p.inductance_h,
            p.resistance_ohm,
        );
        let (km, ke, n) = (
            p.torque_constant_nm_per_a,
            p.back_emf_v_s_per_rad,
            p.gear_ratio,
        );
        let mut a = Matrix4::zeros();
        let mut b = Vector4::zeros();
        a[(0, 1)] = 1.0;
        a[(1, 1)] = -f / j;
        a[(1, 2)] = km / j;
        a[(2, 1)] = -ke / l;
        a[(2, 2)] = -r / l;
        match p.input {
            ServoInput::ClosedLoop => {
                let (kp, ki) = (p.kp_v_per_rad, p.ki_per_s);
                a[(2, 0)] = -kp * n / l;
                a[(2, 3)] = kp * ki / l;
                a[(3, 0)] = -n;
                b[2] = kp / l;
                b[3] = 1.0;
            }
            ServoInput::Voltage => b[2] = 1.0 / l,
        }
        (a, b)
    }

    /// Coefficients r1..r5 of the closed-loop transfer function (9).
    pub fn closed_loop_coefficients(&self) -> [f64; 5] {
        let p = &self.file;
        let (j, f, l, r) = (
            p.inertia_kg_m2,
            p.viscous_nm_s_per_rad,
            p.inductance_h,
            p.resistance_ohm,
        );
        let nk = p.gear_ratio * p.torque_constant_nm_per_a;
        [
            j * l / nk,
            (j * r + f * l) / nk,
            (f * r + p.torque_constant_nm_per_a * p.back_emf_v_s_per_rad) / nk,
            p.kp_v_per_rad,
            p.kp_v_per_rad * p.ki_per_s,
        ]
    }
}
