//! What changed between the spec an output folder was computed for (sweep.json) and the spec
//! of this run, key by key in the spec file's own words, split by what each change means for
//! the rows already computed: a change of the table (robot, `[params]`, grid, diameter,
//! thresholds, `accel_mm_s2`, `payload_kg`) makes them another sweep's; a change of the ranking (`[objective]`,
//! `[constraints]`, `[plot]`) keeps them valid; the name (the spec file's stem) and `batch`
//! change neither.

use serde::Serialize;

use super::spec::SweepSpec;
use deltaspace_model::{excerpt, EXCERPT_CHARS};

/// The changes from one spec to another, each as "KEY: BEFORE → AFTER".
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Changes {
    /// Changes that invalidate the rows.
    pub table: Vec<String>,
    /// Changes of the ranking only.
    pub ranking: Vec<String>,
    /// The new name, when the spec file's stem changed (`before`, `after`).
    pub name: Option<(String, String)>,
}

impl Changes {
    /// The changes from `before` to `after`. Values are compared as their normalised JSON,
    /// the very form [`SweepSpec::table_hash`] digests.
    pub fn between(before: &SweepSpec, after: &SweepSpec) -> Self {
        let mut changes = Changes::default();
        let table = &mut changes.table;
        robot(before, after, table);
        params(before, after, table);
        for (key, a, b) in [
            ("step", json(&before.step_mm), json(&after.step_mm)),
            ("box", json(&before.box_mm), json(&after.box_mm)),
            (
                "cylinder_diameter",
                json(&before.cylinder_diameter_mm),
                json(&after.cylinder_diameter_mm),
            ),
            (
                "near_type1",
                json(&before.near_type1),
                json(&after.near_type1),
            ),
            (
                "near_type2",
                json(&before.near_type2),
                json(&after.near_type2),
            ),
            (
                "accel_mm_s2",
                json(&before.accel_mm_s2),
                json(&after.accel_mm_s2),
            ),
            (
                "payload_kg",
                json(&before.payload_kg),
                json(&after.payload_kg),
            ),
        ] {
            compare(key, &a, &b, table);
        }
        let ranking = &mut changes.ranking;
        if before.objective != after.objective {
            ranking.push(format!(
                "[objective]: {} → {}",
                quote(&before.objective.describe()),
                quote(&after.objective.describe())
            ));
        }
        if before.constraints != after.constraints {
            let list = |spec: &SweepSpec| {
                let all: Vec<String> = spec.constraints.iter().map(|c| c.describe()).collect();
                if all.is_empty() {
                    "none".to_string()
                } else {
                    quote(&all.join(", "))
                }
            };
            ranking.push(format!("[constraints]: {} → {}", list(before), list(after)));
        }
        compare(
            "[plot]",
            &json(&before.plot),
            &json(&after.plot),
            &mut changes.ranking,
        );
        if before.name != after.name {
            changes.name = Some((before.name.clone(), after.name.clone()));
        }
        changes
    }
}

fn json(value: &impl Serialize) -> serde_json::Value {
    serde_json::to_value(value).unwrap_or(serde_json::Value::Null)
}

fn quote(text: &str) -> String {
    excerpt(text, 2 * EXCERPT_CHARS)
}

/// "KEY: BEFORE → AFTER" when the two differ (null reads "none").
fn compare(key: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
    if a != b {
        let show = |v: &serde_json::Value| match v {
            serde_json::Value::Null => "none".to_string(),
            other => quote(&other.to_string()),
        };
        out.push(format!("{key}: {} → {}", show(a), show(b)));
    }
}

/// The base robot's fields that changed, as `robot.FIELD`.
fn robot(before: &SweepSpec, after: &SweepSpec, out: &mut Vec<String>) {
    let (a, b) = (json(&before.robot), json(&after.robot));
    let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
        return compare("robot", &a, &b, out);
    };
    let mut keys: Vec<&String> = a.keys().collect();
    keys.extend(b.keys().filter(|key| !a.contains_key(*key)));
    for key in keys {
        let none = serde_json::Value::Null;
        compare(
            &format!("robot.{key}"),
            a.get(key).unwrap_or(&none),
            b.get(key).unwrap_or(&none),
            out,
        );
    }
}

/// The swept parameters: their order (it fixes the design numbering), then each one's values.
fn params(before: &SweepSpec, after: &SweepSpec, out: &mut Vec<String>) {
    let names =
        |spec: &SweepSpec| -> Vec<String> { spec.params.iter().map(|p| p.name.clone()).collect() };
    let (a, b) = (names(before), names(after));
    if a != b {
        out.push(format!(
            "[params]: {} → {}",
            quote(&a.join(", ")),
            quote(&b.join(", "))
        ));
        return;
    }
    for (p, q) in before.params.iter().zip(&after.params) {
        compare(
            &format!("[params] {}", p.name),
            &json(&p.values),
            &json(&q.values),
            out,
        );
    }
}
