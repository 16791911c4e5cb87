//! Gear efficiency follows the power flow: single-DoF rigs (a lead-screw carriage lifted
//! against gravity, a gearmotor turning a flywheel) simulated as arms, against the closed forms
//! of the motor-plus-gear model. With `c = n^2 kt ke / R` (back-EMF damping at the joint),
//! `tau_0 = n kt V / R` (stall torque), viscous `b` and Coulomb `Fc`:
//! - motoring: `J qdd = eta (tau_0 - c qd) - b qd - Fc sgn qd`;
//! - back-driven: `J qdd = (tau_0 - c qd) / eta_b - b qd - Fc sgn qd + load`;
//! - so each stretch is first order, with `T = J / (eta c + b)` or `J / (c / eta_b + b)`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::plant::Plant;
use plantbench::scenario::robot::RobotDescription;
use plantbench::sim::{ArmOptions, ArmPlant};

const G: f64 = 9.81;

/// A base and one moving link on a joint along / about +z.
fn urdf(kind: &str, mass_kg: f64, izz: f64) -> String {
    format!(
        r#"<robot name="rig">
  <link name="base"><inertial><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="drive" type="{kind}"><parent link="base"/><child link="load"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-100" upper="100" effort="1000" velocity="100"/></joint>
  <link name="load"><inertial><origin xyz="0 0 0"/><mass value="{mass_kg}"/>
    <inertia ixx="{izz}" iyy="{izz}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>"#
    )
}

fn rig(kind: &str, mass_kg: f64, izz: f64, actuator: &str, friction: &str) -> ArmPlant {
    rig_with(kind, mass_kg, izz, actuator, friction, 1)
}

/// As `rig`, with `solver_iterations` multibody substeps per 1 ms step.
fn rig_with(
    kind: &str,
    mass_kg: f64,
    izz: f64,
    actuator: &str,
    friction: &str,
    solver_iterations: usize,
) -> ArmPlant {
    let dir = common::tempdir();
    common::write(dir.path(), "rig.urdf", &urdf(kind, mass_kg, izz));
    let sidecar = format!(
        "name = \"rig\"\nurdf = \"rig.urdf\"\n[[joints]]\njoint = \"drive\"\ninput = \"v\"\n\
         output = \"q\"\nactuator = {{ kind = \"dc_motor\", {actuator} }}\n\
         friction = {{ {friction} }}\nsensor = {{ kind = \"ideal\" }}\n"
    );
    let path = common::write(dir.path(), "rig.toml", &sidecar);
    let robot = RobotDescription::load(&path).expect("rig loads");
    let options = ArmOptions {
        physics_dt_secs: 1e-3,
        sample_time_secs: 1e-3,
        solver_iterations,
        ..ArmOptions::default()
    };
    ArmPlant::new(robot, options).expect("rig builds")
}

/// Joint speed after each 1 ms step at `volts(t)`.
fn speeds(plant: &mut ArmPlant, steps: usize, volts: &dyn Fn(f64) -> f64) -> Vec<f64> {
    (0..steps)
        .map(|k| {
            plant.step(&[volts(k as f64 * 1e-3)]).expect("step");
            plant.joint_state().1[0]
        })
        .collect()
}

fn mean_of_last(v: &[f64], n: usize) -> f64 {
    v[v.len() - n..].iter().sum::<f64>() / n as f64
}

// ---- The lead screw: a 2 mm lead (n = 3141.59 rad/m) lifting a 2 kg carriage. ----

const SCREW_N: f64 = 3141.59;
const SCREW_R: f64 = 3.0;
const SCREW_K: f64 = 0.01;
const CARRIAGE_KG: f64 = 2.0;
const SCREW_VISCOUS: f64 = 5.0;
const SCREW_COULOMB: f64 = 2.0;
const SCREW_FRICTION: &str =
    "viscous = 5.0, coulomb_positive = 2.0, coulomb_negative = 2.0, smoothing_velocity = 0.001";

fn screw_actuator(eta: f64, backdrive: &str) -> String {
    format!(
        "supply_voltage_v = 12.0, resistance_ohm = {SCREW_R}, torque_constant_nm_per_a = {SCREW_K}, \
         back_emf_v_s_per_rad = {SCREW_K}, rotor_inertia_kg_m2 = 1.0e-6, gear_ratio = {SCREW_N}, \
         efficiency_positive = {eta}, efficiency_negative = {eta}{backdrive}"
    )
}

fn screw(eta: f64, backdrive: &str) -> ArmPlant {
    rig(
        "prismatic",
        CARRIAGE_KG,
        0.01,
        &screw_actuator(eta, backdrive),
        SCREW_FRICTION,
    )
}

/// Back-EMF damping at the joint [N s/m] and stall force per volt [N/V].
fn screw_c() -> f64 {
    SCREW_N * SCREW_N * SCREW_K * SCREW_K / SCREW_R
}
fn screw_force_per_volt() -> f64 {
    SCREW_N * SCREW_K / SCREW_R
}
fn screw_inertia() -> f64 {
    CARRIAGE_KG + 1.0e-6 * SCREW_N * SCREW_N
}

/// Closed-form speed of the carriage falling against a motor at `volts` (>= 0) through a
/// back-driven screw: `(tau_0 + c v) / eta_b + b v + Fc = m g` for the fall speed v.
fn fall_speed(volts: f64, eta_b: f64) -> f64 {
    let load = CARRIAGE_KG * G - SCREW_COULOMB - volts * screw_force_per_volt() / eta_b;
    -load / (screw_c() / eta_b + SCREW_VISCOUS)
}

#[test]
fn a_weight_back_drives_an_unpowered_screw_at_the_power_flow_speed() {
    // eta = 0.8: default back-drive efficiency 2 - 1/0.8 = 0.75; and one given explicitly.
    for (eta_b, backdrive) in [(0.75, ""), (0.4, ", backdrive_efficiency_negative = 0.4")] {
        let mut plant = screw(0.8, backdrive);
        let v = speeds(&mut plant, 400, &|_| 0.0);
        let measured = mean_of_last(&v, 50);
        let expected = fall_speed(0.0, eta_b);
        // What the motoring law eta n tau_m would give, as the old model did.
        let motoring_law = -(CARRIAGE_KG * G - SCREW_COULOMB) / (0.8 * screw_c() + SCREW_VISCOUS);
        let err = (measured / expected - 1.0).abs();
        println!(
            "eta_b {eta_b}: falls at {measured:.6} m/s, closed form {expected:.6} (rel. error \
             {err:.2e}); the motoring law would give {motoring_law:.6}"
        );
        // Measured 1.6e-6 (default) and 7.5e-7 (0.4): the bar is 2e-5.
        assert!(err < 2e-5, "fall speed {measured} vs {expected}");
        assert!((measured / motoring_law - 1.0).abs() > 0.3);

        // The fall from rest is first order with T = J / (c / eta_b + b) (the Coulomb band
        // is left aside: it is 0.001 m/s wide, 3 % of the fall speed).
        let t = screw_inertia() / (screw_c() / eta_b + SCREW_VISCOUS);
        let worst = v
            .iter()
            .enumerate()
            .map(|(k, &w)| {
                let time = (k + 1) as f64 * 1e-3;
                (w - expected * (1.0 - (-time / t).exp())).abs()
            })
            .fold(0.0, f64::max);
        println!(
            "  time constant {:.2} ms; worst speed error over the fall {:.2e} of the final speed",
            t * 1e3,
            worst / expected.abs()
        );
        // Measured 0.51 % (default) and 0.94 % (0.4), backward Euler's lag of half a step on
        // 27 and 14 ms and the Coulomb band at the start: the bar is 5 %.
        assert!(worst < 0.05 * expected.abs());
    }
}

#[test]
fn a_self_locking_screw_holds_its_load_unpowered() {
    // eta = 0.5: 2 - 1/0.5 = 0, the default is self-locking; also given explicitly.
    for backdrive in ["", ", backdrive_efficiency_negative = 0.0"] {
        let mut plant = screw(0.5, backdrive);
        let v = speeds(&mut plant, 1000, &|_| 0.0);
        let (q, _) = plant.joint_state();
        let creep = mean_of_last(&v, 100);
        // A back-drivable screw of the same forward efficiency would fall at this speed.
        let free = fall_speed(0.0, 0.5);
        println!(
            "self-locking: creeps at {creep:.3e} m/s, moved {:.3e} m in 1 s (back-drivable: \
             {free:.4} m/s)",
            q[0]
        );
        // Measured: creep -6.0e-6 m/s (m g STICK_EFFICIENCY / c), 6 um in 1 s. Bars: 6e-5 m/s,
        // 6e-5 m.
        assert!(
            creep.abs() < 6e-5 && q[0].abs() < 6e-5,
            "creep {creep}, moved {}",
            q[0]
        );
        assert!(creep.abs() < 1e-3 * free.abs());
    }
}

#[test]
fn a_stalled_motor_holds_a_load_up_to_its_back_drive_holding_force() {
    // eta = 0.8, eta_b = 0.75. At rest the motor at V cannot lift while eta tau_0 < m g, and
    // the weight cannot back-drive it while m g < tau_0 / eta_b (the tanh-smoothed Coulomb
    // friction vanishes at rest): 1.41 V < V < 2.34 V holds.
    let weight = CARRIAGE_KG * G;
    let lift_limit_v = weight / (0.8 * screw_force_per_volt());
    let hold_limit_v = 0.75 * weight / screw_force_per_volt();
    println!("holds between {hold_limit_v:.3} V and {lift_limit_v:.3} V");
    // Inside, where the motoring law (eta on every torque) lets the weight fall.
    for volts in [1.6, 1.9] {
        let mut plant = screw(0.8, "");
        let v = speeds(&mut plant, 500, &|_| volts);
        let held = mean_of_last(&v, 100);
        let motoring_law = -(weight - SCREW_COULOMB - 0.8 * volts * screw_force_per_volt())
            / (0.8 * screw_c() + SCREW_VISCOUS);
        println!(
            "{volts} V: creeps at {held:.3e} m/s (the motoring law would fall at \
             {motoring_law:.4})"
        );
        // Measured 1.9e-6 and 1.1e-6 m/s ((m g - eta tau_0) STICK_EFFICIENCY / c); bar 2e-5.
        assert!(held.abs() < 2e-5, "creep {held}");
        assert!(held.abs() < 1e-3 * motoring_law.abs());
    }

    // Below the band the weight wins and back-drives the motor at the closed-form speed.
    let mut plant = screw(0.8, "");
    let v = speeds(&mut plant, 400, &|_| 0.6);
    let measured = mean_of_last(&v, 50);
    let expected = fall_speed(0.6, 0.75);
    let err = (measured / expected - 1.0).abs();
    println!("0.6 V: falls at {measured:.6} m/s, closed form {expected:.6} (rel. error {err:.2e})");
    // Measured 1.4e-6; bar 1.4e-5.
    assert!(err < 1.4e-5);

    // Above it the motor lifts, motoring: eta (tau_0 - c v) = m g + Fc + b v.
    let mut plant = screw(0.8, "");
    let v = speeds(&mut plant, 700, &|_| 6.0);
    let measured = mean_of_last(&v, 50);
    let expected = (0.8 * 6.0 * screw_force_per_volt() - weight - SCREW_COULOMB)
        / (0.8 * screw_c() + SCREW_VISCOUS);
    let err = (measured / expected - 1.0).abs();
    println!("6 V: lifts at {measured:.6} m/s, closed form {expected:.6} (rel. error {err:.2e})");
    // Measured 1.7e-6; bar 2e-5.
    assert!(err < 2e-5);
}

// ---- The gearmotor: the SCARA's 100:1 motor turning a 0.05 kg m^2 flywheel. ----

const FLYWHEEL: f64 = 0.05;
const GEARMOTOR: &str = "supply_voltage_v = 12.0, resistance_ohm = 2.0, \
    torque_constant_nm_per_a = 0.025, back_emf_v_s_per_rad = 0.025, rotor_inertia_kg_m2 = 3.0e-6, \
    gear_ratio = 100.0, efficiency_positive = 0.85, efficiency_negative = 0.70";
const VISCOUS: f64 = 0.05;

/// One first-order stretch: from `w0` toward `w_inf` with time constant `t` [s].
fn first_order(w0: f64, w_inf: f64, t: f64, time: f64) -> f64 {
    w_inf + (w0 - w_inf) * (-time / t).exp()
}

#[test]
fn voltage_step_and_reversal_follow_the_first_order_closed_forms() {
    let j = FLYWHEEL + 3.0e-6 * 100.0 * 100.0;
    let c = 100.0 * 100.0 * 0.025 * 0.025 / 2.0;
    let stall = 100.0 * 0.025 * 6.0 / 2.0;
    let (eta_p, eta_n) = (0.85, 0.70);
    let eta_bp = 2.0 - 1.0 / eta_p;
    // +6 V from rest, motoring: T = J R / (eta n^2 kt ke + b R) = J / (eta c + b).
    let t_up = j / (eta_p * c + VISCOUS);
    let w_up = eta_p * stall / (eta_p * c + VISCOUS);
    // -6 V at 0.3 s (ten time constants): back-driven until it stops, braking through
    // 1 / eta_b+, then motoring negative through eta-.
    let t_brake = j / (c / eta_bp + VISCOUS);
    let w_brake = (-stall / eta_bp) / (c / eta_bp + VISCOUS);
    let w0 = first_order(0.0, w_up, t_up, 0.3);
    let stop_after = t_brake * ((w0 - w_brake) / -w_brake).ln();
    let t_down = j / (eta_n * c + VISCOUS);
    let w_down = -eta_n * stall / (eta_n * c + VISCOUS);
    let reference = |time: f64| {
        if time <= 0.3 {
            first_order(0.0, w_up, t_up, time)
        } else if time <= 0.3 + stop_after {
            first_order(w0, w_brake, t_brake, time - 0.3)
        } else {
            first_order(0.0, w_down, t_down, time - 0.3 - stop_after)
        }
    };
    // Braking through eta, as the old model did, stops after ln 2 time constants of eta c + b.
    let old_stop = (j / (eta_p * c + VISCOUS)) * 2f64.ln();
    println!(
        "T up {:.2} ms, brake {:.2} ms, down {:.2} ms; closed-form stop {:.2} ms after the \
         reversal (braking through eta instead of 1/eta_b: {:.2} ms)",
        t_up * 1e3,
        t_brake * 1e3,
        t_down * 1e3,
        stop_after * 1e3,
        old_stop * 1e3,
    );
    // Measured (1 and 4 substeps): worst speed error 1.6 % and 0.9 % of the +6 V speed (the
    // branch is picked once per 1 ms step, so the step that crosses zero brakes through
    // 1 / eta_b to its end; backward Euler lags half a substep), stop 0.34 and 0.09 ms late.
    // Bars: 10 % and 5 %, 1 ms and 0.5 ms (braking through eta would be 6.1 ms late).
    for (iterations, speed_bar, stop_bar_secs) in [(1, 0.10, 1e-3), (4, 0.05, 5e-4)] {
        let mut plant = rig_with(
            "revolute",
            1.0,
            FLYWHEEL,
            GEARMOTOR,
            "viscous = 0.05, coulomb_positive = 0.0, coulomb_negative = 0.0, \
             smoothing_velocity = 0.01",
            iterations,
        );
        // The voltage held over step k is the one at its start.
        let v = speeds(&mut plant, 700, &|t| {
            if t < 0.3 - 1e-9 {
                6.0
            } else {
                -6.0
            }
        });
        let worst = v
            .iter()
            .enumerate()
            .map(|(k, &w)| (w - reference((k + 1) as f64 * 1e-3)).abs())
            .fold(0.0, f64::max);
        // Where the speed crosses zero after the reversal, interpolated between samples.
        let k = (300..v.len()).find(|&k| v[k] <= 0.0).expect("stops");
        let crossing = (k as f64 + v[k - 1] / (v[k - 1] - v[k])) * 1e-3 - 0.3;
        println!(
            "{iterations} substeps: stops {:.2} ms after the reversal; worst speed error \
             {:.2e} of {w_up:.4} rad/s",
            crossing * 1e3,
            worst / w_up
        );
        assert!(worst < speed_bar * w_up, "worst speed error {worst}");
        assert!(
            (crossing - stop_after).abs() < stop_bar_secs,
            "stop at {crossing}"
        );
        assert!(
            ((v[299] / w_up) - 1.0).abs() < 1e-3,
            "+6 V speed {}",
            v[299]
        );
        let last = v[v.len() - 1];
        assert!(
            (last / w_down - 1.0).abs() < 1e-2,
            "-6 V speed {last} vs {w_down}"
        );
    }
}
