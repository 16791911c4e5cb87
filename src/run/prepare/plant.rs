//! The plants a scenario's robot file describes, built with the scenario's simulation
//! settings.

use super::super::budget::PlantShape;
use crate::engine::streams::RecordStreams;
use crate::error::Result;
use crate::plant::Plant;
use crate::scenario::robot::Robot;
use crate::scenario::schema::{DriveSpec, ScenarioFile, SimulationSpec};
use crate::sim::{ArmOptions, ArmPlant, Drive, ServomotorPlant, TendonOptions, TendonPlant};

/// What the resource estimate needs of the plant: channels, physics steps per sample and
/// what the recording draws each sample.
pub(crate) fn plant_shape(robot: &Robot, sim: &SimulationSpec, probe: &dyn Plant) -> PlantShape {
    let count = |n: usize| u64::try_from(n).unwrap_or(u64::MAX);
    let steps_per_sample = match robot {
        // Stepped exactly once per sample, no physics engine.
        Robot::Servomotor(_) => 0,
        Robot::Arm(_) | Robot::Tendon(_) => (sim.sample_time_secs / sim.physics_dt_secs)
            .round()
            .max(1.0) as u64,
    };
    let (links, overlays, points) = probe.scene().map_or((0, 0, 0), |s| {
        let overlays = s.overlays();
        (
            s.link_poses().len(),
            overlays.len(),
            overlays.iter().map(|o| o.points.len()).sum(),
        )
    });
    PlantShape {
        inputs: count(probe.inputs().len()),
        outputs: count(probe.outputs().len()),
        steps_per_sample,
        scene_links: count(links),
        scene_overlays: count(overlays),
        scene_points: count(points),
    }
}

/// A fresh plant of `robot` as the scenario's `[simulation]` sets it up.
pub(crate) fn build(
    robot: &Robot,
    file: &ScenarioFile,
    initial_positions: &[(String, f64)],
    streams: &RecordStreams,
) -> Result<Box<dyn Plant>> {
    let sim = &file.simulation;
    Ok(match robot {
        Robot::Arm(arm) => Box::new(ArmPlant::new(
            arm.clone(),
            arm_options(file, initial_positions).with_streams(streams),
        )?),
        Robot::Tendon(t) => Box::new(TendonPlant::new(
            t.clone(),
            TendonOptions {
                physics_dt_secs: sim.physics_dt_secs,
                solver_iterations: sim.solver_iterations,
                sample_time_secs: sim.sample_time_secs,
                gravity_m_s2: sim.gravity_m_s2,
                ..TendonOptions::default()
            }
            .with_streams(streams),
        )?),
        Robot::Servomotor(s) => Box::new(ServomotorPlant::new(
            s.clone(),
            sim.sample_time_secs,
            streams,
        )?),
    })
}

/// Arm plant options of a scenario.
fn arm_options(file: &ScenarioFile, initial_positions: &[(String, f64)]) -> ArmOptions {
    let sim = &file.simulation;
    {
        ArmOptions {
            physics_dt_secs: sim.physics_dt_secs,
            solver_iterations: sim.solver_iterations,
            sample_time_secs: sim.sample_time_secs,
            gravity_m_s2: sim.gravity_m_s2,
            drive: match sim.drive {
                DriveSpec::Actuators => Drive::Actuators,
                DriveSpec::Torque => Drive::Torque,
            },
            locked_joints: sim.locked_joints.clone(),
            initial_positions: initial_positions.to_vec(),
            output_velocities: sim.output_velocities,
            ..ArmOptions::default()
        }
    }
}
