//! A map prepared for drawing: its grid and arrays, the chosen metric's values and colour
//! range, the summary facts and the robot; and the choice of the slice planes.

use super::facts::MapFacts;
use super::metric::{data_range, Metric};
use crate::errors::CommandError;
use crate::grid::GridSpec;
use crate::kinematics::Model;
use crate::workspace::MapArrays;

/// Everything a map figure draws from.
pub struct MapScene<'a> {
    pub grid: &'a GridSpec,
    pub arrays: &'a MapArrays,
    pub facts: &'a MapFacts,
    pub model: &'a Model,
    pub metric: Metric,
    /// The metric at every sample (category indices for `reasons`).
    pub values: Vec<f32>,
    /// The colour range: the data range over reachable samples.
    pub range: (f64, f64),
    /// False when no sample is reachable (the range is then a placeholder).
    pub any_reachable: bool,
}

impl<'a> MapScene<'a> {
    /// Checks that the arrays match the grid and computes the metric's values and range.
    pub fn new(
        grid: &'a GridSpec,
        arrays: &'a MapArrays,
        facts: &'a MapFacts,
        model: &'a Model,
        metric: Metric,
    ) -> Result<Self, CommandError> {
        let samples = grid.len() as usize;
        let lengths = [
            ("reasons", arrays.reasons.len()),
            ("lci", arrays.lci.len()),
            ("sigma_max", arrays.sigma_max.len()),
            ("t1", arrays.t1.len()),
            ("t2", arrays.t2.len()),
            ("ball_joint_deg", arrays.ball_joint_deg.len()),
        ];
        for (name, len) in lengths {
            if len != samples {
                return Err(CommandError::input(
                    "figure",
                    format!("array {name} has {len} samples, the grid {samples}"),
                ));
            }
        }
        let values = metric.values(arrays);
        let found = data_range(metric, &values, &arrays.reasons);
        Ok(MapScene {
            grid,
            arrays,
            facts,
            model,
            metric,
            values,
            range: found.unwrap_or((0.0, 1.0)),
            any_reachable: arrays.reasons.contains(&0),
        })
    }
}

/// The index of the grid sample nearest to `mm` along `axis`, or `None` when `mm` lies
/// outside the grid by more than half a step.
pub fn nearest_index(grid: &GridSpec, axis: usize, mm: f64) -> Option<u32> {
    let position = (mm - grid.origin[axis]) / grid.step;
    let last = (grid.dims[axis] - 1) as f64;
    if !position.is_finite() || position < -0.5 || position > last + 0.5 {
        return None;
    }
    Some(position.round().clamp(0.0, last) as u32)
}

/// The z layer for `--z`, with an error that gives the grid's z range.
pub fn layer_for_z(grid: &GridSpec, z: f64) -> Result<u32, CommandError> {
    nearest_index(grid, 2, z).ok_or_else(|| {
        CommandError::input(
            "--z",
            format!(
                "{z} mm is outside the map's z range [{}, {}] mm (layers every {} mm)",
                grid.origin[2],
                grid.layer_z(grid.nz() - 1),
                grid.step
            ),
        )
    })
}

/// The XY slices to draw: `--z` alone when given; else the widest disc's layer and the
/// mid-plane of the largest cylinder (when it is another layer), else the middle layer.
pub fn xy_layers(
    grid: &GridSpec,
    facts: &MapFacts,
    z: Option<f64>,
) -> Result<Vec<u32>, CommandError> {
    if let Some(z) = z {
        return Ok(vec![layer_for_z(grid, z)?]);
    }
    let mut layers = Vec::new();
    if let Some(k) = facts.max_disc_z_mm.and_then(|z| nearest_index(grid, 2, z)) {
        layers.push(k);
    }
    if let Some(c) = facts.cylinder {
        if let Some(k) = nearest_index(grid, 2, 0.5 * (c.z_top_mm + c.z_bottom_mm)) {
            if !layers.contains(&k) {
                layers.push(k);
            }
        }
    }
    if layers.is_empty() {
        layers.push(grid.nz() / 2);
    }
    Ok(layers)
}

/// The index nearest to 0 mm along `axis` (x = 0 or y = 0), clamped into the grid.
pub fn centre_index(grid: &GridSpec, axis: usize) -> u32 {
    let position = (-grid.origin[axis] / grid.step).round();
    position.clamp(0.0, (grid.dims[axis] - 1) as f64) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> GridSpec {
        GridSpec::from_box([-10.0, 10.0, -10.0, 10.0, 300.0, 400.0], 2.0).unwrap()
    }

    #[test]
    fn z_snaps_to_a_layer_or_is_refused_with_the_range() {
        let grid = grid();
        assert_eq!(layer_for_z(&grid, 351.2).unwrap(), 26);
        assert_eq!(layer_for_z(&grid, 400.9).unwrap(), 50);
        let err = layer_for_z(&grid, 1000.0).unwrap_err().to_string();
        assert!(err.contains("[300, 400]") && err.contains("--z"), "{err}");
        assert!(layer_for_z(&grid, f64::NAN).is_err());
        assert_eq!(centre_index(&grid, 0), 5);
    }
}
