//! Capture times of recorded frames: from a number in each file name (`frame_000123.png`
//! at a given unit, or `t12.345.png` in seconds), from an index CSV `file,t_s`, or from a
//! fixed frame rate (the seed's camera records 3 frames/s, ch 4.6). A live source stamps
//! each frame on arrival instead.

use std::str::FromStr;

use crate::TrackError;

/// How frame times are obtained.
#[derive(Debug, Clone, PartialEq)]
pub enum Timing {
    /// Frame `k` at `k / fps` s.
    Rate(f64),
    /// The last number in the file name, times `seconds_per_unit`.
    Name(f64),
    /// An index CSV's `file,t_s` rows (the CSV's text).
    Index(String),
}

impl FromStr for Timing {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let hint = "use fps:N, name:s, name:ms, name:us or index:FILE.csv";
        if let Some(r) = s.strip_prefix("fps:") {
            return match r.parse::<f64>() {
                Ok(f) if f.is_finite() && f > 0.0 => Ok(Timing::Rate(f)),
                _ => Err(format!("`{s}`: the rate must be a positive number; {hint}")),
            };
        }
        match s {
            "name" | "name:s" => Ok(Timing::Name(1.0)),
            "name:ms" => Ok(Timing::Name(1e-3)),
            "name:us" => Ok(Timing::Name(1e-6)),
            _ => Err(format!("unknown timing `{s}`; {hint}")),
        }
    }
}

/// The last (possibly decimal) number in a file name's stem.
pub fn number_in_name(name: &str) -> Option<f64> {
    let stem = name.rsplit('/').next().unwrap_or(name);
    let stem = stem.rsplit_once('.').map_or(stem, |(a, _)| a);
    let bytes = stem.as_bytes();
    let mut end = bytes.len();
    while end > 0 && !bytes[end - 1].is_ascii_digit() {
        end -= 1;
    }
    if end == 0 {
        return None;
    }
    let mut start = end;
    while start > 0 && (bytes[start - 1].is_ascii_digit() || bytes[start - 1] == b'.') {
        start -= 1;
    }
    stem[start..end].trim_start_matches('.').parse().ok()
}

/// The times of frames `names` (in the order given).
pub fn frame_times(names: &[String], timing: &Timing) -> Result<Vec<f64>, TrackError> {
    let times: Vec<f64> = match timing {
        Timing::Rate(fps) => (0..names.len()).map(|k| k as f64 / fps).collect(),
        Timing::Name(unit) => names
            .iter()
            .map(|n| {
                number_in_name(n)
                    .map(|v| v * unit)
                    .ok_or_else(|| TrackError::Time {
                        frame: n.clone(),
                        reason: "no number in the file name (use --time fps:N or index:FILE.csv)"
                            .into(),
                    })
            })
            .collect::<Result<_, _>>()?,
        Timing::Index(text) => {
            let mut map = std::collections::HashMap::new();
            let mut lines = text.lines().enumerate();
            let header = lines.next().map(|(_, l)| l.trim()).unwrap_or("");
            if header.replace(' ', "") != "file,t_s" {
                return Err(TrackError::Time {
                    frame: "(index)".into(),
                    reason: format!("line 1 is `{header}`, expected the header `file,t_s`"),
                });
            }
            for (k, line) in lines {
                if line.trim().is_empty() {
                    continue;
                }
                let (f, t) = line.rsplit_once(',').ok_or_else(|| TrackError::Time {
                    frame: "(index)".into(),
                    reason: format!("line {}: expected `file,t_s`", k + 1),
                })?;
                let t: f64 = t.trim().parse().map_err(|_| TrackError::Time {
                    frame: "(index)".into(),
                    reason: format!("line {}: `{}` is not a time in seconds", k + 1, t.trim()),
                })?;
                map.insert(f.trim().to_string(), t);
            }
            names
                .iter()
                .map(|n| {
                    let base = n.rsplit('/').next().unwrap_or(n);
                    map.get(base).copied().ok_or_else(|| TrackError::Time {
                        frame: n.clone(),
                        reason: "not listed in the index CSV".into(),
                    })
                })
                .collect::<Result<_, _>>()?
        }
    };
    for k in 1..times.len() {
        if times[k].partial_cmp(&times[k - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(TrackError::Time {
                frame: names[k].clone(),
                reason: format!(
                    "time {} s does not follow {} s of {} (sort the frames or fix the times)",
                    times[k],
                    times[k - 1],
                    names[k - 1]
                ),
            });
        }
    }
    Ok(times)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_from_names_index_and_rate() {
        assert_eq!(number_in_name("run/frame_000123.png"), Some(123.0));
        assert_eq!(number_in_name("t12.345.jpg"), Some(12.345));
        assert_eq!(number_in_name("img.png"), None);
        let names: Vec<String> = ["f_0100.png", "f_0433.png"].map(String::from).to_vec();
        assert_eq!(
            frame_times(&names, &"name:ms".parse().unwrap()).unwrap(),
            [0.1, 0.433]
        );
        assert_eq!(
            frame_times(&names, &"fps:4".parse().unwrap()).unwrap(),
            [0.0, 0.25]
        );
        let idx = Timing::Index("file,t_s\nf_0100.png,1.5\nf_0433.png,1.9\n".into());
        assert_eq!(frame_times(&names, &idx).unwrap(), [1.5, 1.9]);
        let bad = Timing::Index("file,t_s\nf_0100.png,2\nf_0433.png,1\n".into());
        assert!(frame_times(&names, &bad)
            .unwrap_err()
            .to_string()
            .contains("does not follow"));
        assert!("fps:0".parse::<Timing>().is_err());
    }
}
