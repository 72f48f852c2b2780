//! Recording off the control thread: [`BackgroundRecorder`].

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use asmc_core::Chain;
use asmc_core::asmc::Diagnostics;
use nalgebra::{SVector, Vector6};

use crate::{Level, McapError, Recorder, Result, SceneBox, Tick};

/// A [`Tick`] by value, for the queue.
#[derive(Debug, Clone, Copy)]
struct OwnedTick<const N: usize> {
    time: f64,
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    qdd: SVector<f64, N>,
    qd_command: SVector<f64, N>,
    wrench: Vector6<f64>,
    reference: Vector6<f64>,
    diagnostics: Diagnostics<N>,
}

#[allow(clippy::large_enum_variant)] // ticks are the common message: boxing them would allocate per tick
enum Command<const N: usize> {
    Tick(OwnedTick<N>),
    Scene(f64, Vec<SceneBox>),
    RawWrench(f64, Vector6<f64>),
    Targets(f64, [f64; 3]),
    Log(f64, Level, String),
    FlushInterval(f64),
}

/// A [`Recorder`] on its own thread: each call copies its data into a
/// buffer and returns, so the JSON encoding, the compression and the file
/// I/O never run on the caller's (control or simulation) thread. With a
/// `chain`, every tick also records `/tf`.
///
/// Messages go to the writer in batches of [`BATCH`] (one thread wake-up per
/// batch, not per tick); the queue holds `capacity` batches, and when the
/// writer falls that far behind, calls wait for it (the log is never
/// thinned). A process killed outright loses the last batch besides the
/// unflushed chunk. If writing fails, the next call returns an error and
/// [`finish`](Self::finish) the writer's own. Dropping the recorder
/// finishes the file too (errors then lost).
///
/// ```
/// use asmc_mcap::BackgroundRecorder;
/// let path = std::env::temp_dir().join("asmc-background-doc.mcap");
/// let mut rec = BackgroundRecorder::<7>::create(&path, &Default::default(), None, 8)?;
/// rec.log(0.0, asmc_mcap::Level::Info, "run started")?;
/// rec.finish()?;
/// # Ok::<(), asmc_mcap::McapError>(())
/// ```
pub struct BackgroundRecorder<const N: usize> {
    queue: Option<SyncSender<Vec<Command<N>>>>,
    writer: Option<JoinHandle<Result<()>>>,
    pending: Vec<Command<N>>,
}

/// Messages per batch handed to the writer (half a second of 50 Hz ticks).
pub const BATCH: usize = 25;

impl<const N: usize> BackgroundRecorder<N> {
    /// Create the file now (an error here is the caller's), then write it
    /// from a new thread.
    pub fn create(
        path: impl AsRef<Path>,
        metadata: &BTreeMap<String, String>,
        chain: Option<Chain<N>>,
        capacity: usize,
    ) -> Result<Self> {
        let recorder = Recorder::create(path, metadata)?;
        let (queue, commands) = sync_channel(capacity.max(1));
        let writer = std::thread::Builder::new()
            .name("asmc-mcap writer".into())
            .spawn(move || write(recorder, chain, commands))?;
        Ok(Self {
            queue: Some(queue),
            writer: Some(writer),
            pending: Vec::with_capacity(BATCH),
        })
    }

    fn send(&mut self, command: Command<N>) -> Result<()> {
        self.pending.push(command);
        if self.pending.len() >= BATCH {
            self.hand_over()?;
        }
        Ok(())
    }

    fn hand_over(&mut self) -> Result<()> {
        let batch = std::mem::replace(&mut self.pending, Vec::with_capacity(BATCH));
        match &self.queue {
            Some(q) => q.send(batch).map_err(|_| stopped()),
            None => Err(stopped()),
        }
    }

    /// Queue one tick (all per-tick topics, and `/tf` with a chain).
    pub fn record(&mut self, tick: &Tick<'_, N>) -> Result<()> {
        self.send(Command::Tick(OwnedTick {
            time: tick.time,
            q: *tick.q,
            qd: *tick.qd,
            qdd: *tick.qdd,
            qd_command: *tick.qd_command,
            wrench: *tick.wrench,
            reference: *tick.reference,
            diagnostics: *tick.diagnostics,
        }))
    }

    /// Queue a `/scene` update, see [`Recorder::record_scene`].
    pub fn record_scene(&mut self, time: f64, boxes: Vec<SceneBox>) -> Result<()> {
        self.send(Command::Scene(time, boxes))
    }

    /// Queue a raw sensor reading, see [`Recorder::record_raw_wrench`].
    pub fn record_raw_wrench(&mut self, time: f64, w: &Vector6<f64>) -> Result<()> {
        self.send(Command::RawWrench(time, *w))
    }

    /// Queue `/asmc/targets`, see [`Recorder::record_targets`].
    pub fn record_targets(
        &mut self,
        time: f64,
        fz_ref: f64,
        fx_max: f64,
        fy_max: f64,
    ) -> Result<()> {
        self.send(Command::Targets(time, [fz_ref, fx_max, fy_max]))
    }

    /// Queue a `/log` message, see [`Recorder::log`].
    pub fn log(&mut self, time: f64, level: Level, message: &str) -> Result<()> {
        self.send(Command::Log(time, level, message.to_owned()))
    }

    /// See [`Recorder::flush_interval`].
    pub fn flush_interval(&mut self, seconds: f64) -> Result<()> {
        self.send(Command::FlushInterval(seconds))
    }

    /// Write everything queued, the summary, and close the file.
    pub fn finish(mut self) -> Result<()> {
        self.stop()
    }

    fn stop(&mut self) -> Result<()> {
        let handed = if self.pending.is_empty() {
            Ok(())
        } else {
            self.hand_over()
        };
        self.queue = None; // the writer drains the queue, then finishes
        match self.writer.take() {
            Some(w) => w.join().unwrap_or_else(|_| Err(stopped())).and(handed),
            None => handed,
        }
    }
}

impl<const N: usize> Drop for BackgroundRecorder<N> {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

fn stopped() -> McapError {
    McapError::Io(std::io::Error::other(
        "the recorder's writer thread has stopped",
    ))
}

fn write<const N: usize>(
    mut recorder: Recorder<BufWriter<File>>,
    chain: Option<Chain<N>>,
    batches: Receiver<Vec<Command<N>>>,
) -> Result<()> {
    for command in batches.into_iter().flatten() {
        match command {
            Command::Tick(t) => {
                recorder.record(&Tick {
                    time: t.time,
                    q: &t.q,
                    qd: &t.qd,
                    qdd: &t.qdd,
                    qd_command: &t.qd_command,
                    wrench: &t.wrench,
                    reference: &t.reference,
                    diagnostics: &t.diagnostics,
                })?;
                if let Some(chain) = &chain {
                    recorder.record_transforms(t.time, chain, &t.q)?;
                }
            }
            Command::Scene(time, boxes) => recorder.record_scene(time, &boxes)?,
            Command::RawWrench(time, w) => recorder.record_raw_wrench(time, &w)?,
            Command::Targets(time, [fz, fx, fy]) => recorder.record_targets(time, fz, fx, fy)?,
            Command::Log(time, level, message) => recorder.log(time, level, &message)?,
            Command::FlushInterval(s) => recorder.flush_interval(s),
        }
    }
    recorder.finish()
}
