//! Placeholder until the figure lands (replaced by the sim-fig branch).
use std::path::Path;

use super::run::SimRun;
use crate::Error;

pub struct SimLabels<'a> {
    pub robot: &'a str,
    pub controller: &'a str,
    pub title_note: &'a str,
}

pub fn draw(_path: &Path, _labels: &SimLabels, _run: &SimRun) -> Result<(), Error> {
    Ok(())
}
