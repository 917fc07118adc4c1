//! Robot geometry: the user-facing description of a delta robot, its presets, its TOML form
//! and its validation. Frame and symbols are those of DESIGN §1: origin at the centre of the
//! base plane, z pointing down toward the workspace, lengths in mm, angles in degrees.

use serde::{Deserialize, Serialize};

use crate::errors::GeometryError;

/// Which kinematic family the robot belongs to: each has one f64 module here and one WGSL
/// part, and every place that depends on it matches this enum exhaustively (no
/// `non_exhaustive`), so that a new architecture is a compile error until each handles it.
/// Only the linear delta exists today; the rotary (Clavel) delta evaluates to the same
/// `Sample` contract.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Architecture {
    /// Three carriages on straight rails inclined at `rail_angle_deg` (igus 45°, printers 90°).
    #[default]
    LinearDelta,
}

impl Architecture {
    /// Every architecture, e.g. to build and validate each one's kernels.
    pub const ALL: [Architecture; 1] = [Architecture::LinearDelta];
}

/// Moving masses, kept with the preset for dynamics work; not used by the kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Masses {
    /// One carriage (slider), kg.
    pub slider_kg: f64,
    /// One rod of a parallelogram pair, kg (six rods in all).
    pub rod_kg: f64,
    /// The moving platform, kg.
    pub platform_kg: f64,
}

/// A delta robot as a user writes it in a robot TOML file. Field names are fixed by DESIGN §1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// A label: a preset's name, or the file stem of a robot file. Never a path: output
    /// folders are named after a sanitised copy. Not written when empty.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    #[serde(default)]
    pub architecture: Architecture,
    /// R_b: radius of the carriage pivot at s = 0, mm.
    pub base_radius: f64,
    /// r_e: radius of the platform pivots, mm.
    pub effector_radius: f64,
    /// L: rod length, ball centre to ball centre, mm.
    pub rod_length: f64,
    /// α: rail angle from horizontal, degrees in [0, 90].
    pub rail_angle_deg: f64,
    /// θ₁, θ₂, θ₃: leg azimuths about +z, degrees (0° = +x); exactly three.
    #[serde(deserialize_with = "three_azimuths")]
    pub azimuths_deg: [f64; 3],
    /// Lowest carriage travel along the rail, mm.
    pub stroke_min: f64,
    /// Highest carriage travel along the rail, mm.
    pub stroke_max: f64,
    /// Largest allowed ball-joint deflection from the home rod direction, degrees in (0, 180].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ball_joint_cone_deg: Option<f64>,
    /// Distance between the two rods of a parallelogram pair, mm (drawing only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rod_pair_spacing: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masses: Option<Masses>,
}

impl Geometry {
    /// Parses a robot TOML text and validates it. Unknown keys and missing fields are errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, GeometryError> {
        let geometry: Geometry = toml::from_str(text).map_err(|err| GeometryError::Parse {
            origin: origin.to_string(),
            message: crate::excerpt::toml_message(text, &err),
        })?;
        geometry.validate()?;
        Ok(geometry)
    }

    /// The robot as a TOML file that [`Geometry::resolve`] accepts.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a Geometry always serialises to TOML")
    }

    /// Checks every field against its accepted range (see [`GeometryError::OutOfRange`]).
    pub fn validate(&self) -> Result<(), GeometryError> {
        if self.name.chars().count() > MAX_NAME_CHARS || self.name.chars().any(char::is_control) {
            return Err(GeometryError::BadName {
                name: crate::excerpt(&self.name, 40),
                max_chars: MAX_NAME_CHARS,
            });
        }
        let positive = [
            ("base_radius", self.base_radius),
            ("effector_radius", self.effector_radius),
            ("rod_length", self.rod_length),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0 && value <= MAX_LENGTH_MM) {
                return Err(out_of_range(
                    field,
                    value,
                    &format!("a length in (0, {MAX_LENGTH_MM:e}] mm"),
                ));
            }
        }
        if !(self.rail_angle_deg.is_finite() && (0.0..=90.0).contains(&self.rail_angle_deg)) {
            return Err(out_of_range(
                "rail_angle_deg",
                self.rail_angle_deg,
                "[0, 90] degrees",
            ));
        }
        for (index, azimuth) in self.azimuths_deg.iter().enumerate() {
            // Beyond two turns an f64 angle loses the precision that sets the leg's place.
            if !(azimuth.is_finite() && azimuth.abs() <= 720.0) {
                return Err(out_of_range(
                    &format!("azimuths_deg[{index}]"),
                    *azimuth,
                    "an angle in [−720, 720] degrees",
                ));
            }
        }
        for a in 0..3 {
            for b in a + 1..3 {
                let gap = angle_gap_deg(self.azimuths_deg[a], self.azimuths_deg[b]);
                if gap < MIN_AZIMUTH_GAP_DEG {
                    return Err(GeometryError::RepeatedAzimuth {
                        first: a + 1,
                        second: b + 1,
                        first_deg: self.azimuths_deg[a],
                        second_deg: self.azimuths_deg[b],
                    });
                }
            }
        }
        for (field, value) in [
            ("stroke_min", self.stroke_min),
            ("stroke_max", self.stroke_max),
        ] {
            if !(value.is_finite() && value.abs() <= MAX_LENGTH_MM) {
                return Err(out_of_range(
                    field,
                    value,
                    &format!("a travel in [−{MAX_LENGTH_MM:e}, {MAX_LENGTH_MM:e}] mm"),
                ));
            }
        }
        if self.stroke_min >= self.stroke_max {
            return Err(GeometryError::EmptyStroke {
                stroke_min: self.stroke_min,
                stroke_max: self.stroke_max,
            });
        }
        if let Some(cone) = self.ball_joint_cone_deg {
            if !(cone.is_finite() && cone > 0.0 && cone <= 180.0) {
                return Err(out_of_range(
                    "ball_joint_cone_deg",
                    cone,
                    "(0, 180] degrees",
                ));
            }
        }
        if let Some(spacing) = self.rod_pair_spacing {
            if !(spacing.is_finite() && (0.0..=MAX_LENGTH_MM).contains(&spacing)) {
                return Err(out_of_range(
                    "rod_pair_spacing",
                    spacing,
                    &format!("a length in [0, {MAX_LENGTH_MM:e}] mm"),
                ));
            }
        }
        if let Some(masses) = self.masses {
            for (field, value) in [
                ("masses.slider_kg", masses.slider_kg),
                ("masses.rod_kg", masses.rod_kg),
                ("masses.platform_kg", masses.platform_kg),
            ] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(out_of_range(field, value, "a finite mass >= 0 kg"));
                }
            }
        }
        Ok(())
    }
}

/// Two legs closer than this in azimuth are the same leg twice, and FK is degenerate.
pub const MIN_AZIMUTH_GAP_DEG: f64 = 1e-6;

/// The longest robot name, characters (it is printed in every report and names folders).
pub const MAX_NAME_CHARS: usize = 100;

/// The largest length or travel a robot file may hold, mm (a kilometre): beyond it f64
/// squares of lengths lose the millimetre, and nothing built is that large.
pub const MAX_LENGTH_MM: f64 = 1e6;

/// `azimuths_deg` must hold exactly one azimuth per leg (a longer list is not cut short).
fn three_azimuths<'de, D: serde::Deserializer<'de>>(input: D) -> Result<[f64; 3], D::Error> {
    let values = Vec::<f64>::deserialize(input)?;
    let count = values.len();
    values.try_into().map_err(|_| {
        serde::de::Error::custom(format!(
            "azimuths_deg holds {count} value(s): accepted exactly 3, one per leg"
        ))
    })
}

fn out_of_range(field: &str, value: f64, accepted: &str) -> GeometryError {
    GeometryError::OutOfRange {
        field: field.to_string(),
        value,
        accepted: accepted.to_string(),
    }
}

/// The smallest angle between two azimuths, degrees in [0, 180].
fn angle_gap_deg(a: f64, b: f64) -> f64 {
    let gap = (a - b).rem_euclid(360.0);
    gap.min(360.0 - gap)
}
