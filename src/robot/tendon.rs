//! The tendon-driven chain of coil springs: its description file and the spring formulas.
//!
//! Coil-spring stiffness from geometry (wire diameter d, mean coil diameter D, active coils n,
//! Young's modulus E, shear modulus G; Wahl, *Mechanical Springs*, ch. 2 and 10):
//! - axial:   k_a = G d^4 / (8 D^3 n)                      [N/m]
//! - bending: k_b = E d^4 / (32 D n (1 + E / (2 G)))       [N m/rad] (end moment vs end slope)
//! - torsion: k_t = E d^4 / (64 D n)                       [N m/rad] (twist about the axis)
//!
//! A spring split into m links carries its bending as m joints in series, each of stiffness
//! m k_b; axial compression and torsion sit in one joint per spring (they are barely excited
//! by the tendons and each adds multibody DoFs, which Rapier pays for cubically).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::tendon_disturbances::DisturbanceSpec;
use crate::config::{parse_toml, Check};
use crate::error::{Error, Result};

/// The tendon robot file (`robots/tendon/<name>.toml`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TendonFile {
    /// Must be `"tendon"`.
    pub kind: String,
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Number of coil springs stacked in the section.
    pub springs: usize,
    /// Rigid links each spring is discretised into (bending joints per spring).
    pub links_per_spring: usize,
    pub spring: SpringSpec,
    pub disk: DiskSpec,
    pub tendons: TendonSpec,
    pub motor: MotorSpec,
    #[serde(default)]
    pub camera: CameraSpec,
    /// Disturbance sources (eyelet friction, torque ripple, camera drift); all off by default.
    #[serde(default)]
    pub disturbances: DisturbanceSpec,
    /// Output channels, from: theta, phi, curvature, arc_length, theta_true, phi_true,
    /// tip_x, tip_y, tip_z, length1..3, tension1..3, theta_s<i>, phi_s<i> (spring i from 1).
    #[serde(default = "default_outputs")]
    pub outputs: Vec<String>,
}

fn default_outputs() -> Vec<String> {
    ["theta", "phi", "tension1", "tension2", "tension3"]
        .map(String::from)
        .to_vec()
}

/// One coil spring: geometry and material, or stiffnesses given directly.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Free length between disks [m].
    pub free_length_m: f64,
    /// Mean coil diameter D [m].
    pub coil_diameter_m: f64,
    /// Wire diameter d [m].
    pub wire_diameter_m: f64,
    /// Active coils n.
    pub active_coils: f64,
    /// Young's modulus E [Pa] (spring steel: 200e9).
    #[serde(default = "steel_e")]
    pub youngs_modulus_pa: f64,
    /// Shear modulus G [Pa] (spring steel: 79e9).
    #[serde(default = "steel_g")]
    pub shear_modulus_pa: f64,
    /// Wire density [kg/m^3].
    #[serde(default = "steel_rho")]
    pub density_kg_m3: f64,
    /// Override of k_b for the whole spring [N m/rad].
    #[serde(default)]
    pub bending_stiffness_nm_per_rad: Option<f64>,
    /// Override of k_t for the whole spring [N m/rad].
    #[serde(default)]
    pub torsional_stiffness_nm_per_rad: Option<f64>,
    /// Override of k_a for the whole spring [N/m].
    #[serde(default)]
    pub axial_stiffness_n_per_m: Option<f64>,
    /// Damping of each bending and torsion joint [N m s/rad].
    #[serde(default = "bend_damping")]
    pub angular_damping_nm_s_per_rad: f64,
    /// Damping of the axial joint [N s/m].
    #[serde(default = "axial_damping")]
    pub axial_damping_n_s_per_m: f64,
}

fn steel_e() -> f64 {
    200e9
}
fn steel_g() -> f64 {
    79e9
}
fn steel_rho() -> f64 {
    7850.0
}
fn bend_damping() -> f64 {
    0.005
}
fn axial_damping() -> f64 {
    0.5
}

impl SpringSpec {
    fn d4(&self) -> f64 {
        self.wire_diameter_m.powi(4)
    }

    /// Axial stiffness of the whole spring [N/m].
    pub fn axial_stiffness(&self) -> f64 {
        self.axial_stiffness_n_per_m.unwrap_or_else(|| {
            self.shear_modulus_pa * self.d4()
                / (8.0 * self.coil_diameter_m.powi(3) * self.active_coils)
        })
    }

    /// Bending stiffness of the whole spring [N m/rad].
    pub fn bending_stiffness(&self) -> f64 {
        self.bending_stiffness_nm_per_rad.unwrap_or_else(|| {
            let (e, g) = (self.youngs_modulus_pa, self.shear_modulus_pa);
            e * self.d4()
                / (32.0 * self.coil_diameter_m * self.active_coils * (1.0 + e / (2.0 * g)))
        })
    }

    /// Torsional stiffness of the whole spring [N m/rad].
    pub fn torsional_stiffness(&self) -> f64 {
        self.torsional_stiffness_nm_per_rad.unwrap_or_else(|| {
            self.youngs_modulus_pa * self.d4() / (64.0 * self.coil_diameter_m * self.active_coils)
        })
    }

    /// Wire mass [kg]: length pi D n (plus two dead end coils) times the wire section.
    pub fn mass_kg(&self) -> f64 {
        let wire_length = PI * self.coil_diameter_m * (self.active_coils + 2.0);
        wire_length * PI / 4.0 * self.wire_diameter_m.powi(2) * self.density_kg_m3
    }

    /// Length when fully compressed [m]: (n + 2) d.
    pub fn solid_length_m(&self) -> f64 {
        (self.active_coils + 2.0) * self.wire_diameter_m
    }
}

/// A rigid disk between springs (and at base and tip).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DiskSpec {
    pub mass_kg: f64,
    pub radius_m: f64,
    pub thickness_m: f64,
}

/// The three (or more) tendons.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TendonSpec {
    /// Distance of the eyelets from the axis [m].
    pub radius_m: f64,
    /// Azimuth of each tendon [deg]; the study's: 0, 120, 240.
    #[serde(default = "azimuths")]
    pub azimuths_deg: Vec<f64>,
    /// Cable stiffness EA / length [N/m]; 2000 is stable at dt <= 4 ms.
    #[serde(default = "cable_k")]
    pub stiffness_n_per_m: f64,
}

fn azimuths() -> Vec<f64> {
    vec![0.0, 120.0, 240.0]
}
fn cable_k() -> f64 {
    2000.0
}

/// What the inputs command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TendonInput {
    /// Tendon length set-points [m] through the motor's position loop (the study's input).
    #[default]
    Length,
    /// Motor torques [N m].
    Torque,
}

/// The motors that wind the tendons on pulleys.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    #[serde(default)]
    pub input: TendonInput,
    /// Pulley radius [m]; winding by angle a shortens the tendon by r a.
    pub pulley_radius_m: f64,
    /// Time constant of the position loop (length input) [s].
    pub time_constant_secs: f64,
    /// Speed limit [rad/s].
    pub max_speed_rad_s: f64,
    /// Torque limit [N m]: a motor holding this much tension stalls.
    pub max_torque_nm: f64,
    /// Rotor plus pulley inertia (torque input) [kg m^2].
    #[serde(default = "rotor_j")]
    pub inertia_kg_m2: f64,
    /// Viscous friction (torque input) [N m s/rad].
    #[serde(default = "rotor_b")]
    pub viscous_nm_s_per_rad: f64,
}

fn rotor_j() -> f64 {
    2e-5
}
fn rotor_b() -> f64 {
    1e-3
}

/// The camera that reads the ArUco tags.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Standard deviation of tag position noise per axis [m].
    #[serde(default)]
    pub position_noise_m: f64,
    /// Standard deviation of tag orientation noise per axis [rad].
    #[serde(default)]
    pub orientation_noise_rad: f64,
    /// Probability that a frame is dropped (the previous readout is repeated).
    #[serde(default)]
    pub drop_probability: f64,
}

/// A loaded, validated tendon robot.
#[derive(Clone, Debug)]
pub struct TendonDescription {
    pub path: PathBuf,
    pub file: TendonFile,
}

/// Output names the plant understands, for `springs` springs.
pub fn known_output(name: &str, springs: usize) -> bool {
    const FIXED: [&str; 15] = [
        "theta",
        "phi",
        "curvature",
        "arc_length",
        "theta_true",
        "phi_true",
        "tip_x",
        "tip_y",
        "tip_z",
        "length1",
        "length2",
        "length3",
        "tension1",
        "tension2",
        "tension3",
    ];
    if FIXED.contains(&name) {
        return true;
    }
    let spring = name
        .strip_prefix("theta_s")
        .or_else(|| name.strip_prefix("phi_s"));
    spring
        .and_then(|i| i.parse::<usize>().ok())
        .is_some_and(|i| (1..=springs).contains(&i))
}

impl TendonDescription {
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
        Self::from_text(path, text)
    }

    /// Validate a robot file's text; `path` names it in errors and anchors relative paths.
    pub fn from_text(path: &Path, text: String) -> Result<Self> {
        let file: TendonFile = parse_toml(&text, path)?;
        let c = Check {
            path,
            text: Some(&text),
        };
        if file.kind != "tendon" {
            return Err(c.error("kind", "must be \"tendon\""));
        }
        if !(1..=20).contains(&file.springs) {
            return Err(c.error("springs", "must lie in 1..=20"));
        }
        if !(1..=16).contains(&file.links_per_spring) {
            return Err(c.error("links_per_spring", "must lie in 1..=16"));
        }
        let s = &file.spring;
        c.positive("spring.free_length_m", s.free_length_m)?;
        c.positive("spring.coil_diameter_m", s.coil_diameter_m)?;
        c.positive("spring.wire_diameter_m", s.wire_diameter_m)?;
        c.positive("spring.active_coils", s.active_coils)?;
        c.positive("spring.youngs_modulus_pa", s.youngs_modulus_pa)?;
        c.positive("spring.shear_modulus_pa", s.shear_modulus_pa)?;
        c.positive("spring.density_kg_m3", s.density_kg_m3)?;
        for (k, v) in [
            (
                "spring.bending_stiffness_nm_per_rad",
                s.bending_stiffness_nm_per_rad,
            ),
            (
                "spring.torsional_stiffness_nm_per_rad",
                s.torsional_stiffness_nm_per_rad,
            ),
            ("spring.axial_stiffness_n_per_m", s.axial_stiffness_n_per_m),
        ] {
            if let Some(v) = v {
                c.positive(k, v)?;
            }
        }
        c.non_negative(
            "spring.angular_damping_nm_s_per_rad",
            s.angular_damping_nm_s_per_rad,
        )?;
        c.non_negative("spring.axial_damping_n_s_per_m", s.axial_damping_n_s_per_m)?;
        if s.solid_length_m() >= s.free_length_m {
            return Err(c.error(
                "spring.free_length_m",
                "must exceed the solid length (active_coils + 2) * wire_diameter_m",
            ));
        }
        c.positive("disk.mass_kg", file.disk.mass_kg)?;
        c.positive("disk.radius_m", file.disk.radius_m)?;
        c.positive("disk.thickness_m", file.disk.thickness_m)?;
        let t = &file.tendons;
        c.positive("tendons.radius_m", t.radius_m)?;
        c.positive("tendons.stiffness_n_per_m", t.stiffness_n_per_m)?;
        if t.azimuths_deg.len() != 3 {
            return Err(c.error(
                "tendons.azimuths_deg",
                "give three azimuths (three tendons, three motors)",
            ));
        }
        for (i, a) in t.azimuths_deg.iter().enumerate() {
            c.finite(&format!("tendons.azimuths_deg[{i}]"), *a)?;
        }
        let m = &file.motor;
        c.positive("motor.pulley_radius_m", m.pulley_radius_m)?;
        c.positive("motor.time_constant_secs", m.time_constant_secs)?;
        c.positive("motor.max_speed_rad_s", m.max_speed_rad_s)?;
        c.positive("motor.max_torque_nm", m.max_torque_nm)?;
        c.positive("motor.inertia_kg_m2", m.inertia_kg_m2)?;
        c.non_negative("motor.viscous_nm_s_per_rad", m.viscous_nm_s_per_rad)?;
        let cam = &file.camera;
        c.non_negative("camera.position_noise_m", cam.position_noise_m)?;
        c.non_negative("camera.orientation_noise_rad", cam.orientation_noise_rad)?;
        c.in_range("camera.drop_probability", cam.drop_probability, 0.0, 1.0)?;
        file.disturbances.validate(&c, "disturbances")?;
        for (i, o) in file.outputs.iter().enumerate() {
            if !known_output(o, file.springs) {
                return Err(c.error(
                    &format!("outputs[{i}]"),
                    format!("unknown output `{o}`; see the robot file docs for the list"),
                ));
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Section length at rest [m].
    pub fn section_length_m(&self) -> f64 {
        self.file.springs as f64 * self.file.spring.free_length_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coil_spring_formulas() {
        let s = SpringSpec {
            free_length_m: 0.06,
            coil_diameter_m: 0.016,
            wire_diameter_m: 0.0015,
            active_coils: 8.0,
            youngs_modulus_pa: 200e9,
            shear_modulus_pa: 79e9,
            density_kg_m3: 7850.0,
            bending_stiffness_nm_per_rad: None,
            torsional_stiffness_nm_per_rad: None,
            axial_stiffness_n_per_m: None,
            angular_damping_nm_s_per_rad: 0.0,
            axial_damping_n_s_per_m: 0.0,
        };
        // Hand-computed: d^4 = 5.0625e-12 m^4.
        assert!(
            (s.axial_stiffness() - 79e9 * 5.0625e-12 / (8.0 * 0.016f64.powi(3) * 8.0)).abs() < 1e-9
        );
        assert!((s.axial_stiffness() - 1525.64).abs() < 0.01);
        assert!((s.bending_stiffness() - 0.10908).abs() < 1e-4);
        assert!((s.torsional_stiffness() - 0.12358).abs() < 1e-4);
    }
}
