//! MCAP recordings of simulated and real runs, for Foxglove and PlotJuggler.
//!
//! `ipmc simulate --mcap run.mcap` and `ipmc drive --mcap run.mcap` write one file that a
//! researcher opens in Foxglove (3D panel: vehicle pose, fin shape, obstacles; log panel:
//! events) or PlotJuggler (every scalar series against time). Messages are JSON with a JSON
//! schema per channel:
//!
//! | method | schema | what |
//! | --- | --- | --- |
//! | [`McapLog::pose`] | `foxglove.PoseInFrame` | vehicle position and heading in the `world` frame |
//! | [`McapLog::frame_transform`] | `foxglove.FrameTransform` | a moving frame, e.g. `world` → `vehicle` |
//! | [`McapLog::line_strip`], [`McapLog::scene_lines`] | `foxglove.SceneUpdate` with `LinePrimitive`s | fin shape, path, obstacles |
//! | [`McapLog::log`] | `foxglove.Log` | events and errors on `/log` |
//! | [`McapLog::scalars`] | `ipmc.<topic>` (object of numbers) | `/vehicle/state` with speed, heading, voltage, ... |
//!
//! The schema names are Foxglove's own, which is how its panels recognise the messages;
//! the schema texts are the subset of foxglove-sdk's published JSON schemas for the fields
//! written here. Each schema is registered once and each topic gets one channel.
//!
//! Times: `log_time == publish_time`, in nanoseconds of the simulated clock (or of the
//! wall clock, see [`McapLog::create_at`]); PlotJuggler plots against `publish_time`.
//! Timestamps inside messages are `{sec, nsec}`.
//!
//! The file is only readable by PlotJuggler once finished (its summary written).
//! [`McapLog::finish`] is idempotent and also runs on drop, so an early return through `?`,
//! a Ctrl-C that stops the simulation loop, or a panic that unwinds still leaves a complete
//! file.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde_json::Value;

mod foxglove;

/// One field of a scalar message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scalar {
    /// A measurement; non-finite is written as `null`.
    Real(f64),
    /// A count, code or sequence number; `None` is written as `null`.
    Int(Option<i64>),
}

impl Scalar {
    /// An integer field.
    pub fn int(v: impl Into<i64>) -> Self {
        Scalar::Int(Some(v.into()))
    }
}

/// The fixed frame of poses and scene entities.
pub const WORLD_FRAME: &str = "world";

/// Topic of [`McapLog::log`] messages.
pub const LOG_TOPIC: &str = "/log";

/// A problem writing an MCAP file.
#[derive(Debug, thiserror::Error)]
pub enum McapLogError {
    /// The file could not be created.
    #[error("cannot create MCAP file `{}`: {reason}", path.display())]
    Create {
        /// The output path.
        path: PathBuf,
        /// The operating system's or the MCAP writer's description.
        reason: String,
    },
    /// Writing or finishing the file failed.
    #[error("cannot write MCAP file `{}`: {reason}", path.display())]
    Write {
        /// The output path.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A message time is negative or not finite.
    #[error("MCAP topic `{topic}`: time {t_s} s is not a finite, non-negative time")]
    InvalidTime {
        /// The topic.
        topic: String,
        /// The offending time in seconds.
        t_s: f64,
    },
    /// A topic was first used with one schema and then with another.
    #[error("MCAP topic `{topic}` carries `{existing}` messages and cannot also carry `{requested}`; use another topic")]
    SchemaConflict {
        /// The topic.
        topic: String,
        /// Its schema name.
        existing: String,
        /// The schema asked for now.
        requested: String,
    },
    /// A scalar topic was called with other field names than the first time.
    #[error("MCAP topic `{topic}` has the fields [{expected}], not [{got}]: every message of a topic needs the same fields")]
    FieldsChanged {
        /// The topic.
        topic: String,
        /// The first call's field names.
        expected: String,
        /// This call's field names.
        got: String,
    },
    /// A write after [`McapLog::finish`].
    #[error("MCAP file `{}` is already finished", path.display())]
    Finished {
        /// The output path.
        path: PathBuf,
    },
}

/// Severity of a [`McapLog::log`] message (the `foxglove.LogLevel` numbers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    /// A normal event (waypoint reached, controller switched).
    Info = 2,
    /// Something to look at (saturated voltage, lost radio packet).
    Warning = 3,
    /// A failure (divergence, link down).
    Error = 4,
}

/// One line of a [`McapLog::scene_lines`] update.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneLine {
    /// Entity id; a later update with the same id on the same topic replaces it.
    pub id: String,
    /// Points in metres in the frame of the update (z = 0).
    pub points: Vec<(f64, f64)>,
    /// Colour as red, green, blue, alpha in 0..1.
    pub rgba: [f64; 4],
    /// Line width in screen pixels.
    pub thickness_px: f64,
}

impl SceneLine {
    /// An open, 2-pixel line.
    pub fn new(id: &str, points: Vec<(f64, f64)>, rgba: [f64; 4]) -> Self {
        SceneLine {
            id: id.to_string(),
            points,
            rgba,
            thickness_px: 2.0,
        }
    }
}

/// What a finished file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct McapSummary {
    /// Messages written.
    pub messages: u64,
    /// Channels (topics) created.
    pub channels: usize,
}

#[derive(Debug)]
struct Channel {
    id: u16,
    schema: String,
    /// Field names of a scalar topic.
    fields: Vec<String>,
    sequence: u32,
}

/// An MCAP file being written; see the module documentation.
pub struct McapLog {
    path: PathBuf,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    /// Schema ids by name and text, so each schema is registered once.
    schemas: HashMap<(String, String), u16>,
    channels: HashMap<String, Channel>,
    messages: u64,
    /// Added to every time, so that wall-clock runs carry absolute times.
    offset_ns: u64,
    summary: Option<McapSummary>,
}

impl std::fmt::Debug for McapLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLog")
            .field("path", &self.path)
            .field("channels", &self.channels.len())
            .field("messages", &self.messages)
            .field("finished", &self.writer.is_none())
            .finish()
    }
}

impl McapLog {
    /// Creates `path` for a simulated run: `t_s = 0` is time 0 of the file.
    pub fn create(path: &Path) -> Result<Self, McapLogError> {
        Self::create_with_offset(path, 0)
    }

    /// Creates `path` for a real run: `t_s = 0` is the wall-clock instant `start`, so the
    /// file lines up with camera recordings and other logs.
    pub fn create_at(path: &Path, start: SystemTime) -> Result<Self, McapLogError> {
        let offset = start
            .duration_since(UNIX_EPOCH)
            .map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
            .unwrap_or(0);
        Self::create_with_offset(path, offset)
    }

    fn create_with_offset(path: &Path, offset_ns: u64) -> Result<Self, McapLogError> {
        let create = |reason: String| McapLogError::Create {
            path: path.to_path_buf(),
            reason,
        };
        let file = File::create(path).map_err(|e| create(e.to_string()))?;
        let options = mcap::WriteOptions::new()
            .library(concat!("ipmc ", env!("CARGO_PKG_VERSION")))
            .compression(None);
        let writer = mcap::Writer::with_options(BufWriter::new(file), options)
            .map_err(|e| create(e.to_string()))?;
        Ok(McapLog {
            path: path.to_path_buf(),
            writer: Some(writer),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            messages: 0,
            offset_ns,
            summary: None,
        })
    }

    fn write_err(&self, e: impl std::fmt::Display) -> McapLogError {
        McapLogError::Write {
            path: self.path.clone(),
            reason: e.to_string(),
        }
    }

    /// Nanoseconds of the file's clock for `t_s` seconds of the run.
    fn time_ns(&self, topic: &str, t_s: f64) -> Result<u64, McapLogError> {
        if !t_s.is_finite() || t_s < 0.0 {
            return Err(McapLogError::InvalidTime {
                topic: topic.to_string(),
                t_s,
            });
        }
        // Rounding to whole nanoseconds; f64 seconds are exact to well below 1 ns for
        // runs shorter than a month.
        let ns = (t_s * 1e9).round();
        let ns = if ns >= u64::MAX as f64 {
            u64::MAX
        } else {
            ns as u64
        };
        Ok(ns.saturating_add(self.offset_ns))
    }

    /// The channel of `topic`, created with `schema` on first use.
    fn channel(
        &mut self,
        topic: &str,
        schema: &str,
        schema_text: &str,
    ) -> Result<u16, McapLogError> {
        if let Some(ch) = self.channels.get(topic) {
            if ch.schema != schema {
                return Err(McapLogError::SchemaConflict {
                    topic: topic.to_string(),
                    existing: ch.schema.clone(),
                    requested: schema.to_string(),
                });
            }
            return Ok(ch.id);
        }
        let path = self.path.clone();
        let Some(writer) = self.writer.as_mut() else {
            return Err(McapLogError::Finished { path });
        };
        let key = (schema.to_string(), schema_text.to_string());
        let schema_id = match self.schemas.get(&key) {
            Some(&id) => id,
            None => {
                let id = writer
                    .add_schema(schema, "jsonschema", schema_text.as_bytes())
                    .map_err(|e| McapLogError::Write {
                        path: path.clone(),
                        reason: e.to_string(),
                    })?;
                self.schemas.insert(key, id);
                id
            }
        };
        let id = writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(|e| McapLogError::Write {
                path: path.clone(),
                reason: e.to_string(),
            })?;
        self.channels.insert(
            topic.to_string(),
            Channel {
                id,
                schema: schema.to_string(),
                fields: Vec::new(),
                sequence: 0,
            },
        );
        Ok(id)
    }

    fn write(&mut self, topic: &str, time_ns: u64, message: &Value) -> Result<(), McapLogError> {
        let data = serde_json::to_vec(message).map_err(|e| self.write_err(e))?;
        let path = self.path.clone();
        let Some(ch) = self.channels.get_mut(topic) else {
            return Err(McapLogError::Write {
                path,
                reason: format!("no channel for topic `{topic}`"),
            });
        };
        ch.sequence = ch.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: ch.id,
            sequence: ch.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        let Some(writer) = self.writer.as_mut() else {
            return Err(McapLogError::Finished { path });
        };
        writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| McapLogError::Write {
                path,
                reason: e.to_string(),
            })?;
        self.messages += 1;
        Ok(())
    }

    /// Writes a metadata record (scenario file, seed, version) shown in Foxglove's
    /// file information.
    pub fn metadata(&mut self, name: &str, entries: &[(&str, &str)]) -> Result<(), McapLogError> {
        let path = self.path.clone();
        let Some(writer) = self.writer.as_mut() else {
            return Err(McapLogError::Finished { path });
        };
        let metadata = mcap::records::Metadata {
            name: name.to_string(),
            metadata: entries
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        };
        writer
            .write_metadata(&metadata)
            .map_err(|e| McapLogError::Write {
                path,
                reason: e.to_string(),
            })
    }

    /// Writes the summary and closes the file. Calling it again returns the same summary.
    pub fn finish(&mut self) -> Result<McapSummary, McapLogError> {
        if let Some(summary) = self.summary {
            return Ok(summary);
        }
        let Some(mut writer) = self.writer.take() else {
            return Err(McapLogError::Finished {
                path: self.path.clone(),
            });
        };
        writer.finish().map_err(|e| self.write_err(e))?;
        let mut inner = writer.into_inner();
        inner.flush().map_err(|e| self.write_err(e))?;
        let summary = McapSummary {
            messages: self.messages,
            channels: self.channels.len(),
        };
        self.summary = Some(summary);
        Ok(summary)
    }
}

impl Drop for McapLog {
    fn drop(&mut self) {
        if self.summary.is_none() && self.writer.is_some() {
            if let Err(e) = self.finish() {
                eprintln!("warning: {e}");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    pub(super) fn temp_path(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ipmc-mcap-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// (topic, schema name, schema encoding, message encoding) -> messages.
    pub(super) type Read = BTreeMap<String, (String, String, String, Vec<(u64, u64, Value)>)>;

    pub(super) fn read_back(path: &Path) -> (Read, mcap::Summary) {
        let bytes = std::fs::read(path).unwrap();
        let summary = mcap::Summary::read(&bytes)
            .unwrap()
            .expect("a finished file has a summary section");
        let mut out = Read::new();
        for message in mcap::MessageStream::new(&bytes).unwrap() {
            let m = message.unwrap();
            let schema = m
                .channel
                .schema
                .as_ref()
                .expect("every channel has a schema");
            let entry = out.entry(m.channel.topic.clone()).or_insert_with(|| {
                (
                    schema.name.clone(),
                    schema.encoding.clone(),
                    m.channel.message_encoding.clone(),
                    Vec::new(),
                )
            });
            let value: Value = serde_json::from_slice(&m.data).unwrap();
            entry.3.push((m.log_time, m.publish_time, value));
        }
        (out, summary)
    }

    #[test]
    fn drop_finalizes_the_file() {
        let path = temp_path("dropped.mcap");
        {
            let mut log = McapLog::create(&path).unwrap();
            log.scalars("/x", 0.0, &[("a", 1.0)]).unwrap();
            log.scalars("/x", 0.1, &[("a", 2.0)]).unwrap();
            // No finish(): an early return or Ctrl-C path drops the log.
        }
        let (topics, summary) = read_back(&path);
        assert_eq!(summary.stats.unwrap().message_count, 2);
        assert_eq!(topics["/x"].3.len(), 2);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn misuse_is_reported() {
        let path = temp_path("misuse.mcap");
        let mut log = McapLog::create(&path).unwrap();
        let err = log.pose("/p", -1.0, 0.0, 0.0, 0.0).unwrap_err();
        assert!(matches!(err, McapLogError::InvalidTime { .. }), "{err}");
        let err = log.pose("/p", f64::NAN, 0.0, 0.0, 0.0).unwrap_err();
        assert!(matches!(err, McapLogError::InvalidTime { .. }), "{err}");
        log.pose("/p", 0.0, 0.0, 0.0, 0.0).unwrap();
        let err = log.scalars("/p", 0.0, &[("a", 1.0)]).unwrap_err();
        assert!(
            err.to_string().contains("carries `foxglove.PoseInFrame`"),
            "{err}"
        );
        log.scalars("/s", 0.0, &[("a", 1.0), ("b", 2.0)]).unwrap();
        let err = log.scalars("/s", 0.1, &[("a", 1.0)]).unwrap_err();
        assert!(matches!(err, McapLogError::FieldsChanged { .. }), "{err}");
        assert_eq!(log.finish().unwrap().messages, 2);
        let err = McapLog::create(Path::new("/nonexistent-dir/x.mcap")).unwrap_err();
        assert!(err.to_string().contains("/nonexistent-dir/x.mcap"), "{err}");
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn wall_clock_runs_carry_absolute_times() {
        let path = temp_path("wall.mcap");
        let start = UNIX_EPOCH + std::time::Duration::from_secs(1_800_000_000);
        let mut log = McapLog::create_at(&path, start).unwrap();
        log.log(1.5, LogLevel::Info, "waypoint 1 reached").unwrap();
        log.finish().unwrap();
        let (topics, _) = read_back(&path);
        let (t, _, v) = &topics["/log"].3[0];
        assert_eq!(*t, 1_800_000_001_500_000_000);
        assert_eq!(
            v["timestamp"],
            json!({"sec": 1_800_000_001u64, "nsec": 500_000_000})
        );
        std::fs::remove_file(&path).unwrap();
    }
}
