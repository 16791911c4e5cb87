//! The `[disturbances]` table of a tendon robot file: physically motivated disturbance
//! sources beyond the camera's white noise. Every source is off unless its table is written
//! (and `enabled` is not false), so robot files without the table simulate exactly as before.
//!
//! ```toml
//! [disturbances.eyelet_friction]     # capstan friction where the tendons pass the disks
//! coefficient = 0.15
//! [disturbances.torque_ripple]       # cogging / commutation ripple and random motor torque
//! amplitude_nm = 0.015
//! periods_per_rev = 180.0
//! [disturbances.camera_drift]        # slow bias of the tag-pose estimate
//! std_rad = 0.005
//! time_constant_secs = 60.0
//! ```
//!
//! The physics of each source is in `sim::tendon_disturbances`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// The disturbance sources of a tendon chain; each is off when absent.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Capstan friction of the tendons at the disks' eyelets.
    #[serde(default)]
    pub eyelet_friction: Option<EyeletFrictionSpec>,
    /// Periodic and random torque of the motors.
    #[serde(default)]
    pub torque_ripple: Option<TorqueRippleSpec>,
    /// Slow drift of the camera's pose readout (theta, phi).
    #[serde(default)]
    pub camera_drift: Option<CameraDriftSpec>,
}

fn yes() -> bool {
    true
}

/// Friction where a tendon bends through an eyelet: the capstan law `T_out = T_in e^(mu beta)`
/// for a wrap angle `beta` while the cable slides, with the sliding direction smoothed by a
/// Dahl (presliding) state so the explicit physics step stays stable and a held cable keeps
/// the friction it had when it stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EyeletFrictionSpec {
    /// `false` turns this source off while keeping its values (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Kinetic friction coefficient of cable on eyelet (braided polyethylene line on printed
    /// or metal eyelets: 0.1-0.2).
    pub coefficient: f64,
    /// Static coefficient (>= `coefficient`; default equal, no Stribeck dip): at slide speeds
    /// well below `stribeck_velocity_m_s` the coefficient rises to it, which lets the cable
    /// stick and slip.
    #[serde(default)]
    pub static_coefficient: Option<f64>,
    /// Speed scale of the Stribeck curve `mu_k + (mu_s - mu_k) exp(-(v / v_s)^2)` [m/s].
    #[serde(default = "stribeck")]
    pub stribeck_velocity_m_s: f64,
    /// Cable slide over which friction builds up after a reversal (Dahl model: 63 % after
    /// this much slide) [m].
    #[serde(default = "presliding")]
    pub presliding_displacement_m: f64,
    /// Extra wrap at the base eyelet where the cable turns toward its motor [deg]. Between
    /// motor and base it changes only the motor's torque, not the cable in the section.
    #[serde(default)]
    pub base_wrap_angle_deg: f64,
}

fn stribeck() -> f64 {
    0.002
}
fn presliding() -> f64 {
    2e-4
}

/// Torque disturbances of each motor: ripple periodic in its angle plus a first-order
/// Gauss-Markov random torque. With length input the position loop turns the torque into an
/// angle error `tau / servo_stiffness_nm_per_rad`; with torque input it adds to the torque.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TorqueRippleSpec {
    /// `false` turns this source off while keeping its values (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Amplitude of the periodic ripple at the pulley [N m].
    #[serde(default)]
    pub amplitude_nm: f64,
    /// Ripple periods per pulley revolution (the motor's cogging periods per revolution
    /// times the gear ratio).
    #[serde(default = "periods")]
    pub periods_per_rev: f64,
    /// Stationary standard deviation of the random torque [N m].
    #[serde(default)]
    pub noise_std_nm: f64,
    /// Correlation time of the random torque [s].
    #[serde(default = "noise_tau")]
    pub noise_time_constant_secs: f64,
    /// Stiffness of the position loop against a torque at the pulley (length input) [N m/rad].
    #[serde(default = "servo_k")]
    pub servo_stiffness_nm_per_rad: f64,
}

fn periods() -> f64 {
    180.0
}
fn noise_tau() -> f64 {
    0.02
}
fn servo_k() -> f64 {
    5.0
}

/// A slow bias of the camera's pose estimate: the base tag's orientation error drifts as a
/// first-order Gauss-Markov process per axis, `b(k+1) = a b(k) + std sqrt(1 - a^2) w(k)`,
/// `a = exp(-T_s / time_constant_secs)`, started from its stationary distribution. Every
/// readout relative to the base (theta, phi and spring 1's) turns by it; readouts between
/// two spring tags do not.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CameraDriftSpec {
    /// `false` turns this source off while keeping its values (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Stationary standard deviation of the bias about each axis [rad].
    pub std_rad: f64,
    /// Correlation time of the bias [s].
    pub time_constant_secs: f64,
}

impl DisturbanceSpec {
    /// Check every value; `key` is the table's key path (`disturbances`).
    pub fn validate(&self, c: &Check, key: &str) -> Result<()> {
        if let Some(f) = &self.eyelet_friction {
            let k = |f: &str| format!("{key}.eyelet_friction.{f}");
            c.non_negative(&k("coefficient"), f.coefficient)?;
            if let Some(s) = f.static_coefficient {
                c.non_negative(&k("static_coefficient"), s)?;
                if s < f.coefficient {
                    return Err(c.error(
                        &k("static_coefficient"),
                        format!("{s} must be >= coefficient = {}", f.coefficient),
                    ));
                }
            }
            c.positive(&k("stribeck_velocity_m_s"), f.stribeck_velocity_m_s)?;
            c.positive(&k("presliding_displacement_m"), f.presliding_displacement_m)?;
            c.in_range(&k("base_wrap_angle_deg"), f.base_wrap_angle_deg, 0.0, 360.0)?;
        }
        if let Some(r) = &self.torque_ripple {
            let k = |f: &str| format!("{key}.torque_ripple.{f}");
            c.non_negative(&k("amplitude_nm"), r.amplitude_nm)?;
            c.non_negative(&k("periods_per_rev"), r.periods_per_rev)?;
            c.non_negative(&k("noise_std_nm"), r.noise_std_nm)?;
            c.positive(&k("noise_time_constant_secs"), r.noise_time_constant_secs)?;
            c.positive(
                &k("servo_stiffness_nm_per_rad"),
                r.servo_stiffness_nm_per_rad,
            )?;
        }
        if let Some(d) = &self.camera_drift {
            let k = |f: &str| format!("{key}.camera_drift.{f}");
            c.non_negative(&k("std_rad"), d.std_rad)?;
            c.positive(&k("time_constant_secs"), d.time_constant_secs)?;
        }
        Ok(())
    }

    /// The eyelet friction, if on.
    pub fn eyelet_friction(&self) -> Option<&EyeletFrictionSpec> {
        self.eyelet_friction.as_ref().filter(|f| f.enabled)
    }

    /// The torque ripple, if on.
    pub fn torque_ripple(&self) -> Option<&TorqueRippleSpec> {
        self.torque_ripple.as_ref().filter(|r| r.enabled)
    }

    /// The camera drift, if on.
    pub fn camera_drift(&self) -> Option<&CameraDriftSpec> {
        self.camera_drift.as_ref().filter(|d| d.enabled)
    }
}
