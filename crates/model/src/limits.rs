//! The limits and field checks both architectures' robot files share (DESIGN §1, §7): a
//! leaf of the model layer, imported by the geometry forms and the dynamics.

use serde::Deserialize;

use crate::errors::GeometryError;

/// A mass `field` may hold: finite, in [0, [`MAX_MASS_KG`]] kg.
pub fn check_mass(field: &str, value: f64) -> Result<(), GeometryError> {
    if value.is_finite() && (0.0..=MAX_MASS_KG).contains(&value) {
        Ok(())
    } else {
        Err(out_of_range(
            field,
            value,
            &format!("a finite mass in [0, {MAX_MASS_KG:e}] kg"),
        ))
    }
}

/// The heaviest mass a robot file may give one body, kg: beyond any robot, and it keeps
/// forces (mass × acceleration ≤ 1e9 mm/s²) finite in f32.
pub const MAX_MASS_KG: f64 = 1e4;

/// The largest force or friction coefficient a robot file may hold, N.
pub const MAX_FORCE_N: f64 = 1e9;

/// Two legs closer than this in azimuth are the same leg twice, and FK is degenerate.
pub const MIN_AZIMUTH_GAP_DEG: f64 = 1e-6;

/// The longest robot name, characters (it is printed in every report and names folders).
pub const MAX_NAME_CHARS: usize = 100;

/// The largest length or travel a robot file may hold, mm (a kilometre): beyond it f64
/// squares of lengths lose the millimetre, and nothing built is that large.
pub const MAX_LENGTH_MM: f64 = 1e6;

/// The round-off that single-point IK and FK forgive at a joint limit, relative to the rod
/// length: mm of carriage travel (or of arc at a rotary arm's elbow) per mm of rod, 0.4 nm on
/// igus-delta-360. FK of joint values at a limit, then IK of that point, gives the limit back
/// only to about 1e-13 mm there, and refusing it ("carriage travel -0.000000 mm is below
/// stroke_min = 0 mm") would make FK's own output unreachable. The joint value is returned as
/// computed, not clamped; maps keep the exact test (their grids do not land on a limit, and
/// the GPU must agree with them bit for bit).
pub const LIMIT_ROUNDOFF: f64 = 1e-12;

/// [`LIMIT_ROUNDOFF`] for a rod of `rod_length` mm, mm.
pub(crate) fn limit_roundoff_mm(rod_length: f64) -> f64 {
    LIMIT_ROUNDOFF * rod_length
}

/// Each azimuth finite and within two turns, and no two legs closer than
/// [`MIN_AZIMUTH_GAP_DEG`]: the check every architecture's robot file makes.
pub(crate) fn check_azimuths(azimuths_deg: &[f64; 3]) -> Result<(), GeometryError> {
    for (index, azimuth) in azimuths_deg.iter().enumerate() {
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
            let gap = angle_gap_deg(azimuths_deg[a], azimuths_deg[b]);
            if gap < MIN_AZIMUTH_GAP_DEG {
                return Err(GeometryError::RepeatedAzimuth {
                    first: a + 1,
                    second: b + 1,
                    first_deg: azimuths_deg[a],
                    second_deg: azimuths_deg[b],
                });
            }
        }
    }
    Ok(())
}

/// `azimuths_deg` must hold exactly one azimuth per leg (a longer list is not cut short).
pub(crate) fn three_azimuths<'de, D: serde::Deserializer<'de>>(
    input: D,
) -> Result<[f64; 3], D::Error> {
    let values = Vec::<f64>::deserialize(input)?;
    let count = values.len();
    values.try_into().map_err(|_| {
        serde::de::Error::custom(format!(
            "azimuths_deg holds {count} value(s): accepted exactly 3, one per leg"
        ))
    })
}

pub(crate) fn out_of_range(field: &str, value: f64, accepted: &str) -> GeometryError {
    GeometryError::OutOfRange {
        field: field.to_string(),
        value,
        accepted: accepted.to_string(),
    }
}

/// The smallest angle between two azimuths, degrees in [0, 180].
pub(crate) fn angle_gap_deg(a: f64, b: f64) -> f64 {
    let gap = (a - b).rem_euclid(360.0);
    gap.min(360.0 - gap)
}
