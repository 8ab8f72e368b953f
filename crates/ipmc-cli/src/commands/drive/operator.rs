//! Live setpoint changes typed on standard input while `ipmc drive` runs.
//!
//! One command per line; `#` starts a comment. The syntax is printed by `ipmc drive --help`
//! (kept in step with this parser by a test in `drive.rs`):
//!
//! ```text
//! a 3.0          amplitude, V          b -0.5        bias, V
//! f 2            frequency, Hz         set 3 0.5 2   amplitude, bias, frequency
//! zero           0 V (keep the link)   resume        back to the scenario's input
//! stop | quit    stop the vehicle and end the run
//! ```

/// An operator command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OperatorCommand {
    /// New amplitude, V.
    Amplitude(f64),
    /// New bias, V.
    Bias(f64),
    /// New frequency, Hz.
    Frequency(f64),
    /// New amplitude, bias and frequency.
    Set {
        /// Amplitude, V.
        amplitude_v: f64,
        /// Bias, V.
        bias_v: f64,
        /// Frequency, Hz.
        frequency_hz: f64,
    },
    /// 0 V, still driving (keepalives continue).
    Zero,
    /// Return to the scenario's input.
    Resume,
    /// End the run.
    Stop,
}

fn number(word: Option<&str>, what: &str) -> Result<f64, String> {
    let w = word.ok_or_else(|| format!("missing {what}"))?;
    w.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("`{w}` is not a number for the {what}"))
}

/// Parses one line; `Ok(None)` for blank lines and comments.
pub fn parse_operator_line(line: &str) -> Result<Option<OperatorCommand>, String> {
    let line = line.split('#').next().unwrap_or("").trim();
    if line.is_empty() {
        return Ok(None);
    }
    let mut words = line.split_whitespace();
    let verb = words.next().unwrap_or("").to_ascii_lowercase();
    let cmd = match verb.as_str() {
        "a" | "amplitude" => OperatorCommand::Amplitude(number(words.next(), "amplitude (V)")?),
        "b" | "bias" => OperatorCommand::Bias(number(words.next(), "bias (V)")?),
        "f" | "frequency" => OperatorCommand::Frequency(number(words.next(), "frequency (Hz)")?),
        "set" => OperatorCommand::Set {
            amplitude_v: number(words.next(), "amplitude (V)")?,
            bias_v: number(words.next(), "bias (V)")?,
            frequency_hz: number(words.next(), "frequency (Hz)")?,
        },
        "zero" | "0" => OperatorCommand::Zero,
        "resume" => OperatorCommand::Resume,
        "stop" | "quit" | "q" | "exit" => OperatorCommand::Stop,
        other => {
            return Err(format!(
                "unknown command `{other}`; use a, b, f, set, zero, resume or stop"
            ))
        }
    };
    if let Some(extra) = words.next() {
        return Err(format!("unexpected `{extra}` after `{verb}`"));
    }
    Ok(Some(cmd))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_documented_syntax() {
        assert_eq!(
            parse_operator_line("a 3.0").unwrap(),
            Some(OperatorCommand::Amplitude(3.0))
        );
        assert_eq!(
            parse_operator_line("  B -0.5 # turn").unwrap(),
            Some(OperatorCommand::Bias(-0.5))
        );
        assert_eq!(
            parse_operator_line("set 3 0.5 2").unwrap(),
            Some(OperatorCommand::Set {
                amplitude_v: 3.0,
                bias_v: 0.5,
                frequency_hz: 2.0
            })
        );
        assert_eq!(
            parse_operator_line("quit").unwrap(),
            Some(OperatorCommand::Stop)
        );
        assert_eq!(parse_operator_line("# nothing").unwrap(), None);
        assert!(parse_operator_line("a")
            .unwrap_err()
            .contains("missing amplitude"));
        assert!(parse_operator_line("a x")
            .unwrap_err()
            .contains("`x` is not a number"));
        assert!(parse_operator_line("go 3")
            .unwrap_err()
            .contains("unknown command `go`"));
        assert!(parse_operator_line("a 3 4")
            .unwrap_err()
            .contains("unexpected `4`"));
    }
}
