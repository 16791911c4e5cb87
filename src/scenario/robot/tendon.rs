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
use crate::channel::Unit;
use crate::config::{parse_toml, Check};
use crate::error::{Error, Result};

/// The tendon robot file (`robots/tendon/<name>.toml`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TendonFile {
    /// Must be `"tendon"`.
    pub kind: String,
    /// Robot name, as [`Robot::name`](super::Robot::name) returns it.
    pub name: String,
    /// One line for `plantbench list`.
    #[serde(default)]
    pub description: String,
    /// Number of coil springs stacked in the section.
    pub springs: usize,
    /// Rigid links each spring is discretised into (bending joints per spring).
    pub links_per_spring: usize,
    /// Geometry and material of every coil spring (`[spring]`).
    pub spring: SpringSpec,
    /// The rigid disks between, below and above the springs (`[disk]`).
    pub disk: DiskSpec,
    /// Tendon routing and cable stiffness (`[tendons]`).
    pub tendons: TendonSpec,
    /// The motors that wind the tendons (`[motor]`).
    pub motor: MotorSpec,
    /// Noise and frame drops of the tag camera (`[camera]`); noise-free by default.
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
    /// Damping of each bending joint, and of the spring's torsion [N m s/rad].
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
    /// Mass of one disk [kg].
    pub mass_kg: f64,
    /// Disk radius [m].
    pub radius_m: f64,
    /// Disk thickness along the axis [m].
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
    /// What the input channels command (default `length`).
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
    /// Path of the tendon robot file.
    pub path: PathBuf,
    /// The file as read and validated.
    pub file: TendonFile,
    /// `file.outputs` as validation parsed them, in order.
    pub outputs: Vec<TendonOutput>,
}

/// One output channel of the tendon plant, parsed from its name in the robot file once, when
/// the file is validated (so per-sample code matches on this, never on strings). Spring
/// indices are 0-based here, 1-based in names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TendonOutput {
    /// `theta`: bending angle of the section as the camera reads it [rad].
    Theta,
    /// `phi`: bending direction of the section as the camera reads it [rad].
    Phi,
    /// `curvature`: theta over arc length [1/m].
    Curvature,
    /// `arc_length`: PCC arc length of the section [m].
    ArcLength,
    /// `theta_true`: noise-free bending angle [rad].
    ThetaTrue,
    /// `phi_true`: noise-free bending direction [rad].
    PhiTrue,
    /// `tip_x`: tip position relative to the base, x [m].
    TipX,
    /// `tip_y`: tip position relative to the base, y [m].
    TipY,
    /// `tip_z`: tip position relative to the base, z [m].
    TipZ,
    /// `length<i>`: path length of tendon i (index 0..3) [m].
    Length(usize),
    /// `tension<i>`: tension of tendon i (index 0..3) [N].
    Tension(usize),
    /// `theta_s<i>`: bending angle of spring i (index from 0) [rad].
    SpringTheta(usize),
    /// `phi_s<i>`: bending direction of spring i (index from 0) [rad].
    SpringPhi(usize),
}

impl TendonOutput {
    /// The output named `name` of a chain of `springs` springs; `None` for any other name.
    pub fn from_name(name: &str, springs: usize) -> Option<Self> {
        let fixed = match name {
            "theta" => Some(Self::Theta),
            "phi" => Some(Self::Phi),
            "curvature" => Some(Self::Curvature),
            "arc_length" => Some(Self::ArcLength),
            "theta_true" => Some(Self::ThetaTrue),
            "phi_true" => Some(Self::PhiTrue),
            "tip_x" => Some(Self::TipX),
            "tip_y" => Some(Self::TipY),
            "tip_z" => Some(Self::TipZ),
            _ => None,
        };
        // `1..=n` names, as 0-based indices; "01" or "+1" are not names.
        let index = |prefix: &str, n: usize| {
            let digits = name.strip_prefix(prefix)?;
            let i = digits.parse::<usize>().ok()?;
            (i.to_string() == digits && (1..=n).contains(&i)).then(|| i - 1)
        };
        fixed
            .or_else(|| index("length", 3).map(Self::Length))
            .or_else(|| index("tension", 3).map(Self::Tension))
            .or_else(|| index("theta_s", springs).map(Self::SpringTheta))
            .or_else(|| index("phi_s", springs).map(Self::SpringPhi))
    }

    /// Parse `outputs` of a chain of `springs` springs; an unknown name is an error at
    /// `outputs[i]` naming it.
    pub fn parse_all(check: &Check, outputs: &[String], springs: usize) -> Result<Vec<Self>> {
        outputs
            .iter()
            .enumerate()
            .map(|(i, o)| {
                Self::from_name(o, springs).ok_or_else(|| {
                    check.error(
                        &format!("outputs[{i}]"),
                        format!(
                            "unknown output `{o}`; known: theta, phi, curvature, arc_length, \
                             theta_true, phi_true, tip_x, tip_y, tip_z, length1..3, tension1..3, \
                             theta_s1..{springs}, phi_s1..{springs}"
                        ),
                    )
                })
            })
            .collect()
    }

    /// The output's name in a robot file (the inverse of [`Self::from_name`]).
    pub fn name(self) -> String {
        match self {
            Self::Theta => "theta".into(),
            Self::Phi => "phi".into(),
            Self::Curvature => "curvature".into(),
            Self::ArcLength => "arc_length".into(),
            Self::ThetaTrue => "theta_true".into(),
            Self::PhiTrue => "phi_true".into(),
            Self::TipX => "tip_x".into(),
            Self::TipY => "tip_y".into(),
            Self::TipZ => "tip_z".into(),
            Self::Length(i) => format!("length{}", i + 1),
            Self::Tension(i) => format!("tension{}", i + 1),
            Self::SpringTheta(i) => format!("theta_s{}", i + 1),
            Self::SpringPhi(i) => format!("phi_s{}", i + 1),
        }
    }

    /// Whether the output exists on a chain of `springs` springs.
    fn fits(self, springs: usize) -> bool {
        match self {
            Self::Length(i) | Self::Tension(i) => i < 3,
            Self::SpringTheta(i) | Self::SpringPhi(i) => i < springs,
            _ => true,
        }
    }

    /// The output's unit.
    pub fn unit(self) -> Unit {
        match self {
            Self::Curvature => Unit::PerM,
            Self::TipX | Self::TipY | Self::TipZ | Self::Length(_) | Self::ArcLength => Unit::M,
            Self::Tension(_) => Unit::N,
            Self::Theta | Self::Phi | Self::ThetaTrue | Self::PhiTrue => Unit::Rad,
            Self::SpringTheta(_) | Self::SpringPhi(_) => Unit::Rad,
        }
    }
}

/// The spring's dimensions, materials and optional stiffness overrides are positive, its
/// dampings non-negative, and it is longer than solid.
fn check_spring(c: &Check, s: &SpringSpec) -> Result<()> {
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
    Ok(())
}

/// The motor's figures are positive (viscous friction non-negative) and the camera's noise
/// and drop probability in range.
fn check_motor_and_camera(c: &Check, m: &MotorSpec, cam: &CameraSpec) -> Result<()> {
    c.positive("motor.pulley_radius_m", m.pulley_radius_m)?;
    c.positive("motor.time_constant_secs", m.time_constant_secs)?;
    c.positive("motor.max_speed_rad_s", m.max_speed_rad_s)?;
    c.positive("motor.max_torque_nm", m.max_torque_nm)?;
    c.positive("motor.inertia_kg_m2", m.inertia_kg_m2)?;
    c.non_negative("motor.viscous_nm_s_per_rad", m.viscous_nm_s_per_rad)?;
    c.non_negative("camera.position_noise_m", cam.position_noise_m)?;
    c.non_negative("camera.orientation_noise_rad", cam.orientation_noise_rad)?;
    c.in_range("camera.drop_probability", cam.drop_probability, 0.0, 1.0)?;
    Ok(())
}

impl TendonDescription {
    /// Read and validate a tendon robot file.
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
        check_spring(&c, &file.spring)?;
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
        check_motor_and_camera(&c, &file.motor, &file.camera)?;
        file.disturbances.validate(&c, "disturbances")?;
        let outputs = TendonOutput::parse_all(&c, &file.outputs, file.springs)?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            outputs,
        })
    }

    /// The parsed outputs for building a plant: the validated [`Self::outputs`] while
    /// `file.outputs` and `file.springs` still say what they said at validation; parsed afresh
    /// (an unknown name is an error) when the file was edited since, as tests do.
    pub fn current_outputs(&self) -> Result<Vec<TendonOutput>> {
        let unchanged = self.outputs.len() == self.file.outputs.len()
            && self
                .outputs
                .iter()
                .zip(&self.file.outputs)
                .all(|(o, name)| o.fits(self.file.springs) && o.name() == *name);
        if unchanged {
            return Ok(self.outputs.clone());
        }
        let check = Check {
            path: &self.path,
            text: None,
        };
        TendonOutput::parse_all(&check, &self.file.outputs, self.file.springs)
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

    /// `name` inverts `from_name`, and an edited file's outputs are parsed afresh.
    #[test]
    fn output_names_round_trip_and_edits_are_reparsed() {
        for springs in [1, 3, 12] {
            for name in [
                "theta",
                "phi",
                "curvature",
                "arc_length",
                "theta_true",
                "phi_true",
            ]
            .into_iter()
            .map(String::from)
            .chain(["tip_x", "tip_y", "tip_z"].map(String::from))
            .chain((1..=3).flat_map(|i| [format!("length{i}"), format!("tension{i}")]))
            .chain((1..=springs).flat_map(|i| [format!("theta_s{i}"), format!("phi_s{i}")]))
            {
                let o = TendonOutput::from_name(&name, springs).expect("a name");
                assert_eq!(o.name(), name);
            }
        }
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut d = TendonDescription::load(&root.join("robots/tendon/tendon3.toml"))
            .expect("shipped robot validates");
        assert_eq!(d.current_outputs().expect("validated"), d.outputs);
        d.file.outputs = vec!["phi_s3".into()];
        assert_eq!(
            d.current_outputs().expect("parses"),
            [TendonOutput::SpringPhi(2)]
        );
        d.file.springs = 2;
        assert!(d.current_outputs().is_err());
    }

    /// Every output name the shipped tendon robots use parses (checked through the files
    /// themselves, so a new name in a robot file is covered), to the variant it names.
    #[test]
    fn output_names_of_shipped_robots_parse() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/tendon");
        let mut seen = 0;
        for entry in std::fs::read_dir(&dir).expect("robots/tendon") {
            let path = entry.expect("entry").path();
            if path.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            let d = TendonDescription::load(&path).expect("shipped robot validates");
            for o in &d.file.outputs {
                assert!(
                    TendonOutput::from_name(o, d.file.springs).is_some(),
                    "{}: {o}",
                    path.display()
                );
                seen += 1;
            }
        }
        assert!(
            seen >= 5 * 7,
            "read the outputs of the five shipped robots, saw {seen}"
        );
        use TendonOutput as O;
        for (name, want) in [
            ("theta", O::Theta),
            ("phi", O::Phi),
            ("curvature", O::Curvature),
            ("arc_length", O::ArcLength),
            ("theta_true", O::ThetaTrue),
            ("phi_true", O::PhiTrue),
            ("tip_x", O::TipX),
            ("tip_y", O::TipY),
            ("tip_z", O::TipZ),
            ("length1", O::Length(0)),
            ("length3", O::Length(2)),
            ("tension1", O::Tension(0)),
            ("tension2", O::Tension(1)),
            ("tension3", O::Tension(2)),
            ("theta_s1", O::SpringTheta(0)),
            ("phi_s3", O::SpringPhi(2)),
        ] {
            assert_eq!(TendonOutput::from_name(name, 3), Some(want), "{name}");
        }
        assert_eq!(O::Tension(0).unit(), Unit::N);
        assert_eq!(O::Length(1).unit(), Unit::M);
        assert_eq!(O::Curvature.unit(), Unit::PerM);
        assert_eq!(O::SpringPhi(0).unit(), Unit::Rad);
    }

    /// Unknown names, out-of-range tendons and springs, and padded indices are rejected, and
    /// the error names the key and the output.
    #[test]
    fn unknown_tendon_outputs_are_rejected_by_name() {
        for bad in [
            "tension4",
            "length0",
            "theta_s4",
            "phi_s0",
            "theta_s01",
            "thetas",
            "Theta",
        ] {
            assert_eq!(TendonOutput::from_name(bad, 3), None, "{bad}");
        }
        let path = Path::new("robots/tendon/x.toml");
        let check = Check { path, text: None };
        let outputs = ["theta".to_string(), "tip_w".to_string()];
        let err = TendonOutput::parse_all(&check, &outputs, 3)
            .expect_err("tip_w is no output")
            .to_string();
        assert!(
            err.contains("outputs[1]") && err.contains("`tip_w`"),
            "{err}"
        );
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/tendon/tendon3.toml"),
        )
        .expect("tendon3.toml");
        let text = text.replace("\"tension3\"]", "\"tension3\", \"bogus_out\"]");
        let err = TendonDescription::from_text(path, text)
            .expect_err("the validator rejects it")
            .to_string();
        assert!(
            err.contains("outputs[7]") && err.contains("`bogus_out`"),
            "{err}"
        );
    }
}
