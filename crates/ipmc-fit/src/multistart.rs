//! Multi-start Levenberg-Marquardt: the same problem from several starting points, the
//! lowest sum of squares wins. Output-error fits of dynamic models (time constants in
//! particular) have local minima; a handful of starts spread over decades finds the
//! global one cheaply.

use super::error::{BoxedError, FitError};
use super::lm::{minimize, LmOptions, Minimum, OnUnidentifiable};
use super::param::Param;
use super::report::{analyze, FitReport};

/// What one start gave.
#[derive(Debug, Clone, PartialEq)]
pub struct StartOutcome {
    /// The starting values (physical units).
    pub initial: Vec<f64>,
    /// The sum of squared residuals reached, or the error message.
    pub ssr: Result<f64, String>,
}

/// The result of [`multi_start`].
#[derive(Debug, Clone)]
pub struct MultiStartReport {
    /// The best fit, with its statistics.
    pub best: FitReport,
    /// Index into `attempts` of the best start.
    pub best_start: usize,
    /// Every start and what it reached.
    pub attempts: Vec<StartOutcome>,
}

/// Runs [`super::levenberg_marquardt`] from each row of `starts` (physical values, one per
/// parameter; each row replaces the `initial` of `params`) and analyzes the best
/// minimum. Starts that fail are recorded; the call fails only if every start fails,
/// with the first start's error.
pub fn multi_start<E, F>(
    params: &[Param],
    n_residuals: usize,
    starts: &[Vec<f64>],
    options: &LmOptions,
    residual: F,
) -> Result<MultiStartReport, FitError>
where
    E: Into<BoxedError>,
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
{
    multi_start_with(
        params,
        n_residuals,
        starts,
        options,
        OnUnidentifiable::Fail,
        residual,
    )
}

/// [`multi_start`] with a choice of what to do with unidentifiable parameters.
pub fn multi_start_with<E, F>(
    params: &[Param],
    n_residuals: usize,
    starts: &[Vec<f64>],
    options: &LmOptions,
    on_unidentifiable: OnUnidentifiable,
    mut residual: F,
) -> Result<MultiStartReport, FitError>
where
    E: Into<BoxedError>,
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
{
    if starts.is_empty() {
        return Err(FitError::InvalidSetup(
            "multi_start needs at least one start".into(),
        ));
    }
    let mut best: Option<(usize, Minimum, Vec<Param>)> = None;
    let mut attempts = Vec::with_capacity(starts.len());
    let mut first_error = None;
    for (k, start) in starts.iter().enumerate() {
        if start.len() != params.len() {
            return Err(FitError::InvalidSetup(format!(
                "start {k} has {} values for {} parameters",
                start.len(),
                params.len()
            )));
        }
        let specs: Vec<Param> = params
            .iter()
            .zip(start)
            .map(|(p, x)| Param {
                initial: *x,
                ..p.clone()
            })
            .collect();
        match minimize(&specs, n_residuals, options, &mut residual) {
            Ok(min) => {
                attempts.push(StartOutcome {
                    initial: start.clone(),
                    ssr: Ok(2.0 * min.cost),
                });
                let better = best.as_ref().is_none_or(|(_, b, _)| min.cost < b.cost);
                if better {
                    best = Some((k, min, specs));
                }
            }
            Err(e) => {
                attempts.push(StartOutcome {
                    initial: start.clone(),
                    ssr: Err(e.to_string()),
                });
                if first_error.is_none() {
                    first_error = Some(e);
                }
            }
        }
    }
    match best {
        Some((k, min, specs)) => Ok(MultiStartReport {
            best: analyze(&specs, min, on_unidentifiable == OnUnidentifiable::Hold)?,
            best_start: k,
            attempts,
        }),
        None => Err(first_error.unwrap_or_else(|| FitError::InvalidSetup("no start ran".into()))),
    }
}

/// Starting points on a grid: every combination of `factors[j]` times `params[j].initial`
/// (for positive parameters, factors like `[0.1, 1, 10]` spread the starts over decades).
/// A parameter with an empty factor list keeps its initial value.
pub fn grid_starts(params: &[Param], factors: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new()];
    for (j, p) in params.iter().enumerate() {
        let f: &[f64] = factors.get(j).map(|v| v.as_slice()).unwrap_or(&[]);
        let f = if f.is_empty() { &[1.0][..] } else { f };
        out = out
            .into_iter()
            .flat_map(|row: Vec<f64>| {
                f.iter().map(move |fac| {
                    let mut r = row.clone();
                    r.push(p.initial * fac);
                    r
                })
            })
            .collect();
    }
    out
}
