//! The per-design summary fields: the part of `map`'s summary.json that differs between the
//! designs of one sweep (the grid, and so `samples`, `box_mm` and `dims`, is common). Each is
//! named by its path in summary.json; the same paths are the columns of results.csv and the
//! names `[objective]` and `[constraints]` accept. Every value comes from
//! [`reduce`](crate::reduce), so a row and `map` agree by construction. The contract's metric
//! extremes (`LAYER_REDUCTIONS`) follow the fixed fields, and last the `dynamics.*` fields of
//! a spec with `accel_mm_s2`: the keys of the summary's `dynamics` object that differ between
//! designs (each [`DYNAMICS`] value's extreme, and the larger leg force), read from
//! [`DynamicsSummary`] itself, so they too are what `map --accel` writes. A spec without
//! `accel_mm_s2` has none of their columns ([`columns`]).

use std::sync::LazyLock;

use serde_json::{json, Map, Value};

use crate::contract::{LayerOp, DYNAMICS, LAYER_REDUCTIONS, METRICS};
use crate::summary::{DynamicsSummary, LEG_FORCE_KEY};
use crate::Reductions;

/// One summary field.
pub struct Field {
    /// Its path in summary.json, e.g. `cylinder.diameter_mm`.
    pub path: &'static str,
    /// A count of samples (printed as an integer).
    pub count: bool,
    /// Unit for labels: "mm", "L", "samples", or "" for a ratio.
    pub unit: &'static str,
    get: Getter,
}

enum Getter {
    Fixed(fn(&Reductions) -> Option<f64>),
    /// An extreme of the contract, by its path.
    Extreme,
    /// A key of the summary's `dynamics` object.
    Dynamics(&'static str),
}

/// The prefix of the dynamics fields: the summary's `dynamics` object.
const DYNAMICS_PREFIX: &str = "dynamics.";

impl Field {
    /// Its value; `dynamics` is the summary's `dynamics` object as summary.json writes it.
    fn value(&self, reductions: &Reductions, dynamics: Option<&Value>) -> Option<f64> {
        match self.get {
            Getter::Fixed(get) => get(reductions),
            Getter::Extreme => reductions.extremes.get(self.path).flatten(),
            Getter::Dynamics(key) => dynamics?.get(key)?.as_f64(),
        }
    }
}

const fn field(
    path: &'static str,
    count: bool,
    unit: &'static str,
    get: fn(&Reductions) -> Option<f64>,
) -> Field {
    Field {
        path,
        count,
        unit,
        get: Getter::Fixed(get),
    }
}

/// Every per-design field, in column order.
pub static FIELDS: LazyLock<Vec<Field>> = LazyLock::new(|| {
    let extremes = LAYER_REDUCTIONS
        .iter()
        .filter_map(|reduction| match reduction.op {
            LayerOp::MinReachable { metric } | LayerOp::MaxReachable { metric } => Some(Field {
                path: reduction.name,
                count: false,
                unit: METRICS[metric].unit,
                get: Getter::Extreme,
            }),
            _ => None,
        });
    let dynamics = DYNAMICS
        .iter()
        .map(|decl| (decl.summary, decl.unit))
        .chain([(LEG_FORCE_KEY, "N")])
        .map(|(key, unit)| Field {
            // Once per process: the paths live as long as FIELDS.
            path: Box::leak(format!("{DYNAMICS_PREFIX}{key}").into_boxed_str()),
            count: false,
            unit,
            get: Getter::Dynamics(key),
        });
    FIXED.into_iter().chain(extremes).chain(dynamics).collect()
});

/// The fields of a sweep's rows: every one with dynamics, else all but the `dynamics.*`
/// ones (they come last, so a field's column is the same in both).
pub fn columns(dynamics: bool) -> &'static [Field] {
    let all = FIELDS.as_slice();
    match dynamics {
        true => all,
        false => &all[..all.len() - all.iter().filter(|f| is_dynamics(f.path)).count()],
    }
}

/// Whether `path` is a `dynamics.*` field (only a spec with `accel_mm_s2` has them).
pub fn is_dynamics(path: &str) -> bool {
    path.starts_with(DYNAMICS_PREFIX)
}

const FIXED: [Field; 19] = [
    field("reachable", true, "samples", |r| Some(r.reachable as f64)),
    field("volume_l", false, "L", |r| Some(r.volume_l)),
    field("z_range_mm[0]", false, "mm", |r| r.z_range_mm.map(|z| z[0])),
    field("z_range_mm[1]", false, "mm", |r| r.z_range_mm.map(|z| z[1])),
    field("max_disc_diameter_mm", false, "mm", |r| {
        Some(r.max_disc_diameter_mm)
    }),
    field("max_disc_z_mm", false, "mm", |r| r.max_disc_z_mm),
    field("cylinder.diameter_mm", false, "mm", |r| {
        r.cylinder.map(|c| c.diameter_mm)
    }),
    field("cylinder.height_mm", false, "mm", |r| {
        r.cylinder.map(|c| c.height_mm)
    }),
    field("cylinder.z_top_mm", false, "mm", |r| {
        r.cylinder.map(|c| c.z_top_mm)
    }),
    field("cylinder.z_bottom_mm", false, "mm", |r| {
        r.cylinder.map(|c| c.z_bottom_mm)
    }),
    field("cylinder_at_diameter.diameter_mm", false, "mm", |r| {
        r.cylinder_at_diameter.map(|c| c.diameter_mm)
    }),
    field("cylinder_at_diameter.height_mm", false, "mm", |r| {
        r.cylinder_at_diameter.map(|c| c.height_mm)
    }),
    field("cylinder_at_diameter.z_top_mm", false, "mm", |r| {
        r.cylinder_at_diameter.and_then(|c| c.z_top_mm)
    }),
    field("cylinder_at_diameter.z_bottom_mm", false, "mm", |r| {
        r.cylinder_at_diameter.and_then(|c| c.z_bottom_mm)
    }),
    field("gci", false, "", |r| r.gci),
    field("near_type1", true, "samples", |r| Some(r.near_type1 as f64)),
    field("near_type2", true, "samples", |r| Some(r.near_type2 as f64)),
    field("ball_joint_limited", true, "samples", |r| {
        Some(r.ball_joint_limited as f64)
    }),
    field("assembly_mode_excluded", true, "samples", |r| {
        Some(r.assembly_mode_excluded as f64)
    }),
];

/// The column of `path`, if it is a field.
pub fn index(path: &str) -> Option<usize> {
    FIELDS.iter().position(|f| f.path == path)
}

/// Every field path, for messages.
pub fn accepted() -> String {
    let paths: Vec<&str> = FIELDS.iter().map(|f| f.path).collect();
    paths.join(", ")
}

/// The values of the [`columns`] of a row with (or without) `dynamics`, in order; `None`
/// where summary.json has null.
pub fn values(reductions: &Reductions, dynamics: Option<&DynamicsSummary>) -> Vec<Option<f64>> {
    let object = dynamics.map(|d| serde_json::to_value(d).expect("plain JSON"));
    columns(dynamics.is_some())
        .iter()
        .map(|f| f.value(reductions, object.as_ref()))
        .collect()
}

/// One value as summary.json writes it: counts as integers.
fn number(field: &Field, value: Option<f64>) -> Value {
    match value {
        None => Value::Null,
        Some(v) if field.count => json!(v as u64),
        Some(v) => json!(v),
    }
}

/// The values nested as in summary.json (`cylinder` is null when it is, `z_range_mm` a pair).
pub fn to_json(values: &[Option<f64>]) -> Value {
    let mut root = Map::new();
    for (field, &value) in FIELDS.iter().zip(values) {
        if let Some((name, rest)) = field.path.split_once('.') {
            let entry = root
                .entry(name.to_string())
                .or_insert_with(|| Value::Object(Map::new()));
            if let Value::Object(object) = entry {
                object.insert(rest.to_string(), number(field, value));
            }
        } else if let Some(name) = field.path.strip_suffix("[0]") {
            root.insert(name.to_string(), number(field, value));
        } else if let Some(name) = field.path.strip_suffix("[1]") {
            let low = root.remove(name).unwrap_or(Value::Null);
            let pair = match (low, value) {
                (Value::Null, _) | (_, None) => Value::Null,
                (low, Some(high)) => json!([low, high]),
            };
            root.insert(name.to_string(), pair);
        } else {
            root.insert(field.path.to_string(), number(field, value));
        }
    }
    // A cylinder that does not exist is null in summary.json, not an object of nulls.
    for name in ["cylinder", "cylinder_at_diameter"] {
        let empty = root
            .get(name)
            .and_then(Value::as_object)
            .is_some_and(|object| object.get("diameter_mm").is_none_or(Value::is_null));
        if empty {
            root.insert(name.to_string(), Value::Null);
        }
    }
    Value::Object(root)
}
