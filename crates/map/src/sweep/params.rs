//! The swept parameters: which geometry fields may vary, how a value list or a
//! `{start, stop, step}` range is read, and how a design index maps to one geometry.

use serde::{Deserialize, Serialize};

use super::error::SweepError;
use deltaspace_model::{excerpt, Architecture, Geometry, EXCERPT_CHARS};

/// The linear delta's fields a sweep may vary (the kinematic ones; masses and the
/// drawing-only rod spacing do not change the workspace).
pub const PARAM_NAMES: [&str; 10] = [
    "base_radius",
    "effector_radius",
    "rod_length",
    "rail_angle_deg",
    "azimuths_deg[0]",
    "azimuths_deg[1]",
    "azimuths_deg[2]",
    "stroke_min",
    "stroke_max",
    "ball_joint_cone_deg",
];

/// The rotary delta's fields a sweep may vary (DESIGN §7's kinematic keys).
pub const ROTARY_PARAM_NAMES: [&str; 10] = [
    "base_radius",
    "effector_radius",
    "upper_arm_length",
    "rod_length",
    "azimuths_deg[0]",
    "azimuths_deg[1]",
    "azimuths_deg[2]",
    "joint_min_deg",
    "joint_max_deg",
    "ball_joint_cone_deg",
];

/// The fields a sweep of a robot of `architecture` may vary (one sweep, one architecture).
pub fn param_names(architecture: Architecture) -> &'static [&'static str] {
    match architecture {
        Architecture::LinearDelta => &PARAM_NAMES,
        Architecture::RotaryDelta => &ROTARY_PARAM_NAMES,
    }
}

/// A range may hold at most this many values before the design count is even formed.
const MAX_RANGE_VALUES: f64 = 1e12;

/// One swept field and its values, in the order the designs take them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub values: Vec<f64>,
}

/// Unit of a parameter, for labels.
pub fn unit(name: &str) -> &'static str {
    if name.ends_with("_deg") || name.starts_with("azimuths_deg") {
        "deg"
    } else {
        "mm"
    }
}

/// Sets field `name` of `geometry`; false (and nothing set) when `name` is not in its
/// architecture's [`param_names`], which a read spec never holds.
pub fn apply(geometry: &mut Geometry, name: &str, value: f64) -> bool {
    match geometry {
        Geometry::Linear(geometry) => match name {
            "base_radius" => geometry.base_radius = value,
            "effector_radius" => geometry.effector_radius = value,
            "rod_length" => geometry.rod_length = value,
            "rail_angle_deg" => geometry.rail_angle_deg = value,
            "azimuths_deg[0]" => geometry.azimuths_deg[0] = value,
            "azimuths_deg[1]" => geometry.azimuths_deg[1] = value,
            "azimuths_deg[2]" => geometry.azimuths_deg[2] = value,
            "stroke_min" => geometry.stroke_min = value,
            "stroke_max" => geometry.stroke_max = value,
            "ball_joint_cone_deg" => geometry.ball_joint_cone_deg = Some(value),
            _ => return false,
        },
        Geometry::Rotary(geometry) => match name {
            "base_radius" => geometry.base_radius = value,
            "effector_radius" => geometry.effector_radius = value,
            "upper_arm_length" => geometry.upper_arm_length = value,
            "rod_length" => geometry.rod_length = value,
            "azimuths_deg[0]" => geometry.azimuths_deg[0] = value,
            "azimuths_deg[1]" => geometry.azimuths_deg[1] = value,
            "azimuths_deg[2]" => geometry.azimuths_deg[2] = value,
            "joint_min_deg" => geometry.joint_min_deg = value,
            "joint_max_deg" => geometry.joint_max_deg = value,
            "ball_joint_cone_deg" => geometry.ball_joint_cone_deg = Some(value),
            _ => return false,
        },
    }
    true
}

/// `name` is one of the fields a sweep of `architecture` may vary.
pub fn check_name(name: &str, architecture: Architecture) -> Result<(), SweepError> {
    let names = param_names(architecture);
    if names.contains(&name) {
        return Ok(());
    }
    Err(SweepError::UnknownParam {
        name: name.to_string(),
        accepted: format!("({}) {}", architecture.name(), names.join(", ")),
    })
}

/// A TOML value as the spec wrote it, cut to a short excerpt for messages.
fn quote(value: &impl std::fmt::Display) -> String {
    excerpt(&value.to_string(), EXCERPT_CHARS)
}

/// A value written in a spec: a TOML integer or float.
fn number(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

fn bad(name: &str, message: impl Into<String>) -> SweepError {
    SweepError::BadParam {
        name: name.to_string(),
        message: message.into(),
    }
}

/// A parameter as written, before its values are listed.
pub enum Values {
    List(Vec<f64>),
    Range { start: f64, step: f64, count: u64 },
}

impl Values {
    pub fn count(&self) -> u64 {
        match self {
            Values::List(values) => values.len() as u64,
            Values::Range { count, .. } => *count,
        }
    }

    /// The values; ranges are rounded to 12 significant digits so that 0.1-steps print as
    /// 0.3, not 0.30000000000000004.
    pub fn expand(&self) -> Vec<f64> {
        match self {
            Values::List(values) => values.clone(),
            Values::Range { start, step, count } => (0..*count)
                .map(|i| {
                    let value = start + i as f64 * step;
                    format!("{value:.11e}").parse().unwrap_or(value)
                })
                .collect(),
        }
    }
}

/// Reads `name = [v, ...]` or `name = {start, stop, step}` (stop included when it lands on
/// the step).
pub fn read(
    name: &str,
    value: &toml::Value,
    architecture: Architecture,
) -> Result<Values, SweepError> {
    check_name(name, architecture)?;
    match value {
        toml::Value::Array(items) => {
            if items.is_empty() {
                return Err(bad(
                    name,
                    "the value list is empty; give at least one value",
                ));
            }
            let mut values = Vec::with_capacity(items.len());
            for item in items {
                let v = number(item)
                    .ok_or_else(|| bad(name, format!("{} is not a number", quote(item))))?;
                if !v.is_finite() {
                    return Err(bad(name, format!("{v} is not a finite number")));
                }
                if values.contains(&v) {
                    return Err(bad(name, format!("{v} is listed twice")));
                }
                values.push(v);
            }
            Ok(Values::List(values))
        }
        toml::Value::Table(table) => {
            for key in table.keys() {
                if !["start", "stop", "step"].contains(&key.as_str()) {
                    return Err(bad(
                        name,
                        format!(
                            "unknown key `{}` in a range; accepted: start, stop, step",
                            quote(key)
                        ),
                    ));
                }
            }
            let get = |key: &str| -> Result<f64, SweepError> {
                let item = table.get(key).ok_or_else(|| {
                    bad(
                        name,
                        format!("a range needs `{key}`: {{ start, stop, step }}"),
                    )
                })?;
                let v = number(item)
                    .ok_or_else(|| bad(name, format!("{key} = {} is not a number", quote(item))))?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(bad(name, format!("{key} = {v} is not a finite number")))
                }
            };
            let (start, stop, step) = (get("start")?, get("stop")?, get("step")?);
            if step <= 0.0 {
                return Err(bad(name, format!("step = {step}: accepted a step > 0")));
            }
            if stop < start {
                return Err(bad(
                    name,
                    format!("stop = {stop} < start = {start}: the range is empty"),
                ));
            }
            // The slack keeps a stop that is a whole number of steps away inside.
            let steps = ((stop - start) / step * (1.0 + 1e-12) + 1e-9).floor();
            if steps + 1.0 > MAX_RANGE_VALUES {
                let count = steps + 1.0;
                let count = if count.is_finite() {
                    format!("{count:.3e}")
                } else {
                    "more than 1.8e308".into()
                };
                return Err(bad(
                    name,
                    format!(
                        "step = {step} makes {count} values from {start} to {stop}: accepted a \
                         step ≥ {:.4e} (at most {MAX_RANGE_VALUES:.0e} values a range; a sweep \
                         runs at most --max-designs of them)",
                        (stop - start) / (MAX_RANGE_VALUES - 1.0) * (1.0 + 1e-9)
                    ),
                ));
            }
            Ok(Values::Range {
                start,
                step,
                count: steps as u64 + 1,
            })
        }
        other => Err(bad(
            name,
            format!(
                "{} is neither a value list [a, b, ...] nor a range {{ start, stop, step }}",
                quote(other)
            ),
        )),
    }
}

/// The values of every parameter for design `index`: the last parameter varies fastest.
pub fn design_values(params: &[Param], index: u64) -> Vec<f64> {
    let mut rest = index;
    let mut values = vec![0.0; params.len()];
    for (slot, param) in values.iter_mut().zip(params).rev() {
        let n = param.values.len() as u64;
        *slot = param.values[(rest % n) as usize];
        rest /= n;
    }
    values
}

/// The base geometry with design `index`'s values applied, named `<sweep>-design-<index>`.
pub fn design_geometry(base: &Geometry, params: &[Param], sweep: &str, index: u64) -> Geometry {
    let mut geometry = base.clone();
    for (param, value) in params.iter().zip(design_values(params, index)) {
        let known = apply(&mut geometry, &param.name, value);
        debug_assert!(known, "{} is checked when the spec is read", param.name);
    }
    geometry.set_name(format!("{sweep}-design-{index}"));
    geometry
}
