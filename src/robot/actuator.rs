//! Actuator models applied as joint torques (or forces) each physics step.
//! All torques are at the joint side of the transmission, in N m (revolute) or N (prismatic).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How a joint is driven.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActuatorSpec {
    /// Brushed DC motor through a transmission, voltage input.
    DcMotor(DcMotor),
    /// Hobby servo with an internal position loop, set-point input.
    Servo(Servo),
}

/// Brushed DC motor through a gear train (or lead screw).
///
/// The electrical time constant L/R of such motors is well below the 1 ms physics step, so the
/// current is taken as quasi-static: `i = (V - ke n qd) / R`, joint torque `eta n kt i`. Zero volts
/// shorts the winding through the driver, so back-EMF brakes the joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DcMotor {
    /// Supply voltage; commands saturate at +-this [V].
    pub supply_voltage_v: f64,
    /// Armature resistance [ohm].
    pub resistance_ohm: f64,
    /// Torque constant kt [N m / A].
    pub torque_constant_nm_per_a: f64,
    /// Back-EMF constant ke [V s / rad].
    pub back_emf_v_s_per_rad: f64,
    /// Rotor inertia [kg m^2], reflected to the joint as `J n^2`.
    pub rotor_inertia_kg_m2: f64,
    /// Motor radians per joint unit (rad/rad for gears, rad/m for a lead screw: 2 pi / lead).
    pub gear_ratio: f64,
    /// Transmission efficiency when the joint moves in the positive direction (0..1].
    pub efficiency_positive: f64,
    /// Transmission efficiency when the joint moves in the negative direction (0..1].
    pub efficiency_negative: f64,
}

impl DcMotor {
    /// Joint torque for a voltage command at joint velocity `qd` [rad/s or m/s].
    pub fn joint_torque(&self, voltage_v: f64, qd: f64) -> f64 {
        let v = voltage_v.clamp(-self.supply_voltage_v, self.supply_voltage_v);
        let current_a =
            (v - self.back_emf_v_s_per_rad * self.gear_ratio * qd) / self.resistance_ohm;
        let motor_torque = self.torque_constant_nm_per_a * current_a;
        let moving_positive = if qd != 0.0 {
            qd > 0.0
        } else {
            motor_torque >= 0.0
        };
        let eta = if moving_positive {
            self.efficiency_positive
        } else {
            self.efficiency_negative
        };
        eta * self.gear_ratio * motor_torque
    }

    /// Rotor inertia seen at the joint [kg m^2 or kg].
    pub fn reflected_inertia(&self) -> f64 {
        self.rotor_inertia_kg_m2 * self.gear_ratio * self.gear_ratio
    }
}

/// Joint friction: viscous plus direction-dependent Coulomb, smoothed by tanh near zero speed
/// so the explicit per-step torque stays stable (a stick band of `smoothing_velocity`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Viscous coefficient [N m s/rad or N s/m].
    pub viscous: f64,
    /// Coulomb level while moving positive [N m or N].
    pub coulomb_positive: f64,
    /// Coulomb level while moving negative [N m or N].
    pub coulomb_negative: f64,
    /// Velocity scale of the tanh smoothing [rad/s or m/s].
    pub smoothing_velocity: f64,
}

impl Friction {
    /// Friction torque opposing `qd`.
    pub fn torque(&self, qd: f64) -> f64 {
        let s = (qd / self.smoothing_velocity).tanh();
        let level = if qd >= 0.0 {
            self.coulomb_positive
        } else {
            self.coulomb_negative
        };
        -self.viscous * qd - level * s
    }
}

/// Hobby servo: the set-point is slewed at `max_speed`, then a saturated PD loop drives the
/// joint; inside the deadband the motor is off and only its damping acts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    /// Stall torque [N m].
    pub max_torque: f64,
    /// Slew rate of the internal set-point [rad/s].
    pub max_speed: f64,
    /// Error below which the motor is off [rad].
    pub deadband: f64,
    /// Proportional gain of the internal loop [N m/rad].
    pub stiffness: f64,
    /// Damping of the internal loop [N m s/rad].
    pub damping: f64,
    /// Rotor inertia reflected through the servo gear [kg m^2].
    pub armature: f64,
}

/// Run-time state of a servo's internal loop.
#[derive(Clone, Debug, Default)]
pub struct ServoState {
    /// The slewed internal set-point [rad]; `None` until the first step.
    pub target: Option<f64>,
}

impl Servo {
    /// Joint torque for `setpoint` at position `q` and velocity `qd`, advancing the slew by `dt_secs`.
    pub fn joint_torque(
        &self,
        state: &mut ServoState,
        setpoint: f64,
        q: f64,
        qd: f64,
        dt_secs: f64,
    ) -> f64 {
        let target = state.target.get_or_insert(q);
        let max_move = self.max_speed * dt_secs;
        *target += (setpoint - *target).clamp(-max_move, max_move);
        let error = *target - q;
        let drive = if error.abs() <= self.deadband {
            0.0
        } else {
            self.stiffness * error
        };
        (drive - self.damping * qd).clamp(-self.max_torque, self.max_torque)
    }
}
