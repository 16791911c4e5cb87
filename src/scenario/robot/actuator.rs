//! How the joints of an arm are driven, as the robot file writes it: DC motors through a
//! transmission, or hobby servos, plus joint friction. The physics of each (joint torques per
//! physics step) is in `robot::actuator`.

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
/// current is taken as quasi-static: `i = (V - ke n qd) / R`. An ideal transmission would put
/// `tau_i = n kt i` on the joint; a real one loses power in the direction the power flows:
/// - motoring (the motor drives the load, `tau_i qd > 0`): joint torque `eta tau_i`;
/// - back-driven (the load drives the motor, `tau_i qd < 0`: braking, a falling load): the motor
///   receives `eta_b` of the load's power, so the joint torque is `tau_i / eta_b`, more
///   resistance than the motor alone gives;
/// - at standstill the gear sticks: it holds any load between `eta tau_i` and `tau_i / eta_b`.
///
/// `eta_b = 0` is a self-locking gear: the load cannot turn the motor, so the joint moves only
/// where and as fast as the motor drives it. Zero volts shorts the winding through the driver,
/// so back-EMF brakes the joint (through `1 / eta_b`). See [`DcMotor::drive`] for how the
/// branches are joined without a jump.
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
    /// Forward efficiency (motor driving the load) when the joint moves in the positive
    /// direction [-, (0, 1]]: the joint gets this fraction of the motor's power.
    pub efficiency_positive: f64,
    /// Forward efficiency when the joint moves in the negative direction [-, (0, 1]].
    pub efficiency_negative: f64,
    /// Back-drive efficiency when the load drives the joint in the positive direction
    /// [-, [0, 1]]: the fraction of the load's power that reaches the motor; 0 is self-locking.
    /// Default `max(0, 2 - 1 / efficiency_positive)`, the usual approximation for a spur train
    /// or a screw whose friction grows with the transmitted load (a screw below 50 % forward
    /// efficiency is self-locking).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backdrive_efficiency_positive: Option<f64>,
    /// Back-drive efficiency when the load drives the joint in the negative direction
    /// [-, [0, 1]]; default `max(0, 2 - 1 / efficiency_negative)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backdrive_efficiency_negative: Option<f64>,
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
