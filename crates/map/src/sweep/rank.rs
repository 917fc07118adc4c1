//! Which rows are feasible under the spec's constraints and which one is best.

use std::cmp::Ordering;

use super::criteria::{Constraint, Objective};
use super::fields;
use super::results::Row;

fn value(row: &Row, field: &str) -> Option<f64> {
    let column = fields::index(field)?;
    row.fields.as_ref()?.get(column).copied().flatten()
}

/// The value of the objective for `row`, if it has one.
pub fn objective_value(row: &Row, objective: &Objective) -> Option<f64> {
    value(row, &objective.field)
}

/// A row is feasible when it was computed, satisfies every constraint and has an
/// objective value.
pub fn feasible(row: &Row, objective: &Objective, constraints: &[Constraint]) -> bool {
    row.error.is_none()
        && objective_value(row, objective).is_some()
        && constraints.iter().all(|c| c.holds(value(row, &c.field)))
}

/// The constraints `row` fails.
pub fn failed<'a>(row: &Row, constraints: &'a [Constraint]) -> Vec<&'a Constraint> {
    constraints
        .iter()
        .filter(|c| !c.holds(value(row, &c.field)))
        .collect()
}

/// The positions in `rows` of the feasible rows, best first.
pub fn ranking(rows: &[Row], objective: &Objective, constraints: &[Constraint]) -> Vec<usize> {
    let primary = |row: &Row| objective_value(row, objective).unwrap_or(f64::NAN);
    let rank = |a: &Row, b: &Row| {
        objective
            .direction
            .order(primary(a), primary(b))
            .then_with(|| match &objective.then {
                Some((field, direction)) => match (value(a, field), value(b, field)) {
                    (Some(x), Some(y)) => direction.order(x, y),
                    (Some(_), None) => Ordering::Less,
                    (None, Some(_)) => Ordering::Greater,
                    (None, None) => Ordering::Equal,
                },
                None => Ordering::Equal,
            })
            .then(a.design.cmp(&b.design))
    };
    let mut order: Vec<usize> = (0..rows.len())
        .filter(|&i| feasible(&rows[i], objective, constraints))
        .collect();
    order.sort_by(|&a, &b| rank(&rows[a], &rows[b]));
    order
}

/// The position in `rows` of the best feasible row, if any.
pub fn best(rows: &[Row], objective: &Objective, constraints: &[Constraint]) -> Option<usize> {
    ranking(rows, objective, constraints).first().copied()
}
