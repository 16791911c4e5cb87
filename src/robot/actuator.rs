//! Actuator models applied as joint torques (or forces) each physics step.
//! All torques are at the joint side of the transmission, in N m (revolute) or N (prismatic).

use crate::bounded::saturate;
use crate::scenario::robot::actuator::{DcMotor, Friction, Servo};

/// The back-drive efficiency a self-locking gear is simulated with, and the steepness of the
/// standstill stick (a damper `n^2 kt ke / (R STICK_EFFICIENCY)` at the joint): a held load
/// creeps at `load STICK_EFFICIENCY R / (n^2 kt ke)`, 1.5 um/s for the SCARA quill.
pub const STICK_EFFICIENCY: f64 = 1e-4;

/// A DC motor's joint torque over one physics step, affine in the joint speed `qd` at the end
/// of the step: `torque_nm - damping_nm_s qd`. The simulation applies the speed-dependent
/// part implicitly (as joint damping), so the steep back-drive and stick branches are stable
/// at any step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorDrive {
    /// Torque of the active branch at zero joint speed [N m or N].
    pub torque_nm: f64,
    /// Damping of the active branch [N m s/rad or N s/m].
    pub damping_nm_s: f64,
}

impl MotorDrive {
    /// The torque at joint speed `qd` [N m or N].
    pub fn at(&self, qd: f64) -> f64 {
        self.torque_nm - self.damping_nm_s * qd
    }

    fn scaled(self, factor: f64) -> Self {
        Self {
            torque_nm: self.torque_nm * factor,
            damping_nm_s: self.damping_nm_s * factor,
        }
    }
}

impl DcMotor {
    /// Forward efficiency for motion in the positive (`true`) or negative direction.
    pub fn efficiency(&self, positive: bool) -> f64 {
        if positive {
            self.efficiency_positive
        } else {
            self.efficiency_negative
        }
    }

    /// Back-drive efficiency for the load driving the joint in the positive (`true`) or
    /// negative direction: the given one, else `max(0, 2 - 1 / eta)`.
    pub fn backdrive_efficiency(&self, positive: bool) -> f64 {
        let given = if positive {
            self.backdrive_efficiency_positive
        } else {
            self.backdrive_efficiency_negative
        };
        given.unwrap_or_else(|| (2.0 - 1.0 / self.efficiency(positive)).max(0.0))
    }

    /// The joint torque for a voltage command at joint speed `qd` [rad/s or m/s], as the
    /// branch active at `qd` (see [`MotorDrive`]).
    ///
    /// With `tau_0 = n kt V / R` (ideal stall torque) and `c = n^2 kt ke / R` (ideal back-EMF
    /// damping), `tau_i = tau_0 - c qd` and the branches are, all continuous in `qd`:
    /// - motoring: `eta (tau_0 - c qd)`;
    /// - back-driven: `(tau_0 - c qd) / eta_b` (with `eta_b` at least [`STICK_EFFICIENCY`]);
    /// - a load pushing the joint against the stall torque: the stick, a steep damper
    ///   `eta tau_0 - (c / STICK_EFFICIENCY) qd` rising from the motoring torque at rest,
    ///   until it meets the back-drive branch. This is the small speed band over which the
    ///   two efficiencies blend; explicit, its slope would be far beyond what a 1 ms step
    ///   can carry, implicit it is stable.
    ///
    /// Efficiencies follow the direction of motion (of the motor's torque at rest).
    pub fn drive(&self, voltage_v: f64, qd: f64) -> MotorDrive {
        self.branch(voltage_v, qd, false).0
    }

    /// As [`DcMotor::drive`], for one simulation step. A joint whose speed has just crossed
    /// zero into the back-drive side enters the stick whatever its speed, and stays there
    /// while the stick is still braking that crossing's momentum (the speed at least halving
    /// each step); only then does the stick hand over to the back-drive branch if the load
    /// exceeds the holding force. Otherwise a load inside the holding band would bounce
    /// between the motoring branch and the back-drive branch, whose zero-speed torque throws
    /// it back across zero.
    pub fn drive_step(&self, state: &mut GearState, voltage_v: f64, qd: f64) -> MotorDrive {
        let against_motor = qd * voltage_v < 0.0;
        let force_stick = against_motor
            && match state.previous_qd {
                None => true,
                Some(p) => p * voltage_v >= 0.0 || (state.stuck && qd.abs() < 0.5 * p.abs()),
            };
        let (drive, stuck) = self.branch(voltage_v, qd, force_stick);
        state.previous_qd = Some(qd);
        state.stuck = stuck;
        drive
    }

    /// The active branch, and whether it is the stick.
    fn branch(&self, voltage_v: f64, qd: f64, force_stick: bool) -> (MotorDrive, bool) {
        // Total where `f64::clamp` panics (negative or NaN supply in an unvalidated file).
        let v = saturate(voltage_v, self.supply_voltage_v);
        let n = self.gear_ratio;
        let kt = self.torque_constant_nm_per_a;
        let ideal = MotorDrive {
            torque_nm: n * kt * v / self.resistance_ohm,
            damping_nm_s: n * n * kt * self.back_emf_v_s_per_rad / self.resistance_ohm,
        };
        let stall = ideal.torque_nm;
        if ideal.at(qd) * qd > 0.0 {
            return (ideal.scaled(self.efficiency(qd > 0.0)), false);
        }
        if qd == 0.0 && stall != 0.0 {
            // From rest the motor is taken to win; a load that wins is caught by the stick
            // on the next step, a stick taken here would delay every start by a step.
            return (ideal.scaled(self.efficiency(stall > 0.0)), false);
        }
        // Back-driven, at the no-load speed, or at rest unpowered.
        let eta_b = if qd != 0.0 {
            self.backdrive_efficiency(qd > 0.0)
        } else {
            // At rest unpowered: the stiffer direction until motion picks one.
            self.backdrive_efficiency(true)
                .min(self.backdrive_efficiency(false))
        }
        .max(STICK_EFFICIENCY);
        let back = ideal.scaled(1.0 / eta_b);
        if qd * stall > 0.0 || stall == 0.0 {
            // Beyond the no-load speed, or unpowered: no stall torque to stick against.
            return (back, false);
        }
        let stick = MotorDrive {
            torque_nm: self.efficiency(stall > 0.0) * stall,
            damping_nm_s: ideal.damping_nm_s / STICK_EFFICIENCY,
        };
        if force_stick || stick.at(qd).abs() < back.at(qd).abs() {
            (stick, true)
        } else {
            (back, false)
        }
    }

    /// Joint torque for a voltage command at joint velocity `qd` [rad/s or m/s] [N m or N].
    pub fn joint_torque(&self, voltage_v: f64, qd: f64) -> f64 {
        self.drive(voltage_v, qd).at(qd)
    }

    /// Rotor inertia seen at the joint [kg m^2 or kg].
    pub fn reflected_inertia(&self) -> f64 {
        self.rotor_inertia_kg_m2 * self.gear_ratio * self.gear_ratio
    }
}

/// Run-time state of a DC motor's gear.
#[derive(Clone, Debug, Default)]
pub struct GearState {
    /// Joint speed at the start of the previous step [rad/s or m/s]; `None` before the first.
    pub previous_qd: Option<f64>,
    /// Whether the previous step was in the stick.
    pub stuck: bool,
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
        // Total: a negative or NaN speed, torque or step limits nothing instead of panicking.
        *target += saturate(setpoint - *target, max_move);
        let error = *target - q;
        let drive = if error.abs() <= self.deadband {
            0.0
        } else {
            self.stiffness * error
        };
        saturate(drive - self.damping * qd, self.max_torque)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The SCARA's joint 1 motor: stall 12 N m, no-load 4.8 rad/s at 12 V, c = 3.125 N m s/rad.
    fn motor(eta_positive: f64, eta_negative: f64) -> DcMotor {
        DcMotor {
            supply_voltage_v: 12.0,
            resistance_ohm: 2.0,
            torque_constant_nm_per_a: 0.025,
            back_emf_v_s_per_rad: 0.025,
            rotor_inertia_kg_m2: 3e-6,
            gear_ratio: 100.0,
            efficiency_positive: eta_positive,
            efficiency_negative: eta_negative,
            backdrive_efficiency_positive: None,
            backdrive_efficiency_negative: None,
        }
    }

    const C: f64 = 3.125;

    fn ideal(volts: f64, qd: f64) -> f64 {
        1.25 * volts - C * qd
    }

    #[test]
    fn default_backdrive_efficiency_is_two_minus_one_over_eta_clipped() {
        let m = motor(0.8, 0.4);
        assert!((m.backdrive_efficiency(true) - 0.75).abs() < 1e-12);
        assert_eq!(m.backdrive_efficiency(false), 0.0);
        let given = DcMotor {
            backdrive_efficiency_negative: Some(0.3),
            ..m
        };
        assert_eq!(given.backdrive_efficiency(false), 0.3);
    }

    #[test]
    fn motoring_and_backdriven_branches_follow_the_power_flow() {
        let m = motor(0.85, 0.7);
        // Motoring both ways.
        assert!((m.joint_torque(3.0, 1.0) - 0.85 * ideal(3.0, 1.0)).abs() < 1e-12);
        assert!((m.joint_torque(-3.0, -1.0) - 0.7 * ideal(-3.0, -1.0)).abs() < 1e-12);
        // Unpowered and moving: back-driven, braking through 1 / eta_b.
        let eta_b = 2.0 - 1.0 / 0.85;
        assert!((m.joint_torque(0.0, 0.5) - ideal(0.0, 0.5) / eta_b).abs() < 1e-12);
        let eta_b = 2.0 - 1.0 / 0.7;
        assert!((m.joint_torque(0.0, -0.5) - ideal(0.0, -0.5) / eta_b).abs() < 1e-12);
        // Beyond the no-load speed (1.2 rad/s at 3 V) the load drives the motor.
        let eta_b = 2.0 - 1.0 / 0.85;
        assert!((m.joint_torque(3.0, 2.0) - ideal(3.0, 2.0) / eta_b).abs() < 1e-12);
        // A load pushing back against the motor, well past the stick band.
        let eta_b = 2.0 - 1.0 / 0.7;
        assert!((m.joint_torque(3.0, -0.5) - ideal(3.0, -0.5) / eta_b).abs() < 1e-12);
    }

    #[test]
    fn at_rest_the_gear_holds_loads_between_the_two_branches() {
        let m = motor(0.85, 0.7);
        let (stall, eta_b) = (1.25 * 3.0, 2.0 - 1.0 / 0.7);
        assert!((m.joint_torque(3.0, 0.0) - 0.85 * stall).abs() < 1e-12);
        // The stick rises steeply and hands over to the back-drive branch within 1e-3 rad/s.
        let tiny = m.joint_torque(3.0, -1e-6);
        assert!(tiny > 0.85 * stall && tiny < stall / eta_b, "{tiny}");
        let handed = m.joint_torque(3.0, -1e-3);
        assert!(
            (handed - ideal(3.0, -1e-3) / eta_b).abs() < 1e-12,
            "{handed}"
        );
    }

    /// Scans `[from, to]` in `points` steps; returns the steepest descent [torque per speed].
    fn scan(m: &DcMotor, volts: f64, from: f64, to: f64, points: usize) -> f64 {
        let step = (to - from) / points as f64;
        let mut prev = m.joint_torque(volts, from);
        let mut worst: f64 = 0.0;
        for k in 1..=points {
            let qd = from + k as f64 * step;
            let tau = m.joint_torque(volts, qd);
            assert!(
                tau <= prev + 1e-9,
                "torque rises at {volts} V, {qd} rad/s: {prev} -> {tau}"
            );
            worst = worst.max((prev - tau) / step);
            prev = tau;
        }
        worst
    }

    #[test]
    fn torque_is_continuous_and_never_increases_with_speed() {
        for (ep, en) in [(0.85, 0.7), (0.5, 0.5), (1.0, 1.0), (0.6, 0.9)] {
            let m = motor(ep, en);
            for volts in [-12.0, -3.0, -0.01, 0.0, 0.01, 3.0, 12.0] {
                let no_load = volts / 2.5;
                scan(&m, volts, -6.0, 6.0, 120_000);
                // No jump at rest or at the no-load speed: the steepest slope is the stick's
                // damper, finite.
                for centre in [0.0, no_load] {
                    let worst = scan(&m, volts, centre - 2e-3, centre + 2e-3, 400_000);
                    assert!(
                        worst <= 1.001 * C / STICK_EFFICIENCY,
                        "slope {worst} near {centre} rad/s at {volts} V ({ep}, {en})"
                    );
                }
            }
        }
    }

    #[test]
    fn a_self_locking_gear_is_a_stiff_damper_when_unpowered() {
        let m = motor(0.5, 0.5);
        let d = m.drive(0.0, -0.01);
        assert_eq!(d.torque_nm, 0.0);
        assert!((d.damping_nm_s - C / STICK_EFFICIENCY).abs() < 1e-6);
        // Lowering under power: it moves at the no-load speed, no faster.
        let no_load = -3.0 / 2.5;
        assert!(
            (m.joint_torque(-3.0, no_load * 0.5) - 0.5 * ideal(-3.0, no_load * 0.5)).abs() < 1e-12
        );
        let beyond = m.drive(-3.0, no_load * 1.01);
        assert!((beyond.damping_nm_s - C / STICK_EFFICIENCY).abs() < 1e-6);
    }

    #[test]
    fn a_lossless_gear_is_the_ideal_transmission() {
        let m = motor(1.0, 1.0);
        for volts in [-5.0, 0.0, 5.0] {
            for qd in [-3.0, -1e-4, 0.0, 1e-4, 3.0] {
                let tau = m.joint_torque(volts, qd);
                assert!(
                    (tau - ideal(volts, qd)).abs() < 1e-12,
                    "{volts} V {qd}: {tau}"
                );
            }
        }
    }
}
