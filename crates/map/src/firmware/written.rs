//! A number of a firmware file as its user wrote it (the key, its place, the text), and the
//! refusals that name it. A [`super::PrinterDelta`] holds quantities made of the file's
//! numbers (a carriage top is `position_endstop + √(arm_length² − delta_radius²)`, a tower's
//! angle `90° + DELTA_TOWER_ANGLE_TRIM[2]`); each keeps the [`Written`] number it is made of,
//! so that a refusal names the key and the value as the file gives them and states the range
//! that key accepts, never a robot file's field derived from them.

use deltaspace_model::MIN_AZIMUTH_GAP_DEG;

use crate::Error;

/// A number of the file as written, and what a quantity adds to it: quantity = number + offset.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Written {
    /// The key as the file spells it: `[stepper_c] position_endstop`, `DELTA_TOWER_ANGLE_TRIM[2]`,
    /// `M665 H`.
    pub key: String,
    /// The key with the value as the file writes it, and its line where the firmware's
    /// messages have one: `[stepper_c] position_endstop = 1e9`, `DELTA_HEIGHT = 1e9 (line 4)`,
    /// `line 2: M665 H1e9`. A default says that it is one.
    pub shown: String,
    /// Whether the file leaves the value out (the firmware's default stands).
    pub default: bool,
    /// What the quantity adds to the number (mm or degrees): 0 for the number itself.
    pub offset: f64,
    /// The quantity in words, where the offset is not 0: `the carriage top is
    /// position_endstop + √(arm_length² − delta_radius²) = position_endstop + 283.5 mm`.
    pub offset_why: String,
}

impl Written {
    /// A number the file gives, `shown` as the file writes it (see [`Written::shown`]).
    pub fn given(key: impl Into<String>, shown: impl Into<String>) -> Self {
        Written {
            key: key.into(),
            shown: shown.into(),
            default: false,
            offset: 0.0,
            offset_why: String::new(),
        }
    }

    /// A number the file leaves out: the firmware's default `value`.
    pub fn default(key: impl Into<String>, value: f64) -> Self {
        let key = key.into();
        Written {
            shown: format!("{key} = {value} (the default)"),
            default: true,
            ..Written::given(key, "")
        }
    }

    /// This number as a term of a quantity: quantity = number + `offset`, `why` in words.
    pub fn plus(mut self, offset: f64, why: String) -> Self {
        self.offset += offset;
        if self.offset_why.is_empty() {
            self.offset_why = why;
        } else if !why.is_empty() {
            self.offset_why = format!("{}; {why}", self.offset_why);
        }
        self
    }

    /// The refusal of `quantity` (made of this number) outside `accepted`, a range of the
    /// quantity: the key as written and the range of the number that the key accepts,
    /// `what` naming the number (`a height`), `why` the reason for a bound (or empty).
    pub fn check(
        &self,
        origin: &str,
        quantity: f64,
        accepted: Range,
        what: &str,
        why: &str,
    ) -> Result<(), Error> {
        if accepted.holds(quantity) {
            return Ok(());
        }
        Err(self.refused(origin, &accepted, what, why))
    }

    /// The error [`Written::check`] returns: `{shown}: accepted {what} in {range} ({why})`.
    pub fn refused(&self, origin: &str, accepted: &Range, what: &str, why: &str) -> Error {
        let reasons: Vec<&str> = [self.offset_why.as_str(), why]
            .into_iter()
            .filter(|reason| !reason.is_empty())
            .collect();
        let reasons = if reasons.is_empty() {
            String::new()
        } else {
            format!(" ({})", reasons.join("; "))
        };
        Error::input(
            origin,
            format!(
                "{}: accepted {what} in {}{reasons}",
                self.shown,
                accepted.shifted(self.offset)
            ),
        )
    }
}

/// A range of a quantity, its unit and which ends it holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Range {
    pub low: f64,
    pub high: f64,
    /// Whether `low` itself is outside (`(0, 1e6]`).
    pub low_open: bool,
    /// Whether `high` itself is outside (`[-1e6, 283.5)`).
    pub high_open: bool,
    pub unit: &'static str,
}

impl Range {
    /// `[low, high]`.
    pub fn closed(low: f64, high: f64, unit: &'static str) -> Self {
        Range {
            low,
            high,
            low_open: false,
            high_open: false,
            unit,
        }
    }

    /// `(low, high]`.
    pub fn above(low: f64, high: f64, unit: &'static str) -> Self {
        Range {
            low_open: true,
            ..Range::closed(low, high, unit)
        }
    }

    /// Whether `value` is finite and inside.
    pub fn holds(&self, value: f64) -> bool {
        let above = if self.low_open {
            value > self.low
        } else {
            value >= self.low
        };
        let below = if self.high_open {
            value < self.high
        } else {
            value <= self.high
        };
        value.is_finite() && above && below
    }

    /// The range less `offset` (the range of the number a quantity adds `offset` to), in words.
    pub fn shifted(&self, offset: f64) -> String {
        format!(
            "{}{}, {}{} {}",
            if self.low_open { '(' } else { '[' },
            short(self.low - offset),
            short(self.high - offset),
            if self.high_open { ')' } else { ']' },
            self.unit
        )
    }
}

/// `x` in the shorter of plain and exponent form: `1e6`, `-810`, `999716.5367087258`.
pub(crate) fn short(x: f64) -> String {
    let (plain, exponent) = (format!("{x}"), format!("{x:e}"));
    if exponent.len() < plain.len() {
        exponent
    } else {
        plain
    }
}

/// The smallest angle between two azimuths, degrees in [0, 180].
fn gap_deg(a: f64, b: f64) -> f64 {
    let gap = (a - b).rem_euclid(360.0);
    gap.min(360.0 - gap)
}

/// Refuses two towers at one azimuth (which no robot file holds: its FK is degenerate),
/// naming the angle the file writes (the later tower's, unless only the earlier one is
/// written) and the tower it meets. `angles_deg` are the towers' angles as the firmware has
/// them, `angles[i]` the number each is made of (angle = number + offset), `accepted` the
/// range of an angle.
pub(crate) fn distinct_towers(
    origin: &str,
    angles_deg: &[f64; 3],
    angles: &[Written; 3],
    accepted: Range,
) -> Result<(), Error> {
    for first in 0..3 {
        for second in first + 1..3 {
            if gap_deg(angles_deg[first], angles_deg[second]) >= MIN_AZIMUTH_GAP_DEG {
                continue;
            }
            let (blamed, other) = if angles[second].default && !angles[first].default {
                (first, second)
            } else {
                (second, first)
            };
            let (written, met) = (&angles[blamed], &angles[other]);
            return Err(Error::input(
                origin,
                format!(
                    "{}: puts its tower at {}°, the azimuth of the tower of {}: accepted a \
                     value in {} at least {MIN_AZIMUTH_GAP_DEG:e}° from {} (mod 360°){}; the \
                     three towers need distinct azimuths",
                    written.shown,
                    angles_deg[blamed],
                    met.shown,
                    accepted.shifted(written.offset),
                    short(angles_deg[other] - written.offset),
                    if written.offset_why.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", written.offset_why)
                    },
                ),
            ));
        }
    }
    Ok(())
}

/// The numbers a linear [`super::PrinterDelta`]'s quantities are made of, as its file writes
/// them (each reader fills it; `PrinterDelta::check` names them).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DeltaKeys {
    pub rod: Written,
    pub radius: Written,
    /// Where the file gives the effector radius (Marlin's DELTA_EFFECTOR_OFFSET).
    pub effector: Option<Written>,
    pub angles: [Written; 3],
    /// A height every tower's top is made of (DELTA_HEIGHT, M665 H), with that shared top
    /// (mm above the bed): checked before the towers', so that it, not a tower's own term,
    /// is named where it alone is out of range.
    pub height: Option<(Written, f64)>,
    pub tops: [Written; 3],
    pub z_min: Written,
    pub print_radius: Option<Written>,
}
