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

use super::control::ControlSpec;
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
            let counts: Vec<String> = vary.iter().map(|(_, v)| v.len().to_string()).collect();
            return Err(reader.conflict(
                "vary",
                &format!(
                    "its lists make {runs:.0} runs ({}): accepted a product of at most \
                     {MAX_RUNS} runs",
                    counts.join(" × ")
                ),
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

/// A list of numbers, or { start, stop, step } (stop included within 1e-9 of a step). The
/// values are not checked here: each run checks its own against the key's range, NaN too,
/// as the base's values are.
fn values(reader: &Reader, value: &toml::Value, field: &str) -> Result<Vec<f64>, TrajectoryError> {
    if let Some(list) = value.as_array() {
        if list.is_empty() || list.len() > MAX_RUNS {
            let what = if list.is_empty() {
                "an empty list (0 values)".to_string()
            } else {
                format!("a list of {} values", list.len())
            };
            return Err(reader.conflict(
                field,
                &format!("{what}: accepted a list of 1 to {MAX_RUNS} values"),
            ));
        }
        return list
            .iter()
            .enumerate()
            .map(|(i, v)| reader.raw_number(v, &format!("{field}[{i}]")))
            .collect();
    }
    let Some(range) = value.as_table() else {
        return Err(reader.wrong_type(field, "a list of numbers or { start, stop, step }", value));
    };
    reader.reject_unknown(range, &format!("{field}."), &["start", "stop", "step"])?;
    let get = |key: &str| -> Result<f64, TrajectoryError> {
        let name = format!("{field}.{key}");
        match range.get(key) {
            Some(v) => reader.raw_number(v, &name),
            None => Err(TrajectoryError::MissingField {
                origin: reader.origin.to_string(),
                field: name,
                expected: "a number".into(),
            }),
        }
    };
    let (start, stop, step) = (get("start")?, get("stop")?, get("step")?);
    if !start.is_finite() {
        return Err(reader.out_of_range(
            &format!("{field}.start"),
            start,
            "a finite first value (each run checks its value against the key's range)",
        ));
    }
    if !(stop.is_finite() && stop >= start) {
        return Err(reader.out_of_range(
            &format!("{field}.stop"),
            stop,
            &format!("a finite last value >= start ({start})"),
        ));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(reader.out_of_range(&format!("{field}.step"), step, "a finite step > 0"));
    }
    let count = ((stop - start) / step + 1e-9).floor() + 1.0;
    if count > MAX_RUNS as f64 {
        return Err(reader.conflict(
            field,
            &format!(
                "{{ start = {start}, stop = {stop}, step = {step} }} makes {count:.0} values: \
                 accepted at most {MAX_RUNS} (a step >= {})",
                round_up((stop - start) / (MAX_RUNS - 1) as f64)
            ),
        ));
    }
    Ok((0..count as usize)
        .map(|i| start + i as f64 * step)
        .collect())
}

/// A lower bound `x` > 0 on a step rounded up to 6 significant digits, for a message: the
/// count forgives 1e-9 of a step, so may the rounding.
fn round_up(x: f64) -> f64 {
    let scale = 10f64.powi(5 - x.log10().floor() as i32);
    (x * scale * (1.0 - 1e-9)).ceil() / scale
}

/// "N run" or "N runs".
pub fn runs(count: usize) -> String {
    format!("{count} run{}", if count == 1 { "" } else { "s" })
}

/// Notes on a batch's gain settings ([`ControlSpec::gain_notes`]): `base` as
/// `simulate --batch` merged it (the waypoint file's `[control]`, the spec's over it, the
/// flags over both), with the `[vary]` gains; a key is named in the spec or else in the
/// waypoint file `waypoints_origin`.
pub fn gain_notes(file: &BatchFile, waypoints_origin: &str, base: &ControlSpec) -> Vec<String> {
    let mut base = *base;
    for (key, values) in &file.vary {
        if matches!(*key, "kp" | "kd") {
            base.set(key, values[0]);
        }
    }
    let in_spec = |key: &str| file.control.as_ref().is_some_and(|t| t.contains_key(key));
    base.gain_notes(&|key| {
        if in_spec(key) {
            file.origin.clone()
        } else {
            waypoints_origin.to_string()
        }
    })
}
