//! Checks shared by every bench data set: equal lengths, finite values, strictly
//! increasing time, enough samples, and an input that excites the strip.

use super::error::IdentifyError;

/// The fewest samples a time-series identification accepts. Below this the standard
/// errors of three or four constants mean nothing.
pub const MIN_SAMPLES: usize = 20;

/// Below this peak voltage (volt) an input counts as no excitation.
pub const MIN_EXCITATION_V: f64 = 1e-3;

/// Checks that every column has the same length as the first and only finite values.
pub fn check_columns(columns: &[(&str, &[f64])]) -> Result<usize, IdentifyError> {
    let n = columns.first().map(|c| c.1.len()).unwrap_or(0);
    for (name, col) in columns {
        if col.len() != n {
            return Err(IdentifyError::column(
                name,
                format!("has {} values but `{}` has {n}", col.len(), columns[0].0),
                "give every column a value in every row",
            ));
        }
        if let Some(k) = col.iter().position(|v| !v.is_finite()) {
            return Err(IdentifyError::at(
                name,
                k,
                format!("value is {} (not a finite number)", col[k]),
                "remove or repair the row (an empty cell also reads as missing)",
            ));
        }
    }
    Ok(n)
}

/// Checks a time-series record: finite columns of equal length, at least
/// [`MIN_SAMPLES`] samples, strictly increasing `t_s`.
pub fn check_series(t_s: &[f64], others: &[(&str, &[f64])]) -> Result<usize, IdentifyError> {
    let mut cols = vec![("t_s", t_s)];
    cols.extend_from_slice(others);
    let n = check_columns(&cols)?;
    if n < MIN_SAMPLES {
        return Err(IdentifyError::data(
            format!("too few samples: {n}, need at least {MIN_SAMPLES}"),
            "record longer or sample faster (a step response needs samples over several time constants)",
        ));
    }
    for k in 1..n {
        if t_s[k] <= t_s[k - 1] {
            let what = if t_s[k] == t_s[k - 1] {
                "is duplicated"
            } else {
                "goes backwards"
            };
            return Err(IdentifyError::at(
                "t_s",
                k,
                format!("time {what}: {} after {}", t_s[k], t_s[k - 1]),
                "time must increase strictly; sort the rows by t_s and remove duplicated samples",
            ));
        }
    }
    Ok(n)
}

/// Checks that the input voltage excites the strip.
pub fn check_excitation(voltage_v: &[f64]) -> Result<(), IdentifyError> {
    let peak = voltage_v.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if peak < MIN_EXCITATION_V {
        return Err(IdentifyError::column(
            "voltage_v",
            format!("no excitation: the voltage never exceeds {peak:.3e} V"),
            "apply a step (for example 4 V) or a chirp and record the voltage actually applied",
        ));
    }
    Ok(())
}

/// Checks that a measured response is not constant.
pub fn check_varies(column: &str, y: &[f64], what: &str) -> Result<(), IdentifyError> {
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    if hi - lo <= 0.0 {
        return Err(IdentifyError::column(
            column,
            format!("the {what} is constant ({lo}) over the whole record"),
            "check that the sensor is connected and its channel is the one recorded",
        ));
    }
    Ok(())
}

/// Refuses time constants whose RC coefficients (`a0 = 1/(tau_Q tau_u)`, eq 2.6) are
/// not representable: the matrix exponential of the exact response would not finish
/// with infinite entries, so a fit must never ask for them.
pub(crate) fn check_time_constants(
    tau_q_s: f64,
    tau_u_s: f64,
) -> Result<(), crate::error::ModelError> {
    let a0 = 1.0 / (tau_q_s * tau_u_s);
    let a1 = (tau_q_s + tau_u_s) * a0;
    if a0.is_finite()
        && a1.is_finite()
        && a0 < 1e200
        && a1 < 1e200
        && tau_q_s < 1e100
        && tau_u_s < 1e100
    {
        Ok(())
    } else {
        Err(crate::error::ModelError::invalid(
            "electrical.tau_q_s/tau_u_s",
            tau_q_s.min(tau_u_s),
            "time constants outside 1e-100..1e100 s cannot be simulated",
        ))
    }
}

/// Logarithmically spaced values from `lo` to `hi` (both included).
pub(crate) fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_column_sample_and_fix() {
        let t: Vec<f64> = (0..30).map(|k| k as f64).collect();
        let mut v = vec![1.0; 30];
        v[7] = f64::NAN;
        let e = check_series(&t, &[("voltage_v", &v)]).unwrap_err();
        assert_eq!(e.sample_index(), Some(7));
        assert!(
            e.to_string().contains("column `voltage_v`, sample 7"),
            "{e}"
        );
        let mut t2 = t.clone();
        t2[12] = t2[11];
        let e = check_series(&t2, &[("voltage_v", &[1.0; 30])]).unwrap_err();
        assert!(e.to_string().contains("duplicated"), "{e}");
        assert_eq!(e.sample_index(), Some(12));
        t2[12] = 3.0;
        let e = check_series(&t2, &[("voltage_v", &[1.0; 30])]).unwrap_err();
        assert!(e.to_string().contains("backwards"), "{e}");
        let e = check_series(&t[..5], &[("voltage_v", &[1.0; 5])]).unwrap_err();
        assert!(e.to_string().contains("too few samples: 5"), "{e}");
        assert!(check_excitation(&[0.0; 30])
            .unwrap_err()
            .to_string()
            .contains("no excitation"));
        assert!(check_varies("current_a", &[0.1; 30], "current").is_err());
    }
}
