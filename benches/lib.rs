//! Shared set-up of the criterion benches: the Sawyer chain and reproducible
//! random joint states. Run the benches with `cargo bench -p asmc-benches`.

use asmc_core::admittance::AdmittanceConfig;
use asmc_core::asmc::{Config, Input, Safety};
use asmc_core::{Chain, ChainError};
use nalgebra::SVector;

/// Path of the project's Sawyer URDF.
pub const SAWYER_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../urdf/sawyer.urdf");

/// The Sawyer chain from `right_arm_base_link` to `tool_tip`.
pub fn sawyer() -> Result<Chain<7>, ChainError> {
    Chain::from_urdf_file(SAWYER_URDF, "right_arm_base_link", "tool_tip")
}

/// `count` joint vectors with elements uniform in `[-scale, scale]`, from a
/// fixed-seed generator (the same numbers on every run).
pub fn random_vectors(count: usize, scale: f64, seed: u64) -> Vec<SVector<f64, 7>> {
    let mut state = seed;
    let mut next = move || {
        // splitmix64
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| SVector::from_fn(|_, _| scale * (2.0 * next() - 1.0)))
        .collect()
}

/// A Sawyer-sized 3-level problem as one tick of the paper builds it:
/// level 1 the rows z, α, β (and, when active, x, y) of `K Jn` (eq. 34),
/// level 2 the analytic Jacobian `J` (eq. 37), level 3 `A = I` (eq. 38).
pub struct TickProblem {
    /// `A₁`, 5 × 7 (rows z, α, β, x, y).
    pub a1: nalgebra::SMatrix<f64, 5, 7>,
    /// `b₁`.
    pub b1: nalgebra::SVector<f64, 5>,
    /// Active rows of level 1 (the inequalities switch).
    pub mask1: asmc_core::RowMask,
    /// `A₂ = J`, 6 × 7.
    pub a2: nalgebra::SMatrix<f64, 6, 7>,
    /// `b₂`.
    pub b2: nalgebra::SVector<f64, 6>,
    /// `b₃`.
    pub b3: nalgebra::SVector<f64, 7>,
}

/// `count` tick problems at random postures around the paper's q0, with
/// 0, 1 or 2 inequality rows active; fixed seed.
pub fn tick_problems(chain: &Chain<7>, count: usize) -> Vec<TickProblem> {
    let q0 = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
    let dq = random_vectors(count, 0.3, 11);
    let bs = random_vectors(3 * count, 1.0, 12);
    (0..count)
        .filter_map(|i| {
            let k = chain.kinematics(&(q0 + dq[i]), &SVector::zeros()).ok()?;
            let j = k.analytic_jacobian().ok()?;
            let mut a1 = nalgebra::SMatrix::<f64, 5, 7>::zeros();
            for (row, src) in [2usize, 3, 4, 0, 1].iter().enumerate() {
                a1.row_mut(row)
                    .copy_from(&(k.jacobian_tool.row(*src) * -0.15));
            }
            let mask1 = asmc_core::RowMask::ALL
                .with(3, i % 3 >= 1)
                .with(4, i % 3 == 2);
            Some(TickProblem {
                a1,
                b1: bs[3 * i].fixed_rows::<5>(0).into_owned(),
                mask1,
                a2: j,
                b2: bs[3 * i + 1].fixed_rows::<6>(0).into_owned(),
                b3: bs[3 * i + 2],
            })
        })
        .collect()
}

/// 64 realistic tick inputs around the Sawyer's home posture: joint states
/// near `q0`, the pose they give, and a wrench pressing about 14 N with a
/// lateral force `lateral` along x (0.3 of it along y): 2 N leaves the
/// inequality rows off, 24 N switches the x row on.
pub fn tick_inputs(lateral: f64) -> Vec<asmc_core::asmc::Input<7>> {
    let chain = match sawyer() {
        Ok(c) => c,
        Err(_) => return Vec::new(),
    };
    let q0 = asmc_core::asmc::Config::sawyer().posture.q0;
    let dq = random_vectors(64, 0.2, 21);
    let qd = random_vectors(64, 0.3, 22);
    (0..64)
        .filter_map(|i| {
            let q = q0 + dq[i];
            let p = chain.kinematics(&q, &qd[i]).ok()?.pose_vector();
            let w = nalgebra::Vector6::new(
                lateral,
                0.3 * lateral,
                -14.0 + (i % 5) as f64,
                0.02,
                -0.01,
                0.0,
            );
            Some(asmc_core::asmc::Input::new(q, qd[i], w, p))
        })
        .collect()
}

/// The input checks of a bench loop: the defaults with the contact-work
/// limits out of reach. Bench ticks cycle through random states, not a
/// contact, so a work sum would pass its limit and stop the loop (a refused
/// tick costs less and would flatter the numbers); with a limit it cannot
/// reach, every check still runs at full cost.
pub fn bench_safety() -> Safety {
    Safety {
        max_active_work: Some(1e300),
        max_active_work_torque: Some(1e300),
        ..Safety::default_stops()
    }
}

/// The `sawyer` preset in contact (no approach), with [`bench_safety`].
pub fn bench_config() -> Config<7> {
    let mut c = Config::sawyer();
    c.approach.enabled = false;
    c.safety = bench_safety();
    c
}

/// The CAC's `paper` preset with [`bench_safety`].
pub fn bench_admittance() -> AdmittanceConfig<7> {
    let mut c = AdmittanceConfig::paper();
    c.safety = bench_safety();
    c
}

/// Whether `step` takes every input of `set` (a bench must time ticks that
/// run, not refused ones).
pub fn all_run<const N: usize, E>(
    set: &[Input<N>],
    mut step: impl FnMut(&Input<N>) -> Result<(), E>,
) -> bool {
    set.iter().all(|input| step(input).is_ok())
}

/// The bench inputs as a driver reads them: a raw sensor reading 1 ms old,
/// a joint state 4 ms old.
pub fn driver_readings(set: &[Input<7>]) -> Vec<asmc_core::driver::Reading<7>> {
    set.iter()
        .map(|x| asmc_core::driver::Reading {
            q: x.q,
            qd: x.qd,
            state_age: 0.004,
            wrench: asmc_core::driver::WrenchReading::Sensor(x.wrench),
            wrench_age: 0.001,
            reference: x.reference,
        })
        .collect()
}
