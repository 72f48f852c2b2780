//! A 50 Hz robot-driver loop around any [`Controller`] (here the
//! [`Asmc`]): read the joint state and the wrist wrench, step the
//! controller, turn `q̈c` into joint velocity commands with a
//! [`VelocityCommand`] (the pure integrator of §4.6.1 within the joints'
//! limits), and on any fault ramp the command down to rest within the same
//! limits. Copy it and replace [`FakeRobot`] with your robot's I/O.
//!
//! ```text
//! cargo run -p asmc-core --example driver_loop
//! ```
//!
//! The fake robot here is the double integrator of the tests with a spring
//! surface under the tool, so the example runs anywhere.

use std::time::{Duration, Instant};

use asmc_core::asmc::{Asmc, Config};
use asmc_core::command::{CommandLimits, VelocityCommand};
use asmc_core::tick::{Input, Phase};
use asmc_core::{Chain, Controller};
use nalgebra::{SVector, Vector3, Vector6};

const N: usize = 7;

/// What a driver talks to: joint state in, joint velocities out, and a
/// wrench sensor already expressed at the tool frame (crate conventions:
/// the wrench of the environment on the tool, tool axes).
trait Robot {
    fn joint_state(&mut self) -> (SVector<f64, N>, SVector<f64, N>);
    fn tool_wrench(&mut self) -> Vector6<f64>;
    fn command_velocities(&mut self, qd: &SVector<f64, N>);
    fn stop(&mut self);
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
    let chain = Chain::<N>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
    let config = Config::sawyer();
    let mut robot = FakeRobot::new(chain.clone(), config.posture.q0, -0.004);
    let ctl = Asmc::new(chain.clone(), config)?;
    // Your arm's acceleration limits (not in its URDF), rad/s²; the velocity
    // limits are the URDF's.
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(8.0), None);
    let realtime = std::env::args().any(|a| a == "--realtime");
    drive(
        ctl,
        VelocityCommand::new(limits, config.ts)?,
        &mut robot,
        realtime,
    )
}

/// The loop, for any controller.
fn drive<C: Controller<N>>(
    mut ctl: C,
    mut command: VelocityCommand<N>,
    robot: &mut impl Robot,
    realtime: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let ts = ctl.period();
    // Hold the start pose in x, y, γ; z, α, β are level 1's.
    let (q, qd) = robot.joint_state();
    let hold = ctl.chain().kinematics(&q, &qd)?.pose_vector();
    let period = Duration::from_secs_f64(ts);
    let mut next = Instant::now();
    // Start from the command the arm holds (at rest here).
    command.hold(&SVector::zeros())?;
    for tick in 0..(6.0 / ts) as usize {
        let (q, qd) = robot.joint_state();
        let wrench = robot.tool_wrench();
        let out = match ctl.step(&Input::new(q, qd, wrench, hold)) {
            Ok(out) => out,
            Err(fault) => {
                // Stop: ramp the command to rest within the limits.
                while !command.at_rest() {
                    robot.command_velocities(command.stop());
                }
                robot.stop();
                return Err(format!("stopped at tick {tick}: {fault}").into());
            }
        };
        robot.command_velocities(command.update(&out.qdd)?);
        if tick % 25 == 0 {
            let phase = match out.diagnostics.phase {
                Phase::Approach => "approach",
                Phase::Contact => "contact",
            };
            println!(
                "t = {:4.2} s  {phase:<8}  Fz = {:7.2} N  Fα = {:6.3}  Fβ = {:6.3} N·m  W̄z = {:.4}",
                tick as f64 * ts,
                wrench[2],
                wrench[3],
                wrench[4],
                out.diagnostics.weights[0]
            );
        }
        if realtime {
            next += period;
            std::thread::sleep(next.saturating_duration_since(Instant::now()));
        }
    }
    robot.stop();
    Ok(())
}

/// A stand-in robot: velocity commands integrate exactly, a spring surface
/// (8.6 kN/m, 27 N·m/rad) lies `gap` below the tool (negative: below).
struct FakeRobot {
    chain: Chain<N>,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    height: f64,
}

impl FakeRobot {
    fn new(chain: Chain<N>, q: SVector<f64, N>, gap: f64) -> Self {
        let z = chain.pose(&q).map(|p| p.position.z).unwrap_or(0.0);
        Self {
            chain,
            q,
            qd: SVector::zeros(),
            height: z + gap,
        }
    }
}

impl Robot for FakeRobot {
    fn joint_state(&mut self) -> (SVector<f64, N>, SVector<f64, N>) {
        (self.q, self.qd)
    }

    fn tool_wrench(&mut self) -> Vector6<f64> {
        let Ok(pose) = self.chain.pose(&self.q) else {
            return Vector6::zeros();
        };
        let depth = self.height - pose.position.z;
        if depth <= 0.0 {
            return Vector6::zeros();
        }
        let r = pose.rotation.matrix();
        let f = r.transpose() * Vector3::new(0.0, 0.0, 8600.0 * depth);
        let t = r.transpose() * (r.column(2).cross(&Vector3::new(0.0, 0.0, -1.0)) * 27.0);
        Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
    }

    fn command_velocities(&mut self, qd: &SVector<f64, N>) {
        self.qd = *qd;
        self.q += qd * 0.02;
    }

    fn stop(&mut self) {
        self.qd = SVector::zeros();
    }
}
