//! Klipper's `printer.cfg`: `[printer] kinematics: delta`, as klippy/kinematics/delta.py
//! reads it. `delta_radius` and `minimum_z_position` (default 0) and `print_radius` (default
//! delta_radius) in `[printer]`; in `[stepper_a|b|c]` `arm_length` and `position_endstop`
//! (B and C default to A's) and `angle` (defaults 210°, 330°, 90°). A tower's top endstop is
//! at `position_endstop + √(arm_length² − delta_radius²)`. The syntax is configparser's:
//! `key: value` or `key = value`, `#` and `;` comments, indented continuation lines (joined
//! to the value they continue, as Klipper joins them), later
//! values over earlier ones; the SAVE_CONFIG block (`#*#` lines) counts, as Klipper reads it.
//! `[include …]` files are not followed. A rotary delta (`kinematics: rotary_delta`) is
//! read by `klipper_rotary`.

use std::collections::BTreeMap;

use super::klipper_rotary;
use super::printer::{centred_rise, differing, missing_keys, number, Firmware, PrinterDelta};
use super::printers::Printer;
use super::written::{DeltaKeys, Written};
use crate::Error;

const TOWERS: [&str; 3] = ["stepper_a", "stepper_b", "stepper_c"];
const DEFAULT_ANGLES_DEG: [f64; 3] = [210.0, 330.0, 90.0];

/// Section name → key → value, both lower case.
type Sections = BTreeMap<String, BTreeMap<String, String>>;

fn sections(text: &str) -> (Sections, bool) {
    let mut sections = Sections::new();
    let mut current = String::new();
    let mut includes = false;
    // The key the last `key: value` line set, which an indented line continues.
    let mut last: Option<(String, String)> = None;
    for raw in text.lines() {
        // The SAVE_CONFIG block is configuration written behind `#*# `.
        let line = raw
            .strip_prefix("#*# ")
            .or_else(|| raw.strip_prefix("#*#"))
            .unwrap_or(raw);
        let indented = line.starts_with([' ', '\t']);
        let line = match line.find(['#', ';']) {
            Some(at) => &line[..at],
            None => line,
        }
        .trim();
        if line.is_empty() {
            continue;
        }
        if indented {
            // A continuation of the last value, joined as Klipper joins it (so that a number
            // continued on the next line is refused as the number it no longer is).
            if let Some((section, key)) = &last {
                if let Some(value) = sections.get_mut(section).and_then(|keys| keys.get_mut(key)) {
                    value.push(' ');
                    value.push_str(line);
                }
            }
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            last = None;
            current = name.trim().to_lowercase();
            includes |= current.starts_with("include ");
            sections.entry(current.clone()).or_default();
            continue;
        }
        let Some(at) = line.find([':', '=']) else {
            continue;
        };
        let (key, value) = (line[..at].trim().to_lowercase(), line[at + 1..].trim());
        last = Some((current.clone(), key.clone()));
        sections
            .entry(current.clone())
            .or_default()
            .insert(key, value.to_string());
    }
    (sections, includes)
}

pub(super) fn parse(text: &str, origin: &str) -> Result<Printer, Error> {
    let (sections, includes) = sections(text);
    let get = |section: &str, key: &str| sections.get(section).and_then(|keys| keys.get(key));
    let value = |section: &str, key: &str| -> Result<Option<f64>, Error> {
        match get(section, key) {
            None => Ok(None),
            Some(text) => number(text).map(Some).ok_or_else(|| {
                Error::input(
                    origin,
                    format!("[{section}] {key} = '{text}': accepted a number"),
                )
            }),
        }
    };
    // A key as the file writes it, or its default.
    let written = |section: &str, key: &str| {
        get(section, key).map(|text| {
            Written::given(
                format!("[{section}] {key}"),
                format!("[{section}] {key} = {text}"),
            )
        })
    };
    let or_default = |section: &str, key: &str, default: f64| {
        written(section, key)
            .unwrap_or_else(|| Written::default(format!("[{section}] {key}"), default))
    };
    match get("printer", "kinematics").map(String::as_str) {
        Some("delta") => {}
        Some("rotary_delta") => {
            return klipper_rotary::parse(&value, &or_default, includes, origin)
                .map(Printer::Rotary)
        }
        Some(other) => {
            return Err(Error::input(
                origin,
                format!(
                    "[printer] kinematics: {other}: accepted delta or rotary_delta (a linear or \
                     a rotary delta printer)"
                ),
            ))
        }
        None => {}
    }
    let radius = value("printer", "delta_radius")?;
    // Klipper before 2018 took one arm length in [printer] (config/example-delta.cfg then).
    let legacy_arm = value("printer", "delta_arm_length")?;
    let arm_a = value(TOWERS[0], "arm_length")?.or(legacy_arm);
    let endstop_a = value(TOWERS[0], "position_endstop")?;
    let mut missing = Vec::new();
    if get("printer", "kinematics").is_none() {
        missing.push("[printer] kinematics: delta");
    }
    if radius.is_none() {
        missing.push("[printer] delta_radius");
    }
    if arm_a.is_none() {
        missing.push("[stepper_a] arm_length");
    }
    if endstop_a.is_none() {
        missing.push("[stepper_a] position_endstop");
    }
    let (Some(radius), Some(arm_a), Some(endstop_a), true) =
        (radius, arm_a, endstop_a, missing.is_empty())
    else {
        let hint = if includes {
            " ([include] files are not followed: pass the file that holds these)"
        } else {
            ""
        };
        return Err(missing_keys(Firmware::Klipper, origin, &missing, hint));
    };
    let rod_written = written(TOWERS[0], "arm_length")
        .or_else(|| written("printer", "delta_arm_length"))
        .unwrap_or_else(|| or_default(TOWERS[0], "arm_length", arm_a));
    let mut arms = [arm_a; 3];
    let mut endstops = [endstop_a; 3];
    let mut angles = DEFAULT_ANGLES_DEG;
    for (tower, section) in TOWERS.iter().enumerate() {
        if tower > 0 {
            arms[tower] = value(section, "arm_length")?.unwrap_or(arm_a);
            endstops[tower] = value(section, "position_endstop")?.unwrap_or(endstop_a);
        }
        angles[tower] = value(section, "angle")?.unwrap_or(DEFAULT_ANGLES_DEG[tower]);
    }
    // B's and C's position_endstop default to A's: A's is the one written.
    let endstop_written: [Written; 3] = std::array::from_fn(|tower| {
        written(TOWERS[tower], "position_endstop")
            .unwrap_or_else(|| or_default(TOWERS[0], "position_endstop", endstop_a))
    });
    let angles_written: [Written; 3] =
        std::array::from_fn(|tower| or_default(TOWERS[tower], "angle", DEFAULT_ANGLES_DEG[tower]));
    if arms.iter().any(|&arm| arm != arm_a) {
        return Err(differing(
            origin,
            "[stepper_a|b|c] arm_length",
            &arms,
            "deltaspace models one rod_length for all three towers",
        ));
    }
    let rise = centred_rise(arm_a, radius);
    let mut notes = vec![format!(
        "Klipper: delta_radius = {radius}, arm_length = {arm_a}, position_endstop = {endstops:?} (top = position_endstop + √(arm_length² − delta_radius²) = + {rise}), angle = {angles:?}."
    )];
    if includes {
        notes.push("[include] files were not followed.".into());
    }
    let top_why = format!(
        "the carriage top is position_endstop + √(arm_length² − delta_radius²) = \
         position_endstop + {rise} mm"
    );
    let written = DeltaKeys {
        rod: rod_written,
        radius: or_default("printer", "delta_radius", radius),
        effector: None,
        angles: angles_written,
        height: None,
        tops: endstop_written.map(|endstop| endstop.plus(rise, top_why.clone())),
        z_min: or_default("printer", "minimum_z_position", 0.0),
        print_radius: Some(or_default("printer", "print_radius", radius)),
    };
    Ok(Printer::Linear(PrinterDelta {
        firmware: Firmware::Klipper,
        origin: origin.to_string(),
        rod_length: arm_a,
        delta_radius: radius,
        effector_radius: None,
        tower_angles_deg: angles,
        carriage_top_mm: endstops.map(|endstop| endstop + rise),
        z_min_mm: value("printer", "minimum_z_position")?.unwrap_or(0.0),
        print_radius_mm: Some(value("printer", "print_radius")?.unwrap_or(radius)),
        notes,
        written: Box::new(written),
    }))
}
