//! Logging of the `reference` crate's solutions: trajectory on the phase plane, control u(t).
//!
//! Thin adapters over [`crate::scene::log_reference_trajectory`] and
//! [`crate::series::log_control_series`]; a solution that was not solved logs nothing.

use reference::{PmpSolution, QpSolution};
use rerun::RecordingStream;

use crate::error::VizError;
use crate::observer::Axes;
use crate::series::{Interpolation, log_control_component_series, log_control_series, zoh_samples};

/// `phase/reference/<name>` and `control/<name>` (linear between samples) of a Pontryagin
/// solution; returns whether anything was logged (only solved solutions have samples).
pub fn log_pmp(
    rec: &RecordingStream,
    name: &str,
    solution: &PmpSolution,
    axes: Axes,
) -> Result<bool, VizError> {
    if solution.samples.is_empty() {
        return Ok(false);
    }
    axes.check(2)?;
    let states: Vec<[f64; 2]> = solution
        .samples
        .iter()
        .map(|s| axes.project_f64(&s.x))
        .collect();
    crate::scene::log_reference_trajectory(rec, name, &states)?;
    let u: Vec<(f64, f64)> = solution.samples.iter().map(|s| (s.t, s.u)).collect();
    log_control_series(rec, name, &u, Interpolation::Linear)?;
    Ok(true)
}

/// `phase/reference/<name>` and `control/<name>` (piecewise constant over `dt`) of a QP
/// solution (its own `dt`); returns whether anything was logged.
pub fn log_qp<const NX: usize, const NU: usize>(
    rec: &RecordingStream,
    name: &str,
    solution: &QpSolution<NX, NU>,
    axes: Axes,
) -> Result<bool, VizError> {
    if solution.states.is_empty() {
        return Ok(false);
    }
    axes.check(NX)?;
    let states: Vec<[f64; 2]> = solution
        .states
        .iter()
        .map(|x| axes.project_f64(x))
        .collect();
    crate::scene::log_reference_trajectory(rec, name, &states)?;
    let dt = solution.dt;
    for k in 0..NU {
        let u: Vec<f64> = solution.controls.iter().map(|c| c[k]).collect();
        if NU == 1 {
            log_control_series(rec, name, &zoh_samples(dt, &u), Interpolation::StepAfter)?;
        } else {
            let samples = zoh_samples(dt, &u);
            log_control_component_series(rec, name, k, &samples, Interpolation::StepAfter)?;
        }
    }
    Ok(true)
}
