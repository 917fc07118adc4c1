//! Placeholder until the figure lands (replaced by the sim-fig branch).
use std::path::Path;

use super::plot_tracking::SimLabels;
use super::run::SimRun;
use crate::Error;

pub fn draw(
    _path: &Path,
    _labels: &SimLabels,
    _run: &SimRun,
    _limit: Option<f64>,
) -> Result<(), Error> {
    Ok(())
}
