//! A 50 Hz robot-driver loop around any [`Controller`] (here the
//! [`Asmc`]), through the crate's [`Driver`]: each cycle, read the joint
//! state and the wrist sensor's raw reading with their ages, and send the
//! command the driver's tick gives — the ages checked, the reading through
//! the wrench pipeline (bias, the tool's weight at this orientation, sensor
//! → tool frame), the controller's tick, `q̈c` integrated into joint
//! velocities within the joints' limits, and on any fault a ramp to rest
//! within the same limits. The driver tares the sensor over its first
//! 25 readings, the arm at rest. Copy it and replace [`FakeRobot`] with
//! your robot's I/O.
//!
//! ```text
//! cargo run -p asmc-core --example driver_loop
//! ```
//!
//! The fake robot here is the double integrator of the tests with a spring
//! surface under the tool and a sensor 60 mm above the tool tip, turned
//! 30° about it, carrying a 0.35 kg tool, with a bias, so the example runs
//! anywhere.

use std::time::{Duration, Instant};

use asmc_core::asmc::{Asmc, Config};
use asmc_core::command::CommandLimits;
use asmc_core::driver::{Driver, DriverConfig, Reading, Status, WrenchReading};
use asmc_core::tick::Phase;
use asmc_core::wrench::{PipelineConfig, ToolLoad};
use asmc_core::{Chain, Controller};
use nalgebra::{Rotation3, SVector, Vector3, Vector6};

const N: usize = 7;

/// What a driver talks to: joint state in (with its age), the wrist
/// sensor's raw reading (with its age), joint velocities out.
trait Robot {
    /// `(q, qd, age)`: rad, rad/s, s.
    fn joint_state(&mut self) -> (SVector<f64, N>, SVector<f64, N>, f64);
    /// `(raw, age)`: the sensor's reading in its own frame, N and N·m, s.
    fn sensor(&mut self) -> (Vector6<f64>, f64);
    fn command_velocities(&mut self, qd: &SVector<f64, N>);
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
    let chain = Chain::<N>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
    let config = Config::sawyer();
    let sensor = sensor();
    let mut robot = FakeRobot::new(chain.clone(), config.posture.q0, -0.004, sensor);
    // Your arm's acceleration limits (not in its URDF), rad/s²; the velocity
    // limits are the URDF's.
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(8.0), None);
    // What the driver knows of the sensor: its mount and its tool (e.g.
    // from a calibration), not its bias: it tares over 25 readings first.
    let pipeline = PipelineConfig {
        bias: Vector6::zeros(),
        ..sensor
    };
    let mut driver_config = DriverConfig::new(limits, pipeline, config.ts);
    driver_config.tare_ticks = 25;
    let driver = Driver::new(Asmc::new(chain, config)?, driver_config)?;
    let realtime = std::env::args().any(|a| a == "--realtime");
    drive(driver, &mut robot, realtime)
}

/// The sensor of the fake robot.
fn sensor() -> PipelineConfig {
    PipelineConfig {
        mount_rotation: *Rotation3::from_axis_angle(
            &Vector3::z_axis(),
            std::f64::consts::FRAC_PI_6,
        )
        .matrix(),
        mount_translation: Vector3::new(0.0, 0.0, -0.06),
        load: ToolLoad {
            mass: 0.35,
            com: Vector3::new(0.0, 0.0, 0.03),
        },
        bias: Vector6::new(1.2, -0.8, 2.5, 0.03, -0.02, 0.01),
        ..PipelineConfig::default()
    }
}

/// The loop, for any controller.
fn drive<C: Controller<N>>(
    mut driver: Driver<C, N>,
    robot: &mut impl Robot,
    realtime: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let ts = driver.controller().period();
    // Hold the start pose in x, y, γ; z, α, β are level 1's.
    let (q, _, _) = robot.joint_state();
    let hold = driver.controller().chain().pose(&q)?.to_vector();
    let period = Duration::from_secs_f64(ts);
    let mut next = Instant::now();
    // Start from the command the arm holds (at rest here).
    driver.hold(&SVector::zeros())?;
    for tick in 0..(6.0 / ts) as usize {
        let (q, qd, state_age) = robot.joint_state();
        let (raw, wrench_age) = robot.sensor();
        let reading = Reading {
            state_age,
            wrench_age,
            ..Reading::new(q, qd, WrenchReading::Sensor(raw), hold)
        };
        let t = driver.tick(&reading);
        robot.command_velocities(&t.command);
        match t.status {
            Status::Stopping(_) => continue, // ramping to rest
            Status::Stopped(stop) => return Err(format!("stopped at tick {tick}: {stop}").into()),
            Status::Taring | Status::Running => {}
        }
        if let (Some(out), Some(w)) = (t.output, t.wrench)
            && tick % 25 == 0
        {
            let phase = match out.diagnostics.phase {
                Phase::Approach => "approach",
                Phase::Contact => "contact",
            };
            println!(
                "t = {:4.2} s  {phase:<8}  Fz = {:7.2} N  Fα = {:6.3}  Fβ = {:6.3} N·m  W̄z = {:.4}",
                tick as f64 * ts,
                w[2],
                w[3],
                w[4],
                out.diagnostics.weights[0]
            );
        }
        if realtime {
            next += period;
            std::thread::sleep(next.saturating_duration_since(Instant::now()));
        }
    }
    println!(
        "tared bias: {:.3?} (the sensor's: {:.3?})",
        driver.pipeline().config().bias.as_slice(),
        sensor().bias.as_slice()
    );
    Ok(())
}

/// A stand-in robot: velocity commands integrate exactly, a spring surface
/// (8.6 kN/m, 27 N·m/rad) lies `gap` below the tool (negative: below), and
/// the wrist sensor reads what the environment and the tool's weight put on
/// it, in its own frame, plus its bias.
struct FakeRobot {
    chain: Chain<N>,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    height: f64,
    sensor: PipelineConfig,
}

impl FakeRobot {
    fn new(chain: Chain<N>, q: SVector<f64, N>, gap: f64, sensor: PipelineConfig) -> Self {
        let z = chain.pose(&q).map(|p| p.position.z).unwrap_or(0.0);
        Self {
            chain,
            q,
            qd: SVector::zeros(),
            height: z + gap,
            sensor,
        }
    }

    /// The environment's wrench on the tool (tool axes, about the tool
    /// tip), and the tool's orientation.
    fn contact(&self) -> (Vector6<f64>, Rotation3<f64>) {
        let Ok(pose) = self.chain.pose(&self.q) else {
            return (Vector6::zeros(), Rotation3::identity());
        };
        let depth = self.height - pose.position.z;
        if depth <= 0.0 {
            return (Vector6::zeros(), pose.rotation);
        }
        let r = pose.rotation.matrix();
        let f = r.transpose() * Vector3::new(0.0, 0.0, 8600.0 * depth);
        let t = r.transpose() * (r.column(2).cross(&Vector3::new(0.0, 0.0, -1.0)) * 27.0);
        (Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z), pose.rotation)
    }
}

impl Robot for FakeRobot {
    fn joint_state(&mut self) -> (SVector<f64, N>, SVector<f64, N>, f64) {
        (self.q, self.qd, 0.004)
    }

    fn sensor(&mut self) -> (Vector6<f64>, f64) {
        let (w, rotation) = self.contact();
        let s = &self.sensor;
        // The environment's wrench moved to the sensor (the inverse of the
        // pipeline's step 3), the tool's weight at this orientation, the bias.
        let sensor_from_tool = Rotation3::from_matrix_unchecked(s.mount_rotation).inverse();
        let (f, t) = (
            Vector3::new(w[0], w[1], w[2]),
            Vector3::new(w[3], w[4], w[5]),
        );
        let (f_s, t_s) = (
            sensor_from_tool * f,
            sensor_from_tool * (t - s.mount_translation.cross(&f)),
        );
        let g = (rotation * Rotation3::from_matrix_unchecked(s.mount_rotation)).inverse()
            * (s.load.mass * s.gravity);
        let tg = s.load.com.cross(&g);
        let raw = Vector6::new(f_s.x, f_s.y, f_s.z, t_s.x, t_s.y, t_s.z)
            + Vector6::new(g.x, g.y, g.z, tg.x, tg.y, tg.z)
            + s.bias;
        (raw, 0.001)
    }

    fn command_velocities(&mut self, qd: &SVector<f64, N>) {
        self.qd = *qd;
        self.q += qd * 0.02;
    }
}
