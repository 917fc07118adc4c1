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
    /// Free-form name; a preset's name, or the file stem of a robot file.
    #[serde(default)]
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
    /// θ₁, θ₂, θ₃: leg azimuths about +z, degrees (0° = +x).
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

/// The names `--robot` accepts besides a file path.
pub const PRESET_NAMES: [&str; 2] = ["igus-delta-360", "kossel-mini"];

impl Geometry {
    /// The igus Delta 360 (DLE-DR-0001) exactly as DESIGN §2 gives it.
    pub fn igus_delta_360() -> Self {
        Geometry {
            name: "igus-delta-360".into(),
            architecture: Architecture::LinearDelta,
            // The seed author's constants.m (liamjosephnolan/Delta-Manipulator).
            base_radius: 222.247,
            effector_radius: 42.0,
            rod_length: 400.0,
            // The seed's kinematics code: 45° rails, legs at 90°, 330°, 210°.
            rail_angle_deg: 45.0,
            azimuths_deg: [90.0, 330.0, 210.0],
            // glowbuzzer's CAD-derived DLE_DR_0001 parameters: pivot radius 221.3 → 117.5 mm.
            stroke_min: 0.0,
            stroke_max: 146.8,
            ball_joint_cone_deg: None,
            rod_pair_spacing: Some(79.0),
            // The seed's Simscape model data.
            masses: Some(Masses {
                slider_kg: 0.169,
                rod_kg: 0.022,
                platform_kg: 0.077,
            }),
        }
    }

    /// A vertical-rail printer delta. Numbers from Marlin's example configuration
    /// `Marlin/example_configurations/delta/kossel_mini/Configuration.h` (MarlinFirmware/Marlin):
    /// DELTA_DIAGONAL_ROD 215.0, DELTA_SMOOTH_ROD_OFFSET 145.0, DELTA_EFFECTOR_OFFSET 19.9,
    /// DELTA_CARRIAGE_OFFSET 19.5, DELTA_PRINTABLE_RADIUS 90.0, MANUAL_Z_HOME_POS 250; towers
    /// A, B, C at 210°, 330°, 90°. base_radius = SMOOTH_ROD_OFFSET − CARRIAGE_OFFSET, so that
    /// base_radius − effector_radius is Marlin's DELTA_RADIUS (105.6). s = 0 is the top endstop.
    /// The stroke is our derivation: with the bed 250 mm below the homed nozzle, the carriage
    /// farthest from a nozzle at the printable radius sits 348 mm down the tower; 350 covers it.
    pub fn kossel_mini() -> Self {
        Geometry {
            name: "kossel-mini".into(),
            architecture: Architecture::LinearDelta,
            base_radius: 125.5,
            effector_radius: 19.9,
            rod_length: 215.0,
            rail_angle_deg: 90.0,
            azimuths_deg: [210.0, 330.0, 90.0],
            stroke_min: 0.0,
            stroke_max: 350.0,
            ball_joint_cone_deg: None,
            rod_pair_spacing: None,
            masses: None,
        }
    }

    /// A preset by name, or `None`.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "igus-delta-360" => Some(Self::igus_delta_360()),
            "kossel-mini" => Some(Self::kossel_mini()),
            _ => None,
        }
    }

    /// Parses a robot TOML text and validates it. Unknown keys and missing fields are errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, GeometryError> {
        let geometry: Geometry = toml::from_str(text).map_err(|err| GeometryError::Parse {
            origin: origin.to_string(),
            message: parse_message(text, &err),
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
        let positive = [
            ("base_radius", self.base_radius),
            ("effector_radius", self.effector_radius),
            ("rod_length", self.rod_length),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(out_of_range(field, value, "a finite length > 0 mm"));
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
            if !azimuth.is_finite() {
                return Err(out_of_range(
                    &format!("azimuths_deg[{index}]"),
                    *azimuth,
                    "a finite angle in degrees",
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
            if !value.is_finite() {
                return Err(out_of_range(field, value, "a finite travel in mm"));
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
            if !(spacing.is_finite() && spacing >= 0.0) {
                return Err(out_of_range(
                    "rod_pair_spacing",
                    spacing,
                    "a finite length >= 0 mm",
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

fn out_of_range(field: &str, value: f64, accepted: &str) -> GeometryError {
    GeometryError::OutOfRange {
        field: field.to_string(),
        value,
        accepted: accepted.to_string(),
    }
}

/// toml's message alone does not name the key of a badly typed value ("invalid type: string
/// \"wide\", expected f64"); the line it points at does, so it is appended. A span over a whole
/// table (a missing field) is located only by its `[table]` header line.
fn parse_message(text: &str, err: &toml::de::Error) -> String {
    let message = err.message().to_string();
    let Some(span) = err.span() else {
        return message;
    };
    let start = span.start.min(text.len());
    let end = span.end.clamp(start, text.len());
    if !(text.is_char_boundary(start) && text.is_char_boundary(end)) {
        return message;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |at| at + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |at| start + at);
    let line = text[line_start..line_end].trim();
    let whole_table = text[start..end].trim_end().contains('\n');
    if line.is_empty() || (whole_table && !line.starts_with('[')) {
        return message;
    }
    let number = text[..line_start].matches('\n').count() + 1;
    format!("{message} (line {number}: {line})")
}

/// The smallest angle between two azimuths, degrees in [0, 180].
fn angle_gap_deg(a: f64, b: f64) -> f64 {
    let gap = (a - b).rem_euclid(360.0);
    gap.min(360.0 - gap)
}
