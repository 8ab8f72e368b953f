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

// The verbs adopt these helpers one by one; until all of them do, some items are unused.
#![allow(dead_code)]

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde_json::{json, Value};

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
    /// Detail for developers.
    Debug = 1,
    /// A normal event (waypoint reached, controller switched).
    Info = 2,
    /// Something to look at (saturated voltage, lost radio packet).
    Warning = 3,
    /// A failure (divergence, link down).
    Error = 4,
    /// The run stopped.
    Fatal = 5,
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
    /// Joins the last point to the first (obstacle outlines).
    pub closed: bool,
}

impl SceneLine {
    /// An open, 2-pixel line.
    pub fn new(id: &str, points: Vec<(f64, f64)>, rgba: [f64; 4]) -> Self {
        SceneLine {
            id: id.to_string(),
            points,
            rgba,
            thickness_px: 2.0,
            closed: false,
        }
    }

    /// Closes the line into a loop.
    pub fn closed(mut self) -> Self {
        self.closed = true;
        self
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

    /// The output path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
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

    /// A vehicle pose in the `world` frame: position in metres, heading in radians
    /// counter-clockwise from +x (a rotation about z).
    pub fn pose(
        &mut self,
        topic: &str,
        t_s: f64,
        x_m: f64,
        y_m: f64,
        heading_rad: f64,
    ) -> Result<(), McapLogError> {
        let ns = self.time_ns(topic, t_s)?;
        self.channel(topic, "foxglove.PoseInFrame", POSE_IN_FRAME_SCHEMA)?;
        let message = json!({
            "timestamp": stamp(ns),
            "frame_id": WORLD_FRAME,
            "pose": pose_json(x_m, y_m, heading_rad),
        });
        self.write(topic, ns, &message)
    }

    /// The pose of frame `child` in frame `parent` (for example `world` → `vehicle`), so
    /// that entities drawn in `child` move with it.
    pub fn frame_transform(
        &mut self,
        topic: &str,
        t_s: f64,
        parent: &str,
        child: &str,
        x_m: f64,
        y_m: f64,
        heading_rad: f64,
    ) -> Result<(), McapLogError> {
        let ns = self.time_ns(topic, t_s)?;
        self.channel(topic, "foxglove.FrameTransform", FRAME_TRANSFORM_SCHEMA)?;
        let message = json!({
            "timestamp": stamp(ns),
            "parent_frame_id": parent,
            "child_frame_id": child,
            "translation": {"x": x_m, "y": y_m, "z": 0.0},
            "rotation": quaternion_z(heading_rad),
        });
        self.write(topic, ns, &message)
    }

    /// One line strip in `frame` (the fin's deflected shape), as entity `topic`.
    pub fn line_strip(
        &mut self,
        topic: &str,
        t_s: f64,
        frame: &str,
        points: &[(f64, f64)],
    ) -> Result<(), McapLogError> {
        let line = SceneLine::new(topic, points.to_vec(), [0.10, 0.47, 0.71, 1.0]);
        self.scene_lines(topic, t_s, frame, &[line])
    }

    /// A scene update with one entity per line (paths, obstacle outlines, tank walls).
    pub fn scene_lines(
        &mut self,
        topic: &str,
        t_s: f64,
        frame: &str,
        lines: &[SceneLine],
    ) -> Result<(), McapLogError> {
        let ns = self.time_ns(topic, t_s)?;
        self.channel(topic, "foxglove.SceneUpdate", SCENE_UPDATE_SCHEMA)?;
        let entities: Vec<Value> = lines
            .iter()
            .map(|line| {
                let points: Vec<Value> = line
                    .points
                    .iter()
                    .map(|&(x, y)| json!({"x": x, "y": y, "z": 0.0}))
                    .collect();
                let [r, g, b, a] = line.rgba;
                json!({
                    "timestamp": stamp(ns),
                    "frame_id": frame,
                    "id": line.id,
                    "lifetime": {"sec": 0, "nsec": 0},
                    "frame_locked": true,
                    "metadata": [],
                    "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
                    "triangles": [], "texts": [], "models": [],
                    "lines": [{
                        // 0 is LINE_STRIP, 1 is LINE_LOOP.
                        "type": if line.closed { 1 } else { 0 },
                        "pose": pose_json(0.0, 0.0, 0.0),
                        "thickness": line.thickness_px,
                        "scale_invariant": true,
                        "points": points,
                        "color": {"r": r, "g": g, "b": b, "a": a},
                        "colors": [],
                        "indices": [],
                    }],
                })
            })
            .collect();
        let message = json!({"deletions": [], "entities": entities});
        self.write(topic, ns, &message)
    }

    /// An event or error on [`LOG_TOPIC`], shown in Foxglove's log panel.
    pub fn log(&mut self, t_s: f64, level: LogLevel, message: &str) -> Result<(), McapLogError> {
        let ns = self.time_ns(LOG_TOPIC, t_s)?;
        self.channel(LOG_TOPIC, "foxglove.Log", LOG_SCHEMA)?;
        let value = json!({
            "timestamp": stamp(ns),
            "level": level as u8,
            "message": message,
            "name": "ipmc",
            "file": "",
            "line": 0,
        });
        self.write(LOG_TOPIC, ns, &value)
    }

    /// Named numbers on `topic` (`/vehicle/state` with `speed_mps`, `heading_rad`,
    /// `voltage_v`, ...). The first call fixes the field names of the topic; non-finite
    /// values are written as `null`.
    pub fn scalars(
        &mut self,
        topic: &str,
        t_s: f64,
        values: &[(&str, f64)],
    ) -> Result<(), McapLogError> {
        let typed: Vec<(&str, Scalar)> =
            values.iter().map(|&(n, v)| (n, Scalar::Real(v))).collect();
        self.scalars_typed(topic, t_s, &typed)
    }

    /// Like [`McapLog::scalars`], with integer fields (sequence numbers, counters, codes)
    /// typed `integer` in the schema and written without a fraction (`"seq": 12`).
    pub fn scalars_typed(
        &mut self,
        topic: &str,
        t_s: f64,
        values: &[(&str, Scalar)],
    ) -> Result<(), McapLogError> {
        let ns = self.time_ns(topic, t_s)?;
        let names: Vec<&str> = values.iter().map(|(n, _)| *n).collect();
        if let Some(ch) = self.channels.get(topic) {
            if ch.schema == scalar_schema_name(topic) && ch.fields != names {
                return Err(McapLogError::FieldsChanged {
                    topic: topic.to_string(),
                    expected: ch.fields.join(", "),
                    got: names.join(", "),
                });
            }
        } else {
            let schema_text = scalar_schema(topic, values);
            self.channel(topic, &scalar_schema_name(topic), &schema_text)?;
            if let Some(ch) = self.channels.get_mut(topic) {
                ch.fields = names.iter().map(|n| n.to_string()).collect();
            }
        }
        // The channel lookup also reports a schema conflict with a non-scalar topic.
        self.channel(topic, &scalar_schema_name(topic), "")?;
        let mut object = serde_json::Map::new();
        object.insert("timestamp".into(), stamp(ns));
        for (name, v) in values {
            let value = match *v {
                Scalar::Real(x) => json!(x.is_finite().then_some(x)),
                Scalar::Int(i) => json!(i),
            };
            object.insert((*name).to_string(), value);
        }
        self.write(topic, ns, &Value::Object(object))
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

/// `{sec, nsec}` of a time in nanoseconds.
fn stamp(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

/// A rotation by `angle` about +z.
fn quaternion_z(angle_rad: f64) -> Value {
    let half = 0.5 * angle_rad;
    json!({"x": 0.0, "y": 0.0, "z": half.sin(), "w": half.cos()})
}

fn pose_json(x: f64, y: f64, heading_rad: f64) -> Value {
    json!({
        "position": {"x": x, "y": y, "z": 0.0},
        "orientation": quaternion_z(heading_rad),
    })
}

/// `/vehicle/state` → `ipmc.vehicle.state`.
fn scalar_schema_name(topic: &str) -> String {
    let name: Vec<&str> = topic.split('/').filter(|s| !s.is_empty()).collect();
    format!("ipmc.{}", name.join("."))
}

fn scalar_schema(topic: &str, values: &[(&str, Scalar)]) -> String {
    let mut properties = serde_json::Map::new();
    properties.insert(
        "timestamp".into(),
        serde_json::from_str(TIME_SCHEMA).unwrap_or(Value::Null),
    );
    let names: Vec<&str> = values.iter().map(|(n, _)| *n).collect();
    for (n, v) in values {
        let kind = match v {
            Scalar::Real(_) => "number",
            Scalar::Int(_) => "integer",
        };
        properties.insert((*n).to_string(), json!({"type": [kind, "null"]}));
    }
    json!({
        "title": scalar_schema_name(topic),
        "description": format!("Scalar series of {topic} written by ipmc"),
        "type": "object",
        "properties": properties,
        "required": names,
    })
    .to_string()
}

// The JSON schemas below are the parts of foxglove-sdk's published `schemas/jsonschema`
// files for the fields this module writes; the titles are the schema names Foxglove
// recognises.

const TIME_SCHEMA: &str = r#"{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;

const POSE_IN_FRAME_SCHEMA: &str = r#"{
  "title": "foxglove.PoseInFrame",
  "description": "A timestamped pose for an object or reference frame in 3D space",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "title": "time", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
    "frame_id": {"type": "string"},
    "pose": {
      "title": "foxglove.Pose",
      "type": "object",
      "properties": {
        "position": {"title": "foxglove.Vector3", "type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}, "required": ["x", "y", "z"]},
        "orientation": {"title": "foxglove.Quaternion", "type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}, "required": ["x", "y", "z", "w"]}
      },
      "required": ["position", "orientation"]
    }
  },
  "required": ["timestamp", "frame_id", "pose"]
}"#;

const FRAME_TRANSFORM_SCHEMA: &str = r#"{
  "title": "foxglove.FrameTransform",
  "description": "A transform between two reference frames in 3D space",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "title": "time", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
    "parent_frame_id": {"type": "string"},
    "child_frame_id": {"type": "string"},
    "translation": {"title": "foxglove.Vector3", "type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}, "required": ["x", "y", "z"]},
    "rotation": {"title": "foxglove.Quaternion", "type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}, "required": ["x", "y", "z", "w"]}
  },
  "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
}"#;

const SCENE_UPDATE_SCHEMA: &str = r#"{
  "title": "foxglove.SceneUpdate",
  "description": "An update to the entities displayed in a 3D scene",
  "type": "object",
  "properties": {
    "deletions": {"type": "array", "items": {"title": "foxglove.SceneEntityDeletion", "type": "object", "properties": {
      "timestamp": {"type": "object", "title": "time", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
      "type": {"title": "foxglove.SceneEntityDeletionType", "oneOf": [{"title": "MATCHING_ID", "const": 0}, {"title": "ALL", "const": 1}]},
      "id": {"type": "string"}
    }, "required": ["timestamp", "type", "id"]}},
    "entities": {"type": "array", "items": {
      "title": "foxglove.SceneEntity",
      "type": "object",
      "properties": {
        "timestamp": {"type": "object", "title": "time", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
        "frame_id": {"type": "string"},
        "id": {"type": "string"},
        "lifetime": {"type": "object", "title": "duration", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
        "frame_locked": {"type": "boolean"},
        "metadata": {"type": "array", "items": {"title": "foxglove.KeyValuePair", "type": "object", "properties": {"key": {"type": "string"}, "value": {"type": "string"}}, "required": ["key", "value"]}},
        "arrows": {"type": "array", "items": {"type": "object"}},
        "cubes": {"type": "array", "items": {"type": "object"}},
        "spheres": {"type": "array", "items": {"type": "object"}},
        "cylinders": {"type": "array", "items": {"type": "object"}},
        "lines": {"type": "array", "items": {
          "title": "foxglove.LinePrimitive",
          "type": "object",
          "properties": {
            "type": {"title": "foxglove.LineType", "oneOf": [{"title": "LINE_STRIP", "const": 0}, {"title": "LINE_LOOP", "const": 1}, {"title": "LINE_LIST", "const": 2}]},
            "pose": {"title": "foxglove.Pose", "type": "object", "properties": {
              "position": {"title": "foxglove.Vector3", "type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}, "required": ["x", "y", "z"]},
              "orientation": {"title": "foxglove.Quaternion", "type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}, "required": ["x", "y", "z", "w"]}
            }, "required": ["position", "orientation"]},
            "thickness": {"type": "number"},
            "scale_invariant": {"type": "boolean"},
            "points": {"type": "array", "items": {"title": "foxglove.Point3", "type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}, "required": ["x", "y", "z"]}},
            "color": {"title": "foxglove.Color", "type": "object", "properties": {"r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}}, "required": ["r", "g", "b", "a"]},
            "colors": {"type": "array", "items": {"title": "foxglove.Color", "type": "object", "properties": {"r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}}, "required": ["r", "g", "b", "a"]}},
            "indices": {"type": "array", "items": {"type": "integer", "minimum": 0}}
          },
          "required": ["type", "pose", "thickness", "scale_invariant", "points", "color", "colors", "indices"]
        }},
        "triangles": {"type": "array", "items": {"type": "object"}},
        "texts": {"type": "array", "items": {"type": "object"}},
        "models": {"type": "array", "items": {"type": "object"}}
      },
      "required": ["timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata", "arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"]
    }}
  },
  "required": ["deletions", "entities"]
}"#;

const LOG_SCHEMA: &str = r#"{
  "title": "foxglove.Log",
  "description": "A log message",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "title": "time", "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}},
    "level": {"title": "foxglove.LogLevel", "oneOf": [{"title": "UNKNOWN", "const": 0}, {"title": "DEBUG", "const": 1}, {"title": "INFO", "const": 2}, {"title": "WARNING", "const": 3}, {"title": "ERROR", "const": 4}, {"title": "FATAL", "const": 5}]},
    "message": {"type": "string"},
    "name": {"type": "string"},
    "file": {"type": "string"},
    "line": {"type": "integer", "minimum": 0}
  },
  "required": ["timestamp", "level", "message", "name", "file", "line"]
}"#;

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_path(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("ipmc-mcap-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    /// (topic, schema name, schema encoding, message encoding) -> messages.
    type Read = BTreeMap<String, (String, String, String, Vec<(u64, u64, Value)>)>;

    fn read_back(path: &Path) -> (Read, mcap::Summary) {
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
    fn writes_foxglove_channels_that_read_back() {
        let path = temp_path("run.mcap");
        let mut log = McapLog::create(&path).unwrap();
        log.metadata("scenario", &[("file", "scenarios/vehicle-5v.yaml")])
            .unwrap();
        for k in 0..10 {
            let t = k as f64 * 0.05;
            log.pose(
                "/vehicle/pose",
                t,
                0.01 * k as f64,
                0.0,
                std::f64::consts::FRAC_PI_2,
            )
            .unwrap();
            log.frame_transform("/tf", t, WORLD_FRAME, "vehicle", 0.01 * k as f64, 0.0, 0.0)
                .unwrap();
            log.line_strip(
                "/fin/shape",
                t,
                "vehicle",
                &[(0.0, 0.0), (-0.01, 0.001), (-0.02, 0.003)],
            )
            .unwrap();
            log.scalars(
                "/vehicle/state",
                t,
                &[
                    ("speed_mps", 0.002),
                    ("heading_rad", 0.1),
                    ("voltage_v", f64::NAN),
                ],
            )
            .unwrap();
        }
        log.scene_lines(
            "/map/obstacles",
            0.0,
            WORLD_FRAME,
            &[SceneLine::new(
                "rock",
                vec![(1.0, 1.0), (1.2, 1.0), (1.1, 1.3)],
                [0.5, 0.5, 0.5, 1.0],
            )
            .closed()],
        )
        .unwrap();
        log.log(0.45, LogLevel::Warning, "voltage saturated at 5 V")
            .unwrap();
        let summary = log.finish().unwrap();
        assert_eq!(
            summary,
            McapSummary {
                messages: 42,
                channels: 6
            }
        );
        // finish is idempotent.
        assert_eq!(log.finish().unwrap(), summary);
        assert!(matches!(
            log.pose("/vehicle/pose", 1.0, 0.0, 0.0, 0.0),
            Err(McapLogError::Finished { .. })
        ));
        drop(log);

        let (topics, file_summary) = read_back(&path);
        let stats = file_summary.stats.unwrap();
        assert_eq!(stats.message_count, 42);
        assert_eq!(stats.channel_count, 6);
        // One schema per schema name: five Foxglove/ipmc names for six topics.
        assert_eq!(stats.schema_count, 5);
        assert_eq!(file_summary.metadata_indexes.len(), 1);
        let expect = [
            ("/vehicle/pose", "foxglove.PoseInFrame", 10),
            ("/tf", "foxglove.FrameTransform", 10),
            ("/fin/shape", "foxglove.SceneUpdate", 10),
            ("/map/obstacles", "foxglove.SceneUpdate", 1),
            ("/vehicle/state", "ipmc.vehicle.state", 10),
            ("/log", "foxglove.Log", 1),
        ];
        for (topic, schema, n) in expect {
            let (name, schema_enc, msg_enc, messages) = &topics[topic];
            assert_eq!(name, schema, "{topic}");
            assert_eq!(schema_enc, "jsonschema");
            assert_eq!(msg_enc, "json");
            assert_eq!(messages.len(), n, "{topic}");
            assert!(messages.iter().all(|(log, publish, _)| log == publish));
        }
        let ids: std::collections::BTreeSet<u16> = file_summary
            .channels
            .values()
            .map(|c| c.schema.as_ref().unwrap().id)
            .collect();
        assert_eq!(
            ids.len(),
            5,
            "SceneUpdate is registered once for two topics"
        );

        let (_, _, _, poses) = &topics["/vehicle/pose"];
        let (t, _, last) = &poses[9];
        assert_eq!(*t, 450_000_000);
        assert_eq!(last["timestamp"], json!({"sec": 0, "nsec": 450_000_000}));
        assert_eq!(last["frame_id"], "world");
        let q = &last["pose"]["orientation"];
        assert!((q["z"].as_f64().unwrap() - (0.25 * std::f64::consts::PI).sin()).abs() < 1e-12);
        assert!((last["pose"]["position"]["x"].as_f64().unwrap() - 0.09).abs() < 1e-12);

        let (_, _, _, state) = &topics["/vehicle/state"];
        assert_eq!(state[0].2["speed_mps"], json!(0.002));
        assert_eq!(state[0].2["voltage_v"], Value::Null);

        let (_, _, _, fin) = &topics["/fin/shape"];
        let line = &fin[0].2["entities"][0]["lines"][0];
        assert_eq!(line["type"], 0);
        assert_eq!(line["points"].as_array().unwrap().len(), 3);
        assert_eq!(fin[0].2["entities"][0]["frame_id"], "vehicle");
        let (_, _, _, obstacles) = &topics["/map/obstacles"];
        assert_eq!(obstacles[0].2["entities"][0]["lines"][0]["type"], 1);

        let (_, _, _, logs) = &topics["/log"];
        assert_eq!(logs[0].2["level"], 3);
        assert_eq!(logs[0].2["message"], "voltage saturated at 5 V");
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn embedded_schemas_are_json_with_foxglove_titles() {
        for (text, title) in [
            (POSE_IN_FRAME_SCHEMA, "foxglove.PoseInFrame"),
            (FRAME_TRANSFORM_SCHEMA, "foxglove.FrameTransform"),
            (SCENE_UPDATE_SCHEMA, "foxglove.SceneUpdate"),
            (LOG_SCHEMA, "foxglove.Log"),
        ] {
            let v: Value = serde_json::from_str(text).unwrap();
            assert_eq!(v["title"], title);
        }
        let scalar: Value = serde_json::from_str(&scalar_schema(
            "/a/b",
            &[("x_m", Scalar::Real(0.0)), ("seq", Scalar::int(3))],
        ))
        .unwrap();
        assert_eq!(scalar["title"], "ipmc.a.b");
        assert_eq!(scalar["properties"]["timestamp"]["title"], "time");
        // Counters and sequence numbers are integers in the schema, measurements numbers.
        assert_eq!(scalar["properties"]["x_m"]["type"][0], "number");
        assert_eq!(scalar["properties"]["seq"]["type"][0], "integer");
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
