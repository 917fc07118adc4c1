//! The spec of `simulate --batch F.toml`: one waypoint file, a base `[control]` table and
//! `[vary]` lists whose Cartesian product gives the runs, each one lane of a batch.
//!
//! ```toml
//! robot = "igus-delta-360"              # optional (else --robot)
//! waypoints = "seed-pick-2g.toml"       # relative to this file
//! [control]                             # replaces the waypoint file's [control] keys
//! controller = "computed-effort"
//! [vary]                                # lists, or { start, stop, step }
//! payload_kg = [0, 0.25, 0.5]           # the trajectory's (the model's) payload
//! payload_error_kg = [0, 0.5]           # plant minus model
//! kp = [5, 10, 20]                      # N/mm
//! ```

use std::path::{Path, PathBuf};

use crate::input::{read_capped, TOML_CAP};
use crate::trajectory::fields::Reader;
use crate::trajectory::TrajectoryError;

/// The keys `[vary]` accepts, in the order of the product (the last varies fastest).
pub const VARY_KEYS: [&str; 9] = [
    "payload_kg",
    "payload_error_kg",
    "model_mass_scale",
    "model_slider_scale",
    "model_rod_scale",
    "model_platform_scale",
    "kp",
    "kd",
    "effort_max_n",
];

/// The most runs one batch may hold.
pub const MAX_RUNS: usize = 100_000;

/// A parsed batch spec.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchFile {
    pub origin: String,
    pub robot: Option<String>,
    /// Resolved against the spec's folder.
    pub waypoints: PathBuf,
    pub control: Option<toml::Table>,
    /// Per key of [`VARY_KEYS`] that is present, its values.
    pub vary: Vec<(&'static str, Vec<f64>)>,
}

/// One run's values, by [`VARY_KEYS`] name.
pub type Variation = Vec<(&'static str, f64)>;

impl BatchFile {
    pub fn from_file(path: &Path) -> Result<Self, TrajectoryError> {
        let origin = path.display().to_string();
        let text =
            read_capped(path, TOML_CAP, "batch spec").map_err(|err| TrajectoryError::Read {
                path: origin.clone(),
                message: err.to_string(),
            })?;
        let table: toml::Table =
            text.parse()
                .map_err(|err: toml::de::Error| TrajectoryError::Parse {
                    origin: origin.clone(),
                    message: deltaspace_model::toml_message(&text, &err),
                })?;
        let reader = Reader { origin: &origin };
        reader.reject_unknown(&table, "", &["robot", "waypoints", "control", "vary"])?;
        let robot = match table.get("robot") {
            None => None,
            Some(value) => Some(reader.string(value, "robot")?.to_string()),
        };
        let waypoints = match table.get("waypoints") {
            None => {
                return Err(TrajectoryError::MissingField {
                    origin: origin.clone(),
                    field: "waypoints".into(),
                    expected: "the waypoint file to simulate, relative to this spec".into(),
                })
            }
            Some(value) => {
                let name = reader.string(value, "waypoints")?;
                path.parent().unwrap_or(Path::new(".")).join(name)
            }
        };
        let control = reader.sub_table(&table, "control")?;
        let mut vary = Vec::new();
        if let Some(value) = table.get("vary") {
            let vary_table = value
                .as_table()
                .ok_or_else(|| reader.wrong_type("vary", "a table", value))?;
            reader.reject_unknown(vary_table, "vary.", &VARY_KEYS)?;
            for key in VARY_KEYS {
                if let Some(value) = vary_table.get(key) {
                    vary.push((key, values(&reader, value, &format!("vary.{key}"))?));
                }
            }
        }
        let runs: f64 = vary.iter().map(|(_, v)| v.len() as f64).product();
        if runs > MAX_RUNS as f64 {
            return Err(reader.out_of_range(
                "vary",
                runs,
                &format!("a product of at most {MAX_RUNS} runs"),
            ));
        }
        Ok(BatchFile {
            origin,
            robot,
            waypoints,
            control,
            vary,
        })
    }

    /// Every run's values, the last key fastest.
    pub fn variations(&self) -> Vec<Variation> {
        let mut runs: Vec<Variation> = vec![Vec::new()];
        for (key, values) in &self.vary {
            runs = runs
                .into_iter()
                .flat_map(|run| {
                    values.iter().map(move |&value| {
                        let mut next = run.clone();
                        next.push((*key, value));
                        next
                    })
                })
                .collect();
        }
        runs
    }
}

/// A list of numbers, or { start, stop, step } (stop included within 1e-9 of a step).
fn values(reader: &Reader, value: &toml::Value, field: &str) -> Result<Vec<f64>, TrajectoryError> {
    if let Some(list) = value.as_array() {
        if list.is_empty() || list.len() > MAX_RUNS {
            return Err(reader.out_of_range(
                field,
                list.len() as f64,
                &format!("a list of 1 to {MAX_RUNS} values"),
            ));
        }
        return list
            .iter()
            .enumerate()
            .map(|(i, v)| reader.number(v, &format!("{field}[{i}]")))
            .collect();
    }
    let Some(range) = value.as_table() else {
        return Err(reader.wrong_type(field, "a list of numbers or { start, stop, step }", value));
    };
    reader.reject_unknown(range, &format!("{field}."), &["start", "stop", "step"])?;
    let get = |key: &str| -> Result<f64, TrajectoryError> {
        let name = format!("{field}.{key}");
        match range.get(key) {
            Some(v) => reader.number(v, &name),
            None => Err(TrajectoryError::MissingField {
                origin: reader.origin.to_string(),
                field: name,
                expected: "a number".into(),
            }),
        }
    };
    let (start, stop, step) = (get("start")?, get("stop")?, get("step")?);
    let count = ((stop - start) / step + 1e-9).floor() + 1.0;
    if !(step > 0.0 && stop >= start && count <= MAX_RUNS as f64) {
        return Err(reader.out_of_range(
            &format!("{field}.step"),
            step,
            &format!("a step > 0 with start <= stop, at most {MAX_RUNS} values"),
        ));
    }
    Ok((0..count as usize)
        .map(|i| start + i as f64 * step)
        .collect())
}
