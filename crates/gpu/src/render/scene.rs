//! A map prepared for drawing: its grid and arrays, the chosen metric's values and colour
//! range, the summary facts and the robot; and the choice of the slice planes.

use super::facts::MapFacts;
use deltaspace_map::figures::{data_range, Metric};
use deltaspace_map::Error;
use deltaspace_map::MapArrays;
use deltaspace_model::GridSpec;
use deltaspace_model::Model;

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
    ) -> Result<Self, Error> {
        let samples = grid.len() as usize;
        // The reasons, the metric drawn, and t1 and t2 (the near-singular hatching).
        if let Metric::Dynamics(index) = metric {
            if arrays.dynamics_value(index).is_empty() {
                let why = if arrays.dynamics.iter().any(|values| !values.is_empty()) {
                    "its robot has no [actuators] force_max_n, the limit accel_max is of"
                } else {
                    "it was made without `map --accel`"
                };
                return Err(Error::input(
                    "figure",
                    format!("this map has no {}: {why}", metric.name()),
                ));
            }
        }
        let mut lengths = vec![("reasons", arrays.reasons.len())];
        for drawn in [metric, Metric::named("t1"), Metric::named("t2")] {
            match drawn {
                Metric::Field(index) => lengths.push((drawn.name(), arrays.metric(index).len())),
                Metric::Dynamics(index) => {
                    lengths.push((drawn.name(), arrays.dynamics_value(index).len()))
                }
                Metric::Reasons => {}
            }
        }
        for (name, len) in lengths {
            // An array a saved folder lacks is read as empty (folders written before it was
            // exported); the figures need it, so say which file to bring back.
            if len == 0 && samples > 0 {
                return Err(Error::input(
                    "figure",
                    format!(
                        "the map has no array {name} ({name}.npy, or {name} in workspace.vti), \
                         which the figures draw: rewrite the folder with `deltaspace map --out DIR`"
                    ),
                ));
            }
            if len != samples {
                return Err(Error::input(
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
