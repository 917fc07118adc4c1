//! The waypoint file (TOML) and its validation. Parsed by hand from a `toml::Table`, not by
//! serde derive, so that every error can name the exact field (`segments[1].v_max[2]`), its
//! value and the accepted range.
//!
//! ```toml
//! planner = "seed"            # "seed" | "trapezoid" (default) | "scurve"
//! offset = [0, 0, 70]         # mm, added to every point
//! points = [[-60, 40, 335], [-40, -90, 335], [-40, -90, 360]]
//! mode = "linear"             # "linear" (moveL) | "joint" (moveJ), per segment
//! v_max = [3, 7, 3]           # per axis: mm/s (linear) or mm/s of carriage travel (joint)
//! a_max = [1, 1, 1]           # per axis: mm/s² (linear) or mm/s² of carriage travel (joint)
//! # j_max = [5, 5, 5]         # mm/s³, planner = "scurve" only
//! # dwell = 0.5               # s at rest after each segment
//! # blend = true              # continuous motion through the via points
//! # joint_v_max = 50          # drive limits (mm/s, mm/s²), checked on every sample
//! # joint_a_max = 500
//! # payload_kg = 0.5         # kg at the platform centre, instead of [masses] payload_kg
//! # [[segments]]              # optional, one per segment: overrides of the keys above
//! # mode = "joint"
//! ```

use glam::DVec3;

use super::fields::{Reader, MAX_NUMBER};
use super::TrajectoryError;
use crate::input::{read_capped, toml_message, TOML_CAP};

/// Which space a segment is planned in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// moveL: a straight line in task space, per-axis limits on x, y, z.
    Linear,
    /// moveJ: a straight line in joint space (carriage travel); the TCP path is curved.
    Joint,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Linear => "linear",
            Mode::Joint => "joint",
        }
    }

    /// The names of the three planned axes.
    pub fn axis_names(self) -> [&'static str; 3] {
        match self {
            Mode::Linear => ["x", "y", "z"],
            Mode::Joint => ["q1", "q2", "q3"],
        }
    }

    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "linear" => Some(Mode::Linear),
            "joint" => Some(Mode::Joint),
            _ => None,
        }
    }
}

/// How the per-axis profiles are built (see [`super::profile`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Planner {
    /// The seed's `trajectory_gen`, arithmetic reproduced exactly.
    Seed,
    /// The synchronised trapezoid, corrected: limits hold on every axis, no 0/0.
    Trapezoid,
    /// Jerk-limited 7-phase profile, synchronised the same way.
    SCurve,
}

impl Planner {
    pub fn name(self) -> &'static str {
        match self {
            Planner::Seed => "seed",
            Planner::Trapezoid => "trapezoid",
            Planner::SCurve => "scurve",
        }
    }

    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "seed" => Some(Planner::Seed),
            "trapezoid" => Some(Planner::Trapezoid),
            "scurve" => Some(Planner::SCurve),
            _ => None,
        }
    }
}

pub(super) const MODES: &str = "\"linear\", \"joint\"";
pub(super) const PLANNERS: &str = "\"seed\", \"trapezoid\", \"scurve\"";

/// One segment, `points[k]` → `points[k+1]`, with every default resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentSpec {
    pub mode: Mode,
    /// Per-axis speed limit of the planned space: mm/s, or mm/s of carriage travel.
    pub v_max: [f64; 3],
    /// Per-axis acceleration limit: mm/s², or mm/s² of carriage travel.
    pub a_max: [f64; 3],
    /// Per-axis jerk limit (mm/s³), required by the S-curve planner.
    pub j_max: Option<[f64; 3]>,
    /// Time at rest after the segment, s.
    pub dwell: f64,
    /// Blend into the next segment instead of stopping at the via point.
    pub blend: bool,
}

/// A validated waypoint file.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    /// Where the file came from, for messages.
    pub origin: String,
    /// The file's optional `name`, carried into the report.
    pub name: Option<String>,
    pub planner: Planner,
    /// Added to every point, mm.
    pub offset: DVec3,
    /// The points as written in the file (offset not applied), mm.
    pub points: Vec<DVec3>,
    /// `points.len() − 1` segments.
    pub segments: Vec<SegmentSpec>,
    /// Drive speed limit per leg, mm/s of carriage travel.
    pub joint_v_max: Option<[f64; 3]>,
    /// Drive acceleration limit per leg, mm/s².
    pub joint_a_max: Option<[f64; 3]>,
    /// The payload of this trajectory, kg, in place of the robot's `[masses] payload_kg`.
    pub payload_kg: Option<f64>,
    /// The `[control]` table, which `simulate` reads (`crate::simulation::ControlSpec`);
    /// `traj` plans without it.
    pub control: Option<toml::Table>,
}

/// Command-line replacements for the file's choices (the seed runs one example twice, once
/// with moveL and once with moveJ).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub mode: Option<Mode>,
    pub planner: Option<Planner>,
}

const TOP_KEYS: [&str; 15] = [
    "name",
    "planner",
    "offset",
    "points",
    "mode",
    "v_max",
    "a_max",
    "j_max",
    "dwell",
    "blend",
    "joint_v_max",
    "joint_a_max",
    "payload_kg",
    "segments",
    "control",
];
const SEGMENT_KEYS: [&str; 6] = ["mode", "v_max", "a_max", "j_max", "dwell", "blend"];

impl Waypoints {
    /// The points with the offset applied: the targets the robot is commanded to.
    pub fn targets(&self) -> Vec<DVec3> {
        self.points.iter().map(|p| *p + self.offset).collect()
    }

    /// Reads and validates a waypoint file (at most [`TOML_CAP`] bytes of it).
    pub fn from_file(
        path: &std::path::Path,
        overrides: Overrides,
    ) -> Result<Self, TrajectoryError> {
        let text =
            read_capped(path, TOML_CAP, "waypoint file").map_err(|err| TrajectoryError::Read {
                path: path.display().to_string(),
                message: err.to_string(),
            })?;
        Self::parse(&text, &path.display().to_string(), overrides)
    }

    /// Parses and validates a waypoint file's text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str, overrides: Overrides) -> Result<Self, TrajectoryError> {
        let table: toml::Table =
            text.parse()
                .map_err(|err: toml::de::Error| TrajectoryError::Parse {
                    origin: origin.to_string(),
                    message: toml_message(text, &err),
                })?;
        let reader = Reader { origin };
        reader.reject_unknown(&table, "", &TOP_KEYS)?;

        let name = match table.get("name") {
            None => None,
            Some(value) => Some(reader.string(value, "name")?.to_string()),
        };
        let planner = match table.get("planner") {
            None => Planner::Trapezoid,
            Some(value) => {
                let name = reader.string(value, "planner")?;
                Planner::parse(name).ok_or_else(|| reader.choice("planner", name, PLANNERS))?
            }
        };
        let planner = overrides.planner.unwrap_or(planner);
        let offset = match table.get("offset") {
            None => DVec3::ZERO,
            Some(value) => DVec3::from_array(reader.position(value, "offset")?),
        };
        let points = reader.points(&table)?;

        let defaults = segment_fields(&reader, &table, "")?;
        let count = points.len() - 1;
        let overrides_per_segment = match table.get("segments") {
            None => vec![SegmentFields::default(); count],
            Some(toml::Value::Array(items)) => {
                if items.len() != count {
                    return Err(TrajectoryError::SegmentCount {
                        origin: origin.to_string(),
                        count: items.len(),
                        points: points.len(),
                        expected: count,
                    });
                }
                let mut parsed = Vec::with_capacity(count);
                for (index, item) in items.iter().enumerate() {
                    let prefix = format!("segments[{index}].");
                    let toml::Value::Table(segment) = item else {
                        return Err(reader.wrong_type(
                            &format!("segments[{index}]"),
                            "a [[segments]] table",
                            item,
                        ));
                    };
                    reader.reject_unknown(segment, &prefix, &SEGMENT_KEYS)?;
                    parsed.push(segment_fields(&reader, segment, &prefix)?);
                }
                parsed
            }
            Some(other) => {
                return Err(reader.wrong_type("segments", "an array of [[segments]] tables", other))
            }
        };

        let mut segments = Vec::with_capacity(count);
        for (index, own) in overrides_per_segment.iter().enumerate() {
            // A missing value is named where the user would add it: in the segment's own
            // table when the file has [[segments]], at the top level otherwise.
            let field_name = |key: &str| {
                if table.contains_key("segments") {
                    format!("segments[{index}].{key}")
                } else {
                    key.to_string()
                }
            };
            let missing = |key: &str, expected: &str| TrajectoryError::MissingField {
                origin: origin.to_string(),
                field: field_name(key),
                expected: expected.to_string(),
            };
            let mode = overrides
                .mode
                .or(own.mode)
                .or(defaults.mode)
                .ok_or_else(|| missing("mode", &format!("one of {MODES}")))?;
            let v_max = own.v_max.or(defaults.v_max).ok_or_else(|| {
                missing(
                    "v_max",
                    "per-axis speed limits [vx, vy, vz] in mm/s (joint moves: mm/s of carriage travel)",
                )
            })?;
            let a_max = own.a_max.or(defaults.a_max).ok_or_else(|| {
                missing(
                    "a_max",
                    "per-axis acceleration limits in mm/s² (joint moves: mm/s² of carriage travel)",
                )
            })?;
            let j_max = own.j_max.or(defaults.j_max);
            if planner == Planner::SCurve && j_max.is_none() {
                return Err(missing(
                    "j_max",
                    "per-axis jerk limits in mm/s³, which planner = \"scurve\" needs",
                ));
            }
            let dwell = own.dwell.or(defaults.dwell).unwrap_or(0.0);
            let explicit_blend = own.blend;
            let blend = own.blend.or(defaults.blend).unwrap_or(false) && index + 1 < count;
            if explicit_blend == Some(true) && index + 1 == count {
                return Err(reader.conflict(
                    &format!("segments[{index}].blend"),
                    "the last segment has no next segment to blend into",
                ));
            }
            segments.push(SegmentSpec {
                mode,
                v_max,
                a_max,
                j_max,
                dwell,
                blend,
            });
        }

        for (index, segment) in segments.iter().enumerate() {
            if !segment.blend {
                continue;
            }
            let field = if overrides_per_segment[index].blend.is_some() {
                format!("segments[{index}].blend")
            } else {
                "blend".to_string()
            };
            if planner == Planner::Seed {
                return Err(reader.conflict(
                    &field,
                    "planner = \"seed\" stops at every via point, as the seed's trajectory_gen \
                     does; blends need planner = \"trapezoid\" or \"scurve\"",
                ));
            }
            if segment.dwell > 0.0 {
                return Err(reader.conflict(
                    &field,
                    &format!(
                        "segment {} both dwells ({} s) and blends into the next; a blend does \
                         not stop at the via point",
                        index + 1,
                        segment.dwell
                    ),
                ));
            }
            let next = &segments[index + 1];
            if next.mode != segment.mode {
                return Err(reader.conflict(
                    &field,
                    &format!(
                        "segment {} is a {} move and segment {} a {} move; a blend superposes \
                         two moves in one space, so both must have the same mode",
                        index + 1,
                        segment.mode.name(),
                        index + 2,
                        next.mode.name()
                    ),
                ));
            }
        }

        let joint_v_max = match table.get("joint_v_max") {
            None => None,
            Some(value) => Some(reader.limits(value, "joint_v_max", "mm/s of carriage travel")?),
        };
        let joint_a_max = match table.get("joint_a_max") {
            None => None,
            Some(value) => Some(reader.limits(value, "joint_a_max", "mm/s² of carriage travel")?),
        };

        let payload_kg = match table.get("payload_kg") {
            None => None,
            Some(value) => {
                let payload = reader.raw_number(value, "payload_kg")?;
                if !payload_in_range(payload) {
                    return Err(reader.out_of_range("payload_kg", payload, &payload_range()));
                }
                Some(payload)
            }
        };

        let control = reader.sub_table(&table, "control")?;

        Ok(Waypoints {
            control,
            origin: origin.to_string(),
            name,
            planner,
            offset,
            points,
            segments,
            joint_v_max,
            joint_a_max,
            payload_kg,
        })
    }
}

/// The per-segment keys as found in one table (top level or one [[segments]] entry).
#[derive(Debug, Clone, Default)]
struct SegmentFields {
    pub mode: Option<Mode>,
    pub v_max: Option<[f64; 3]>,
    pub a_max: Option<[f64; 3]>,
    pub j_max: Option<[f64; 3]>,
    pub dwell: Option<f64>,
    pub blend: Option<bool>,
}

fn segment_fields(
    reader: &Reader,
    table: &toml::Table,
    prefix: &str,
) -> Result<SegmentFields, TrajectoryError> {
    let field = |key: &str| format!("{prefix}{key}");
    let mut fields = SegmentFields::default();
    if let Some(value) = table.get("mode") {
        let name = reader.string(value, &field("mode"))?;
        fields.mode =
            Some(Mode::parse(name).ok_or_else(|| reader.choice(&field("mode"), name, MODES))?);
    }
    if let Some(value) = table.get("v_max") {
        fields.v_max = Some(reader.limits(value, &field("v_max"), "mm/s")?);
    }
    if let Some(value) = table.get("a_max") {
        fields.a_max = Some(reader.limits(value, &field("a_max"), "mm/s²")?);
    }
    if let Some(value) = table.get("j_max") {
        fields.j_max = Some(reader.limits(value, &field("j_max"), "mm/s³")?);
    }
    if let Some(value) = table.get("dwell") {
        fields.dwell = Some(reader.number_in(
            value,
            &field("dwell"),
            (0.0, MAX_NUMBER),
            &format!("a time in [0, {MAX_NUMBER:e}] s"),
        )?);
    }
    if let Some(value) = table.get("blend") {
        fields.blend = Some(
            value
                .as_bool()
                .ok_or_else(|| reader.wrong_type(&field("blend"), "true or false", value))?,
        );
    }
    Ok(fields)
}

/// A payload a user may give: finite, in [0, [`deltaspace_model::MAX_MASS_KG`]] kg.
pub fn payload_in_range(value: f64) -> bool {
    value.is_finite() && (0.0..=deltaspace_model::MAX_MASS_KG).contains(&value)
}

/// The accepted payloads, for messages.
pub fn payload_range() -> String {
    format!(
        "a finite mass in [0, {:e}] kg",
        deltaspace_model::MAX_MASS_KG
    )
}
