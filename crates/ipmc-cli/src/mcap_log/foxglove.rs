//! The messages of an [`McapLog`](super::McapLog) in Foxglove's schemas: poses
//! (`foxglove.PoseInFrame`), frame transforms, line strips (`foxglove.SceneUpdate`), log
//! lines (`foxglove.Log`) and objects of scalars for PlotJuggler, with the JSON schema texts
//! embedded in the file.

use serde_json::{json, Value};

use super::{LogLevel, McapLog, McapLogError, Scalar, SceneLine, LOG_TOPIC, WORLD_FRAME};

impl McapLog {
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
                        // LINE_STRIP.
                        "type": 0,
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
}

/// `{sec, nsec}` of a time in nanoseconds.
pub(super) fn stamp(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

/// A rotation by `angle` about +z.
pub(super) fn quaternion_z(angle_rad: f64) -> Value {
    let half = 0.5 * angle_rad;
    json!({"x": 0.0, "y": 0.0, "z": half.sin(), "w": half.cos()})
}

pub(super) fn pose_json(x: f64, y: f64, heading_rad: f64) -> Value {
    json!({
        "position": {"x": x, "y": y, "z": 0.0},
        "orientation": quaternion_z(heading_rad),
    })
}

/// `/vehicle/state` → `ipmc.vehicle.state`.
pub(super) fn scalar_schema_name(topic: &str) -> String {
    let name: Vec<&str> = topic.split('/').filter(|s| !s.is_empty()).collect();
    format!("ipmc.{}", name.join("."))
}

pub(super) fn scalar_schema(topic: &str, values: &[(&str, Scalar)]) -> String {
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

pub(super) const TIME_SCHEMA: &str = r#"{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;

pub(super) const POSE_IN_FRAME_SCHEMA: &str = r#"{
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

pub(super) const FRAME_TRANSFORM_SCHEMA: &str = r#"{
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

pub(super) const SCENE_UPDATE_SCHEMA: &str = r#"{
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

pub(super) const LOG_SCHEMA: &str = r#"{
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
    use serde_json::json;

    use super::*;
    use crate::mcap_log::tests::{read_back, temp_path};
    use crate::mcap_log::McapSummary;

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
            )],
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
        assert_eq!(obstacles[0].2["entities"][0]["lines"][0]["type"], 0);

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
}
