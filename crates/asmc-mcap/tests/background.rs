//! The background recorder writes what the synchronous one would, from its
//! own thread: every queued message, in order, in a file the MCAP reader
//! accepts — also when the recorder is dropped instead of finished.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;

use asmc_core::Chain;
use asmc_core::asmc::{Asmc, Config, Input};
use asmc_core::command::{CommandLimits, VelocityCommand};
use asmc_mcap::{BackgroundRecorder, Level, Tick};
use nalgebra::{SVector, Vector6};

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");

fn topics(path: &std::path::Path) -> Vec<(String, u64)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time)
        })
        .collect()
}

fn record_ticks(rec: &mut BackgroundRecorder<7>, ticks: usize) {
    let chain = Chain::<7>::from_urdf_file(URDF, "right_arm_base_link", "tool_tip").unwrap();
    let mut cfg = Config::sawyer();
    cfg.approach.enabled = false;
    let mut ctl = Asmc::new(chain.clone(), cfg).unwrap();
    let q = SVector::<f64, 7>::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
    let qd = SVector::<f64, 7>::zeros();
    let reference = chain.kinematics(&q, &qd).unwrap().pose_vector();
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(10.0), None);
    let mut vc = VelocityCommand::new(limits, 0.02).unwrap();
    for i in 0..ticks {
        // A live sensor: never the same reading twice in a row.
        let wrench = Vector6::new(0.0, 0.0, -14.0 + 1e-3 * (i % 3) as f64, 0.0, 0.0, 0.0);
        let out = ctl.step(&Input::new(q, qd, wrench, reference)).unwrap();
        let command = *vc.update(&out.qdd).unwrap();
        rec.record(&Tick {
            time: 0.02 * i as f64,
            q: &q,
            qd: &qd,
            qdd: &out.qdd,
            qd_command: &command,
            wrench: &wrench,
            reference: &reference,
            diagnostics: &out.diagnostics,
        })
        .unwrap();
        if i % 10 == 0 {
            rec.log(0.02 * i as f64, Level::Info, "tick").unwrap();
        }
    }
}

#[test]
fn every_queued_message_is_written_in_order() {
    let dir = std::env::temp_dir().join(format!("asmc-bg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.mcap");
    let chain = Chain::<7>::from_urdf_file(URDF, "right_arm_base_link", "tool_tip").unwrap();
    let mut meta = BTreeMap::new();
    meta.insert("scenario".to_owned(), "test".to_owned());
    let mut rec = BackgroundRecorder::create(&path, &meta, Some(chain), 2).unwrap();
    record_ticks(&mut rec, 137); // not a whole number of batches
    rec.finish().unwrap();
    let t = topics(&path);
    let count = |topic: &str| t.iter().filter(|(n, _)| n == topic).count();
    assert_eq!(count("/wrench"), 137);
    assert_eq!(count("/tf"), 137);
    assert_eq!(count("/asmc/gains"), 137);
    assert_eq!(count("/log"), 14);
    let wrench_times: Vec<u64> = t
        .iter()
        .filter(|(n, _)| n == "/wrench")
        .map(|(_, t)| *t)
        .collect();
    assert!(wrench_times.windows(2).all(|w| w[0] < w[1]));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_dropped_recorder_still_leaves_a_complete_file() {
    let path = std::env::temp_dir().join(format!("asmc-bg-drop-{}.mcap", std::process::id()));
    {
        let mut rec = BackgroundRecorder::<7>::create(&path, &BTreeMap::new(), None, 4).unwrap();
        record_ticks(&mut rec, 30);
    } // dropped: the writer drains the queue and writes the summary
    let t = topics(&path);
    assert_eq!(t.iter().filter(|(n, _)| n == "/wrench").count(), 30);
    assert!(t.iter().all(|(n, _)| n != "/tf"), "no chain, no /tf");
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_file_that_cannot_be_created_is_an_error_at_once() {
    let err =
        BackgroundRecorder::<7>::create("/nonexistent-dir/run.mcap", &BTreeMap::new(), None, 4);
    assert!(err.is_err());
}
