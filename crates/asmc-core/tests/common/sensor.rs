//! What a wrist force/torque sensor reads, from the tool's statics: the
//! reference the wrench pipeline is tested against.

use asmc_core::wrench::ToolLoad;
use nalgebra::{Rotation3, Vector3, Vector6};

pub fn split(w: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(w[0], w[1], w[2]),
        Vector3::new(w[3], w[4], w[5]),
    )
}

pub fn join(f: Vector3<f64>, t: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(f[0], f[1], f[2], t[0], t[1], t[2])
}

/// What the sensor reads: the tool's free body in equilibrium. Forces on
/// the tool: the sensor's `(−f_s, −τ_s)` at the sensor origin, its weight
/// at the centre of mass, the environment's `(f_e, τ_e)` at the tool
/// origin; they sum to zero. All of it in base axes about the base origin,
/// then the sensor's reading (the load on it, `f_s`, `τ_s`) in sensor axes.
#[allow(clippy::too_many_arguments)]
pub fn sensor_reading(
    base_from_tool: &Rotation3<f64>,
    tool_origin: &Vector3<f64>,
    tool_from_sensor: &Rotation3<f64>,
    sensor_in_tool: &Vector3<f64>,
    load: &ToolLoad,
    gravity: &Vector3<f64>,
    env_in_tool: &Vector6<f64>,
    bias: &Vector6<f64>,
) -> Vector6<f64> {
    let base_from_sensor = base_from_tool * tool_from_sensor;
    let sensor_origin = tool_origin + base_from_tool * sensor_in_tool;
    let com = sensor_origin + base_from_sensor * load.com;
    let (fe_t, te_t) = split(env_in_tool);
    let (fe, te) = (base_from_tool * fe_t, base_from_tool * te_t);
    let weight = load.mass * gravity;
    // Σ forces: −f_s + weight + f_e = 0; Σ moments about the base origin:
    // −τ_s − sensor_origin × f_s + com × weight + te + tool_origin × fe = 0.
    let fs = weight + fe;
    let ts = com.cross(&weight) + te + tool_origin.cross(&fe) - sensor_origin.cross(&fs);
    let sensor_from_base = base_from_sensor.inverse();
    join(sensor_from_base * fs, sensor_from_base * ts) + bias
}
