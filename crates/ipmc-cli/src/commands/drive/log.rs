//! The logs of a drive run: an event CSV and an MCAP file with one JSON channel per kind of
//! record, both finished on every exit path (the `Drop` of [`DriveLog`] finishes them when an
//! error unwinds the run).
//!
//! The CSV has one row per event, with the columns most rows need and a free-text `detail`:
//!
//! ```text
//! t_s,event,seq,amplitude_v,bias_v,frequency_hz,supply_v,state,x_m,y_m,heading_rad,speed_mps,detail
//! ```
//!
//! The MCAP file is written through the shared [`crate::mcap_log::McapLog`] (JSON with JSON
//! schemas, log time = publish time, wall-clock nanoseconds): number channels
//! `/drive/setpoint`, `/drive/command`, `/drive/ack`, `/drive/telemetry`, `/drive/fault`,
//! `/drive/delivery`, `/drive/pose`, `/drive/link_stats` and `/drive/outcome`, the tracked pose
//! as `foxglove.PoseInFrame` on `/drive/pose_world`, and every event as text on `/log`
//! (`foxglove.Log`). Message types and vehicle states appear as their protocol codes.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use anyhow::Context;

use crate::mcap_log::{LogLevel, McapLog};

/// The CSV columns.
pub const CSV_COLUMNS: [&str; 13] = [
    "t_s",
    "event",
    "seq",
    "amplitude_v",
    "bias_v",
    "frequency_hz",
    "supply_v",
    "state",
    "x_m",
    "y_m",
    "heading_rad",
    "speed_mps",
    "detail",
];

/// One CSV row; absent cells are empty.
#[derive(Debug, Clone, Default)]
pub struct Row {
    /// Seconds since the program started.
    pub t_s: f64,
    /// Event name (`set_drive`, `ack`, `telemetry`, `pose`, `warning`, ...).
    pub event: &'static str,
    /// Sequence number.
    pub seq: Option<u16>,
    /// Amplitude, V.
    pub amplitude_v: Option<f64>,
    /// Bias, V.
    pub bias_v: Option<f64>,
    /// Frequency, Hz.
    pub frequency_hz: Option<f64>,
    /// Vehicle supply, V.
    pub supply_v: Option<f64>,
    /// Vehicle or supervisor state.
    pub state: Option<String>,
    /// Position, m.
    pub x_m: Option<f64>,
    /// Position, m.
    pub y_m: Option<f64>,
    /// Heading, rad.
    pub heading_rad: Option<f64>,
    /// Speed, m/s.
    pub speed_mps: Option<f64>,
    /// Free text.
    pub detail: String,
}

fn cell(v: Option<f64>) -> String {
    v.filter(|x| !x.is_nan())
        .map(crate::csv_meta::fmt_f64)
        .unwrap_or_default()
}

/// The CSV and MCAP logs of one run.
pub struct DriveLog {
    csv: Option<(PathBuf, csv::Writer<BufWriter<File>>)>,
    /// The CSV's sidecar, rewritten with the row count when the log is finished.
    sidecar: crate::csv_meta::Meta,
    mcap: Option<McapLog>,
    rows: u64,
    finished: bool,
}

impl std::fmt::Debug for DriveLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DriveLog")
            .field("rows", &self.rows)
            .finish()
    }
}

impl DriveLog {
    /// Creates the requested files; `t_s = 0` of the run is the wall-clock instant `start`.
    /// `comments` go to the CSV's sidecar `*.meta.json` (the header stays the first line)
    /// and into the MCAP file as metadata.
    pub fn create(
        csv_path: Option<&Path>,
        mcap_path: Option<&Path>,
        start: SystemTime,
        comments: &[String],
    ) -> anyhow::Result<Self> {
        let sidecar = crate::csv_meta::Meta::with_notes(comments);
        let csv = match csv_path {
            Some(p) => {
                let file = File::create(p)
                    .with_context(|| format!("creating the CSV log {}", p.display()))?;
                let buf = BufWriter::new(file);
                let columns: Vec<String> = CSV_COLUMNS.iter().map(|c| c.to_string()).collect();
                sidecar
                    .write_sidecar(p, &columns, None)
                    .with_context(|| format!("writing the sidecar of {}", p.display()))?;
                let mut w = csv::WriterBuilder::new().from_writer(buf);
                w.write_record(CSV_COLUMNS)
                    .with_context(|| format!("writing {}", p.display()))?;
                Some((p.to_path_buf(), w))
            }
            None => None,
        };
        let mcap = match mcap_path {
            Some(p) => {
                let mut log = McapLog::create_at(p, start)?;
                let keys: Vec<String> =
                    (0..comments.len()).map(|k| format!("line{k:02}")).collect();
                let entries: Vec<(&str, &str)> = keys
                    .iter()
                    .zip(comments)
                    .map(|(k, c)| (k.as_str(), c.as_str()))
                    .collect();
                log.metadata("ipmc drive", &entries)?;
                Some(log)
            }
            None => None,
        };
        Ok(DriveLog {
            csv,
            sidecar,
            mcap,
            rows: 0,
            finished: false,
        })
    }

    /// Rows written to the CSV.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Writes a CSV row.
    pub fn row(&mut self, row: &Row) -> anyhow::Result<()> {
        if let Some((path, w)) = self.csv.as_mut() {
            let record = [
                format!("{:.4}", row.t_s),
                row.event.to_string(),
                row.seq.map(|s| s.to_string()).unwrap_or_default(),
                cell(row.amplitude_v),
                cell(row.bias_v),
                cell(row.frequency_hz),
                cell(row.supply_v),
                row.state.clone().unwrap_or_default(),
                cell(row.x_m),
                cell(row.y_m),
                cell(row.heading_rad),
                cell(row.speed_mps),
                row.detail.clone(),
            ];
            w.write_record(&record)
                .with_context(|| format!("writing the CSV log {}", path.display()))?;
            self.rows += 1;
        }
        Ok(())
    }

    /// Named numbers on an MCAP topic (absent values as `NaN`, written as null).
    pub fn scalars(&mut self, topic: &str, t_s: f64, values: &[(&str, f64)]) -> anyhow::Result<()> {
        if let Some(m) = self.mcap.as_mut() {
            m.scalars(topic, t_s.max(0.0), values)?;
        }
        Ok(())
    }

    /// Named values with integer fields typed as integers (sequence numbers, counters).
    pub fn scalars_typed(
        &mut self,
        topic: &str,
        t_s: f64,
        values: &[(&str, crate::mcap_log::Scalar)],
    ) -> anyhow::Result<()> {
        if let Some(m) = self.mcap.as_mut() {
            m.scalars_typed(topic, t_s.max(0.0), values)?;
        }
        Ok(())
    }

    /// A text event on the MCAP `/log` topic.
    pub fn log(&mut self, t_s: f64, level: LogLevel, message: &str) -> anyhow::Result<()> {
        if let Some(m) = self.mcap.as_mut() {
            m.log(t_s.max(0.0), level, message)?;
        }
        Ok(())
    }

    /// A tracked pose as `foxglove.PoseInFrame`.
    pub fn pose_world(
        &mut self,
        t_s: f64,
        x_m: f64,
        y_m: f64,
        heading_rad: f64,
    ) -> anyhow::Result<()> {
        if let Some(m) = self.mcap.as_mut() {
            m.pose("/drive/pose_world", t_s.max(0.0), x_m, y_m, heading_rad)?;
        }
        Ok(())
    }

    /// A metadata record (the outcome of the run).
    pub fn metadata(&mut self, name: &str, entries: &[(&str, &str)]) -> anyhow::Result<()> {
        if let Some(m) = self.mcap.as_mut() {
            m.metadata(name, entries)?;
        }
        Ok(())
    }

    /// Flushes the CSV (so `tail -f` follows the run).
    pub fn flush(&mut self) -> anyhow::Result<()> {
        if let Some((path, w)) = self.csv.as_mut() {
            w.flush()
                .with_context(|| format!("flushing {}", path.display()))?;
        }
        Ok(())
    }

    /// Flushes the CSV and finalizes the MCAP file (summary, indexes). Idempotent.
    pub fn finish(&mut self) -> anyhow::Result<()> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        let mut first_error = None;
        if let Some((path, mut w)) = self.csv.take() {
            if let Err(e) = w.flush() {
                first_error.get_or_insert(anyhow::anyhow!("flushing {}: {e}", path.display()));
            }
            let columns: Vec<String> = CSV_COLUMNS.iter().map(|c| c.to_string()).collect();
            let rows = usize::try_from(self.rows).ok();
            if let Err(e) = self.sidecar.write_sidecar(&path, &columns, rows) {
                first_error.get_or_insert(anyhow::anyhow!(
                    "writing the sidecar of {}: {e}",
                    path.display()
                ));
            }
        }
        if let Some(mut m) = self.mcap.take() {
            if let Err(e) = m.finish() {
                first_error.get_or_insert(anyhow::anyhow!(e));
            }
        }
        match first_error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl Drop for DriveLog {
    fn drop(&mut self) {
        // An error path that did not call `finish` still leaves readable files.
        let _ = self.finish();
    }
}
