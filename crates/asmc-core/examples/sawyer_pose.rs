//! Tool pose and Jacobians of the Sawyer at the paper's home posture q0.
//!
//! ```text
//! cargo run -p asmc-core --example sawyer_pose [URDF] [q0 … q6]
//! ```
//!
//! Loads `urdf/sawyer.urdf` (or the given file), builds the chain
//! `right_arm_base_link → tool_tip` and prints what a controller tick uses.

use asmc_core::Chain;
use nalgebra::SVector;

/// Home posture q0 of the paper's §6.1 (rad).
const Q0: [f64; 7] = [0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let urdf = args
        .next()
        .unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf").into());
    let rest: Vec<f64> = args.map(|a| a.parse()).collect::<Result<_, _>>()?;
    let q = match rest.len() {
        0 => SVector::<f64, 7>::from(Q0),
        7 => SVector::<f64, 7>::from_iterator(rest),
        n => return Err(format!("give 7 joint positions, not {n}").into()),
    };

    let chain = Chain::<7>::from_urdf_file(&urdf, "right_arm_base_link", "tool_tip")?;
    let k = chain.kinematics(&q, &SVector::zeros())?;
    let j = k.analytic_jacobian()?;
    let p = k.pose_vector();

    println!("URDF        {urdf}");
    println!(
        "chain       {} -> {} ({} joints)",
        chain.base_link(),
        chain.tip_link(),
        chain.joints().len()
    );
    println!("q (rad)     {}", row(q.as_slice()));
    println!("position    x {:.4}  y {:.4}  z {:.4} m", p[0], p[1], p[2]);
    println!(
        "RPY         alpha {:.4}  beta {:.4}  gamma {:.4} rad   (R = Rx Ry Rz)",
        p[3], p[4], p[5]
    );
    let z = k.pose.rotation.matrix().column(2);
    println!("tool z axis {} (base frame)", row(z.as_slice()));
    let manipulability = (k.jacobian_base * k.jacobian_base.transpose())
        .determinant()
        .sqrt();
    println!("manipulability sqrt(det(J0 J0^T)) = {manipulability:.5}");
    println!("analytic Jacobian J = L R Jn, p_dot = J q_dot:");
    for (r, label) in ["x", "y", "z", "alpha", "beta", "gamma"].iter().enumerate() {
        let values: Vec<f64> = j.row(r).iter().copied().collect();
        println!("  {label:<6}{}", row(&values));
    }
    println!("joint limits (rad):");
    for joint in chain.joints() {
        let l = joint.limits;
        println!(
            "  {:<9} [{:>7.4}, {:>7.4}]  {:.3} rad/s  {:>4.0} N·m",
            joint.name.as_str(),
            l.lower,
            l.upper,
            l.velocity,
            l.effort
        );
    }
    Ok(())
}

fn row(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v:8.4}")).collect()
}
