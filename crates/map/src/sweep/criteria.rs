//! The objective and the constraints of a sweep spec, as read from its TOML.

use std::cmp::Ordering;

use serde::{Deserialize, Serialize};

use super::error::SweepError;
use deltaspace_model::{excerpt, EXCERPT_CHARS};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Maximise,
    Minimise,
}

impl Direction {
    pub fn word(self) -> &'static str {
        match self {
            Direction::Maximise => "maximise",
            Direction::Minimise => "minimise",
        }
    }

    /// `a` before `b` when `a` is better.
    pub(super) fn order(self, a: f64, b: f64) -> Ordering {
        match self {
            Direction::Maximise => b.total_cmp(&a),
            Direction::Minimise => a.total_cmp(&b),
        }
    }
}

/// Maximise or minimise one summary field; ties go to `then`, then to the lower design index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Objective {
    pub field: String,
    pub direction: Direction,
    pub then: Option<(String, Direction)>,
}

fn direction_key(key: &str) -> Option<(bool, Direction)> {
    match key {
        "maximise" | "maximize" => Some((false, Direction::Maximise)),
        "minimise" | "minimize" => Some((false, Direction::Minimise)),
        "then_maximise" | "then_maximize" => Some((true, Direction::Maximise)),
        "then_minimise" | "then_minimize" => Some((true, Direction::Minimise)),
        _ => None,
    }
}

impl Objective {
    pub fn read(table: &toml::Table) -> Result<Self, SweepError> {
        let bad = |message: String| SweepError::BadObjective { message };
        let mut primary = None;
        let mut then = None;
        for (key, value) in table {
            let (is_then, direction) = direction_key(key)
                .ok_or_else(|| bad(format!("unknown key `{}`", excerpt(key, EXCERPT_CHARS))))?;
            let field = value
                .as_str()
                .ok_or_else(|| {
                    bad(format!(
                        "{key} = {}: give a field name as a string",
                        excerpt(&value.to_string(), EXCERPT_CHARS)
                    ))
                })?
                .to_string();
            let slot = if is_then { &mut then } else { &mut primary };
            if slot.replace((field, direction)).is_some() {
                return Err(bad(format!(
                    "more than one {}objective",
                    if is_then { "tie-break " } else { "" }
                )));
            }
        }
        let (field, direction) = primary.ok_or_else(|| bad("no objective".into()))?;
        Ok(Objective {
            field,
            direction,
            then,
        })
    }

    /// "maximise cylinder_at_diameter.height_mm (ties: maximise gci)".
    pub fn describe(&self) -> String {
        let mut text = format!("{} {}", self.direction.word(), self.field);
        if let Some((field, direction)) = &self.then {
            text.push_str(&format!(" (ties: {} {field})", direction.word()));
        }
        text
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Op {
    #[serde(rename = ">=")]
    Ge,
    #[serde(rename = ">")]
    Gt,
    #[serde(rename = "<=")]
    Le,
    #[serde(rename = "<")]
    Lt,
}

impl Op {
    pub fn symbol(self) -> &'static str {
        match self {
            Op::Ge => ">=",
            Op::Gt => ">",
            Op::Le => "<=",
            Op::Lt => "<",
        }
    }
}

/// `field OP bound`; a field that is null for a design (no cylinder, say) fails it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Constraint {
    pub field: String,
    pub op: Op,
    pub bound: f64,
}

impl Constraint {
    /// `field = ">= 0.2"` or `field = [">= 0.2", "< 0.5"]`.
    pub fn read(field: &str, value: &toml::Value) -> Result<Vec<Constraint>, SweepError> {
        let texts: Vec<&toml::Value> = match value {
            toml::Value::Array(items) => items.iter().collect(),
            single => vec![single],
        };
        texts
            .into_iter()
            .map(|item| {
                let bad = || SweepError::BadConstraint {
                    field: field.to_string(),
                    text: item.to_string(),
                };
                let text = item.as_str().ok_or_else(bad)?.trim();
                let (op, rest) = [(">=", Op::Ge), ("<=", Op::Le), (">", Op::Gt), ("<", Op::Lt)]
                    .into_iter()
                    .find_map(|(symbol, op)| text.strip_prefix(symbol).map(|rest| (op, rest)))
                    .ok_or_else(bad)?;
                let bound: f64 = rest.trim().parse().map_err(|_| bad())?;
                if !bound.is_finite() {
                    return Err(bad());
                }
                Ok(Constraint {
                    field: field.to_string(),
                    op,
                    bound,
                })
            })
            .collect()
    }

    pub fn holds(&self, value: Option<f64>) -> bool {
        value.is_some_and(|v| match self.op {
            Op::Ge => v >= self.bound,
            Op::Gt => v > self.bound,
            Op::Le => v <= self.bound,
            Op::Lt => v < self.bound,
        })
    }

    pub fn describe(&self) -> String {
        format!("{} {} {}", self.field, self.op.symbol(), self.bound)
    }
}
