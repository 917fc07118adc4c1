//! The few numbers of a map's summary the figures print and draw: taken from a fresh
//! [`Summary`] by `map`, or read back from a saved summary.json by `render`.

use serde_json::Value;

use crate::errors::CommandError;
use crate::workspace::{Summary, Thresholds};

/// A centred vertical cylinder to outline, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderOutline {
    pub diameter_mm: f64,
    pub height_mm: f64,
    pub z_top_mm: f64,
    pub z_bottom_mm: f64,
}

/// What the figures need from a summary.
#[derive(Debug, Clone, PartialEq)]
pub struct MapFacts {
    pub robot: String,
    pub step_mm: f64,
    pub max_disc_diameter_mm: f64,
    pub max_disc_z_mm: Option<f64>,
    /// The largest-volume centred cylinder.
    pub cylinder: Option<CylinderOutline>,
    /// The requested diameter (`--cylinder-diameter`) and how tall it is usable.
    pub requested: Option<(f64, f64)>,
    /// The tallest centred cylinder of the requested diameter, when one exists.
    pub cylinder_at_diameter: Option<CylinderOutline>,
    pub thresholds: Thresholds,
}

impl From<&Summary> for MapFacts {
    fn from(summary: &Summary) -> Self {
        let cylinder = summary.cylinder.map(|c| CylinderOutline {
            diameter_mm: c.diameter_mm,
            height_mm: c.height_mm,
            z_top_mm: c.z_top_mm,
            z_bottom_mm: c.z_bottom_mm,
        });
        let at = summary.cylinder_at_diameter;
        MapFacts {
            robot: summary.robot.clone(),
            step_mm: summary.step_mm,
            max_disc_diameter_mm: summary.max_disc_diameter_mm,
            max_disc_z_mm: summary.max_disc_z_mm,
            cylinder,
            requested: at.map(|c| (c.diameter_mm, c.height_mm)),
            cylinder_at_diameter: at.and_then(|c| {
                Some(CylinderOutline {
                    diameter_mm: c.diameter_mm,
                    height_mm: c.height_mm,
                    z_top_mm: c.z_top_mm?,
                    z_bottom_mm: c.z_bottom_mm?,
                })
            }),
            thresholds: summary.thresholds,
        }
    }
}

impl MapFacts {
    /// Reads the facts back from the JSON of a summary.json written by `map`.
    pub fn from_json(value: &Value, origin: &str) -> Result<Self, CommandError> {
        let missing =
            |key: &str| CommandError::input(origin, format!("summary has no valid '{key}'"));
        let number = |v: &Value, key: &str| {
            v.get(key)
                .and_then(Value::as_f64)
                .ok_or_else(|| missing(key))
        };
        let optional = |v: &Value, key: &str| v.get(key).and_then(Value::as_f64);
        let outline = |v: &Value| -> Option<CylinderOutline> {
            Some(CylinderOutline {
                diameter_mm: optional(v, "diameter_mm")?,
                height_mm: optional(v, "height_mm")?,
                z_top_mm: optional(v, "z_top_mm")?,
                z_bottom_mm: optional(v, "z_bottom_mm")?,
            })
        };
        let thresholds = value
            .get("thresholds")
            .ok_or_else(|| missing("thresholds"))?;
        let at = value.get("cylinder_at_diameter").filter(|v| !v.is_null());
        Ok(MapFacts {
            robot: value
                .get("robot")
                .and_then(Value::as_str)
                .ok_or_else(|| missing("robot"))?
                .to_string(),
            step_mm: number(value, "step_mm")?,
            max_disc_diameter_mm: number(value, "max_disc_diameter_mm")?,
            max_disc_z_mm: optional(value, "max_disc_z_mm"),
            cylinder: value.get("cylinder").and_then(outline),
            requested: at
                .and_then(|v| Some((optional(v, "diameter_mm")?, optional(v, "height_mm")?))),
            cylinder_at_diameter: at.and_then(outline),
            thresholds: Thresholds {
                near_type1: number(thresholds, "near_type1")?,
                near_type2: number(thresholds, "near_type2")?,
            },
        })
    }

    /// The facts line under a title.
    pub fn describe(&self) -> String {
        let mut parts = vec![format!("grid step {} mm", self.step_mm)];
        if let Some(z) = self.max_disc_z_mm {
            parts.push(format!(
                "widest centred disc Ø{:.0} mm at z = {z} mm",
                self.max_disc_diameter_mm
            ));
        }
        if let Some(c) = self.cylinder {
            parts.push(format!(
                "usable cylinder Ø{:.0} × {:.0} mm (z {} … {} mm)",
                c.diameter_mm, c.height_mm, c.z_top_mm, c.z_bottom_mm
            ));
        }
        if let Some((diameter, height)) = self.requested {
            parts.push(format!("Ø{diameter:.0} mm usable over {height:.0} mm"));
        }
        parts.join(super::figure::FACT_SEPARATOR)
    }
}
