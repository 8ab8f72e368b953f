//! The quantities a tank rig records, with their CSV column names (units in the names),
//! display units and the smallest noise level that is physically meaningful for them.

use serde::Serialize;

/// A measured quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Head centre-of-mass x, m (camera on the LEDs, ch 4.6).
    X,
    /// Head centre-of-mass y, m.
    Y,
    /// Head heading `Phi_1`, rad (from the two LEDs' line).
    Heading,
    /// Speed of the head's centre of mass `v_h` (eq 5.1), m/s.
    Speed,
    /// `v_h` averaged over one drive period, m/s: the speed curves the seed plots and
    /// identifies (fig 6.3, eq 6.1-6.2). An ipmc extension of the data format.
    MeanSpeed,
    /// Tip x, m (tip tracker of ch 3.3, fig 3.11).
    TipX,
    /// Tip y, m (fig 3.12).
    TipY,
    /// Terminal current of the strip (eq 2.2), A.
    Current,
    /// Blocking force at the tip, N: the model's moment through eq 3.21, `f = 3 u / (2 L)`.
    Force,
    /// Voltage at the strip's terminals, V (after the drive chain's effects).
    Voltage,
}

impl Channel {
    /// Every channel, in the column order ipmc writes.
    pub const ALL: [Channel; 10] = [
        Channel::X,
        Channel::Y,
        Channel::Heading,
        Channel::Speed,
        Channel::MeanSpeed,
        Channel::TipX,
        Channel::TipY,
        Channel::Current,
        Channel::Force,
        Channel::Voltage,
    ];

    /// The CSV column name.
    pub fn column(self) -> &'static str {
        match self {
            Channel::X => "x_m",
            Channel::Y => "y_m",
            Channel::Heading => "heading_rad",
            Channel::Speed => "speed_mps",
            Channel::MeanSpeed => "mean_speed_mps",
            Channel::TipX => "tip_x_m",
            Channel::TipY => "tip_y_m",
            Channel::Current => "current_a",
            Channel::Force => "force_n",
            Channel::Voltage => "voltage_v",
        }
    }

    /// The channel of a CSV column, if ipmc knows it.
    pub fn from_column(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.column() == name)
    }

    /// The names of all known columns, for error messages.
    pub fn known_columns() -> String {
        Self::ALL
            .iter()
            .map(|c| format!("`{}`", c.column()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// What it is, in words.
    pub fn description(self) -> &'static str {
        match self {
            Channel::X => "head x",
            Channel::Y => "head y",
            Channel::Heading => "heading",
            Channel::Speed => "speed",
            Channel::MeanSpeed => "period-mean speed",
            Channel::TipX => "tip x",
            Channel::TipY => "tip y",
            Channel::Current => "current",
            Channel::Force => "blocking force",
            Channel::Voltage => "terminal voltage",
        }
    }

    /// The unit reports use and the factor from SI to it.
    pub fn display_unit(self) -> (&'static str, f64) {
        match self {
            Channel::X | Channel::Y | Channel::TipX | Channel::TipY => ("mm", 1e3),
            Channel::Heading => ("deg", 180.0 / std::f64::consts::PI),
            Channel::Speed | Channel::MeanSpeed => ("mm/s", 1e3),
            Channel::Current => ("mA", 1e3),
            Channel::Force => ("mN", 1e3),
            Channel::Voltage => ("V", 1.0),
        }
    }

    /// The smallest noise level assumed for the channel, SI (a data set without noise, a
    /// simulation written by `ipmc simulate`, still gets finite weights): 1 um, 1e-5 rad,
    /// 1 um/s, 1 uA, 0.1 uN, 0.1 mV.
    pub fn noise_floor(self) -> f64 {
        match self {
            Channel::X | Channel::Y | Channel::TipX | Channel::TipY => 1e-6,
            Channel::Heading => 1e-5,
            Channel::Speed | Channel::MeanSpeed => 1e-6,
            Channel::Current => 1e-6,
            Channel::Force => 1e-7,
            Channel::Voltage => 1e-4,
        }
    }

    /// Whether the channel describes the free head (meaningless for a clamped strip).
    pub fn needs_head(self) -> bool {
        matches!(
            self,
            Channel::X | Channel::Y | Channel::Heading | Channel::Speed | Channel::MeanSpeed
        )
    }

    /// Whether the channel is an angle that may be wrapped to (-pi, pi] in a file.
    pub fn is_angle(self) -> bool {
        self == Channel::Heading
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_round_trip() {
        for c in Channel::ALL {
            assert_eq!(Channel::from_column(c.column()), Some(c));
        }
        assert_eq!(Channel::from_column("moment_nm"), None);
        assert!(Channel::known_columns().contains("`tip_y_m`"));
    }
}
