//! Field readers for the waypoint file: each turns a missing, mistyped or out-of-range
//! value into a [`TrajectoryError`] naming the field, its value and the accepted range.

use deltaspace_model::MAX_LENGTH_MM;
use glam::DVec3;

use super::TrajectoryError;

/// The largest speed, acceleration or jerk limit and the longest dwell a waypoint file may
/// give: beyond it a plan's arithmetic loses all meaning.
pub const MAX_NUMBER: f64 = 1e9;

/// Field readers that turn every mistake into an error naming the field.
pub(crate) struct Reader<'a> {
    pub origin: &'a str,
}

impl Reader<'_> {
    pub(crate) fn reject_unknown(
        &self,
        table: &toml::Table,
        prefix: &str,
        accepted: &[&str],
    ) -> Result<(), TrajectoryError> {
        match table.keys().find(|key| !accepted.contains(&key.as_str())) {
            Some(key) => Err(TrajectoryError::UnknownField {
                origin: self.origin.to_string(),
                field: format!("{prefix}{key}"),
                accepted: accepted.join(", "),
            }),
            None => Ok(()),
        }
    }

    pub(crate) fn wrong_type(
        &self,
        field: &str,
        expected: &str,
        found: &toml::Value,
    ) -> TrajectoryError {
        TrajectoryError::WrongType {
            origin: self.origin.to_string(),
            field: field.to_string(),
            expected: expected.to_string(),
            found: describe(found),
        }
    }

    pub(crate) fn out_of_range(&self, field: &str, value: f64, accepted: &str) -> TrajectoryError {
        TrajectoryError::OutOfRange {
            origin: self.origin.to_string(),
            field: field.to_string(),
            value,
            accepted: accepted.to_string(),
        }
    }

    pub(crate) fn choice(&self, field: &str, value: &str, accepted: &str) -> TrajectoryError {
        TrajectoryError::UnknownChoice {
            origin: self.origin.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            accepted: accepted.to_string(),
        }
    }

    pub(crate) fn conflict(&self, field: &str, message: &str) -> TrajectoryError {
        TrajectoryError::Conflict {
            origin: self.origin.to_string(),
            field: field.to_string(),
            message: message.to_string(),
        }
    }

    pub(crate) fn string<'v>(
        &self,
        value: &'v toml::Value,
        field: &str,
    ) -> Result<&'v str, TrajectoryError> {
        value
            .as_str()
            .ok_or_else(|| self.wrong_type(field, "a string", value))
    }

    /// `table[key]` as a table, if present.
    pub(crate) fn sub_table(
        &self,
        table: &toml::Table,
        key: &str,
    ) -> Result<Option<toml::Table>, TrajectoryError> {
        match table.get(key) {
            None => Ok(None),
            Some(value) => Ok(Some(
                value
                    .as_table()
                    .ok_or_else(|| self.wrong_type(key, "a table", value))?
                    .clone(),
            )),
        }
    }

    /// A number of any value, NaN and infinities included (TOML integers are accepted:
    /// `v_max = [3, 7, 3]`): the caller checks it against the field's own range, so that a
    /// NaN is refused with the same accepted range as any other value out of it.
    pub(crate) fn raw_number(
        &self,
        value: &toml::Value,
        field: &str,
    ) -> Result<f64, TrajectoryError> {
        match value {
            toml::Value::Integer(int) => Ok(*int as f64),
            toml::Value::Float(float) => Ok(*float),
            other => Err(self.wrong_type(field, "a number", other)),
        }
    }

    /// A number in `[low, high]` (NaN is not), else an error with `accepted`.
    pub(crate) fn number_in(
        &self,
        value: &toml::Value,
        field: &str,
        (low, high): (f64, f64),
        accepted: &str,
    ) -> Result<f64, TrajectoryError> {
        let number = self.raw_number(value, field)?;
        if (low..=high).contains(&number) {
            Ok(number)
        } else {
            Err(self.out_of_range(field, number, accepted))
        }
    }

    /// Three coordinates in mm, each of magnitude at most [`MAX_LENGTH_MM`] (what `ik`
    /// accepts).
    pub(crate) fn position(
        &self,
        value: &toml::Value,
        field: &str,
    ) -> Result<[f64; 3], TrajectoryError> {
        let xyz = self.vec3(value, field, false)?;
        for (axis, coordinate) in xyz.iter().enumerate() {
            // NaN is in no range.
            if !(-MAX_LENGTH_MM..=MAX_LENGTH_MM).contains(coordinate) {
                return Err(self.out_of_range(
                    &format!("{field}[{axis}]"),
                    *coordinate,
                    &format!("a coordinate in [−{MAX_LENGTH_MM:e}, {MAX_LENGTH_MM:e}] mm"),
                ));
            }
        }
        Ok(xyz)
    }

    /// Three numbers, unchecked (the caller checks its field's range); with `broadcast`, one
    /// number stands for all three axes.
    pub(crate) fn vec3(
        &self,
        value: &toml::Value,
        field: &str,
        broadcast: bool,
    ) -> Result<[f64; 3], TrajectoryError> {
        match value {
            toml::Value::Array(items) if items.len() == 3 => {
                let mut out = [0.0; 3];
                for (slot, (index, item)) in out.iter_mut().zip(items.iter().enumerate()) {
                    *slot = self.raw_number(item, &format!("{field}[{index}]"))?;
                }
                Ok(out)
            }
            toml::Value::Integer(_) | toml::Value::Float(_) if broadcast => {
                Ok([self.raw_number(value, field)?; 3])
            }
            other => Err(self.wrong_type(
                field,
                if broadcast {
                    "an array of 3 numbers (one per axis) or one number for all axes"
                } else {
                    "an array of 3 numbers [x, y, z]"
                },
                other,
            )),
        }
    }

    /// Three limits, each in (0, [`MAX_NUMBER`]].
    pub(crate) fn limits(
        &self,
        value: &toml::Value,
        field: &str,
        unit: &str,
    ) -> Result<[f64; 3], TrajectoryError> {
        let limits = self.vec3(value, field, true)?;
        for (index, limit) in limits.iter().enumerate() {
            // NaN fails both comparisons.
            if !(*limit > 0.0 && *limit <= MAX_NUMBER) {
                let name = match value {
                    toml::Value::Array(_) => format!("{field}[{index}]"),
                    _ => field.to_string(),
                };
                return Err(self.out_of_range(
                    &name,
                    *limit,
                    &format!("a limit in (0, {MAX_NUMBER:e}] {unit}"),
                ));
            }
        }
        Ok(limits)
    }

    pub(crate) fn points(&self, table: &toml::Table) -> Result<Vec<DVec3>, TrajectoryError> {
        let value = table
            .get("points")
            .ok_or_else(|| TrajectoryError::MissingField {
                origin: self.origin.to_string(),
                field: "points".into(),
                expected: "an array of at least 2 points [x, y, z] in mm".into(),
            })?;
        let toml::Value::Array(items) = value else {
            return Err(self.wrong_type("points", "an array of points [x, y, z]", value));
        };
        if items.len() < 2 {
            return Err(TrajectoryError::TooFewPoints {
                origin: self.origin.to_string(),
                count: items.len(),
            });
        }
        items
            .iter()
            .enumerate()
            .map(|(index, item)| {
                Ok(DVec3::from_array(
                    self.position(item, &format!("points[{index}]"))?,
                ))
            })
            .collect()
    }
}

/// A TOML value's kind and text, for "found …" in messages.
fn describe(value: &toml::Value) -> String {
    let kind = match value {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a float",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a datetime",
        toml::Value::Array(items) => return format!("an array of {} item(s)", items.len()),
        toml::Value::Table(_) => "a table",
    };
    format!("{kind} ({value})")
}
