//! Measured data: a time column `t_s` and any of the known channels, with missing values
//! (`None`: an empty cell, a dropped frame, an instrument that did not sample at this
//! instant) and irregular sampling. This is what `ipmc diagnose --real` reads and what
//! [`super::render`] produces.
//!
//! Checks on construction: the times are finite and strictly increasing; a heading column
//! wrapped to (-pi, pi] by a tracker is unwrapped; unknown columns (a simulation log's
//! `moment_nm`, a tracker's `quality`) are set aside by name; a channel with fewer than
//! [`MIN_SAMPLES`] values is set aside with the reason; at least one channel must remain.

use super::{Channel, MeasureError};

/// The fewest values a channel needs to be used.
pub const MIN_SAMPLES: usize = 3;

/// One channel's values at the data's times.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The quantity.
    pub channel: Channel,
    /// One value per time; `None` where it is missing.
    pub values: Vec<Option<f64>>,
}

impl Series {
    /// Number of values present.
    pub fn count(&self) -> usize {
        self.values.iter().filter(|v| v.is_some()).count()
    }
}

/// A measured record.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredData {
    /// Sample times on the recorder's clock, s, strictly increasing.
    pub t_s: Vec<f64>,
    /// The usable channels, in [`Channel::ALL`] order.
    pub series: Vec<Series>,
    /// Columns that were not used, with the reason (`moment_nm (not a measured channel)`).
    pub ignored: Vec<String>,
}

impl MeasuredData {
    /// Builds the record from a time column and named columns of the same length.
    pub fn new(
        t_s: Vec<f64>,
        columns: Vec<(String, Vec<Option<f64>>)>,
    ) -> Result<Self, MeasureError> {
        for (k, t) in t_s.iter().enumerate() {
            if !t.is_finite() {
                return Err(MeasureError::data(
                    Some("t_s"),
                    Some(k),
                    format!("time {t} is not finite"),
                    "every row needs a finite time in seconds",
                ));
            }
            if k > 0 && *t <= t_s[k - 1] {
                return Err(MeasureError::data(
                    Some("t_s"),
                    Some(k),
                    format!("time {t} s does not follow {} s", t_s[k - 1]),
                    "sort the rows by time and remove repeated samples",
                ));
            }
        }
        let mut series = Vec::new();
        let mut ignored = Vec::new();
        for (name, values) in columns {
            if name == "t_s" {
                continue;
            }
            if values.len() != t_s.len() {
                return Err(MeasureError::data(
                    Some(&name),
                    None,
                    format!("{} values for {} times", values.len(), t_s.len()),
                    "give every column one cell per row (empty for a missing value)",
                ));
            }
            let Some(channel) = Channel::from_column(&name) else {
                ignored.push(format!("{name} (not a measured channel)"));
                continue;
            };
            if series.iter().any(|s: &Series| s.channel == channel) {
                return Err(MeasureError::data(
                    Some(&name),
                    None,
                    "the column appears twice",
                    "keep one column per quantity",
                ));
            }
            let mut values: Vec<Option<f64>> = values
                .into_iter()
                .map(|v| v.filter(|x| x.is_finite()))
                .collect();
            let count = values.iter().filter(|v| v.is_some()).count();
            if count < MIN_SAMPLES {
                ignored.push(format!("{name} (only {count} values)"));
                continue;
            }
            if channel.is_angle() {
                unwrap_angles(&mut values);
            }
            series.push(Series { channel, values });
        }
        series.sort_by_key(|s| s.channel);
        if series.is_empty() {
            let present = if ignored.is_empty() {
                "none besides t_s".to_string()
            } else {
                ignored.join(", ")
            };
            return Err(MeasureError::data(
                None,
                None,
                format!("no usable channel (columns: {present})"),
                format!(
                    "give at least one of {} with {MIN_SAMPLES} or more values",
                    Channel::known_columns()
                ),
            ));
        }
        Ok(Self {
            t_s,
            series,
            ignored,
        })
    }

    /// The channels present.
    pub fn channels(&self) -> Vec<Channel> {
        self.series.iter().map(|s| s.channel).collect()
    }

    /// The series of `ch`, if present.
    pub fn get(&self, ch: Channel) -> Option<&Series> {
        self.series.iter().find(|s| s.channel == ch)
    }

    /// The times and values of `ch` where a value is present.
    pub fn points(&self, ch: Channel) -> (Vec<f64>, Vec<f64>) {
        let mut t = Vec::new();
        let mut v = Vec::new();
        if let Some(s) = self.get(ch) {
            for (ti, vi) in self.t_s.iter().zip(&s.values) {
                if let Some(x) = vi {
                    t.push(*ti);
                    v.push(*x);
                }
            }
        }
        (t, v)
    }

    /// First and last time, s.
    pub fn span_s(&self) -> (f64, f64) {
        (
            self.t_s.first().copied().unwrap_or(0.0),
            self.t_s.last().copied().unwrap_or(0.0),
        )
    }

    /// The median interval between the values of `ch`, s (the frame period of a camera).
    pub fn median_interval_s(&self, ch: Channel) -> Option<f64> {
        let (t, _) = self.points(ch);
        let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        if d.is_empty() {
            return None;
        }
        d.sort_by(f64::total_cmp);
        Some(d[d.len() / 2])
    }

    /// Column names (`t_s` first) and rows with missing cells, for writing a CSV.
    pub fn table(&self) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
        let mut names = vec!["t_s".to_string()];
        names.extend(self.series.iter().map(|s| s.channel.column().to_string()));
        let rows = self
            .t_s
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let mut r = vec![Some(*t)];
                r.extend(self.series.iter().map(|s| s.values[k]));
                r
            })
            .collect();
        (names, rows)
    }
}

/// Removes 2 pi jumps between consecutive present values.
fn unwrap_angles(values: &mut [Option<f64>]) {
    use std::f64::consts::{PI, TAU};
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for x in values.iter_mut().flatten() {
        if let Some(p) = prev {
            let d = *x + offset - p;
            if d > PI {
                offset -= TAU * ((d + PI) / TAU).floor();
            } else if d < -PI {
                offset += TAU * ((-d + PI) / TAU).floor();
            }
        }
        *x += offset;
        prev = Some(*x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_unwraps_and_sets_aside() {
        let t = vec![0.0, 0.5, 1.0, 1.5];
        let d = MeasuredData::new(
            t.clone(),
            vec![
                (
                    "heading_rad".into(),
                    vec![Some(3.0), Some(-3.1), None, Some(-3.0)],
                ),
                (
                    "x_m".into(),
                    vec![Some(0.0), Some(0.001), Some(0.002), Some(0.003)],
                ),
                ("moment_nm".into(), vec![Some(1.0); 4]),
                ("y_m".into(), vec![Some(0.0), None, None, None]),
            ],
        )
        .unwrap();
        assert_eq!(d.channels(), vec![Channel::X, Channel::Heading]);
        let (_, h) = d.points(Channel::Heading);
        assert!(
            (h[1] - (-3.1 + std::f64::consts::TAU)).abs() < 1e-12,
            "{h:?}"
        );
        assert!((h[2] - (-3.0 + std::f64::consts::TAU)).abs() < 1e-12);
        assert_eq!(d.ignored.len(), 2);
        assert_eq!(d.median_interval_s(Channel::X), Some(0.5));
        let (names, rows) = d.table();
        assert_eq!(names, vec!["t_s", "x_m", "heading_rad"]);
        assert_eq!(rows[2][2], None);
    }

    #[test]
    fn errors_name_the_problem() {
        let e = MeasuredData::new(vec![0.0, 1.0, 1.0], vec![]).unwrap_err();
        assert!(e.to_string().contains("column `t_s`, sample 2"), "{e}");
        let e = MeasuredData::new(
            vec![0.0, 1.0, 2.0],
            vec![("moment_nm".into(), vec![Some(1.0); 3])],
        )
        .unwrap_err();
        assert!(e.to_string().contains("no usable channel"), "{e}");
        assert!(e.to_string().contains("`x_m`"), "{e}");
    }
}
