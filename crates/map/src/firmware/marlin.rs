//! Marlin's `Configuration.h`, as Marlin/src/module/delta.cpp uses it: `DELTA_DIAGONAL_ROD`,
//! `DELTA_RADIUS` (or the older `DELTA_SMOOTH_ROD_OFFSET − DELTA_EFFECTOR_OFFSET −
//! DELTA_CARRIAGE_OFFSET`), `DELTA_HEIGHT` (the nozzle's height at home; the older
//! `MANUAL_Z_HOME_POS`), `DELTA_PRINTABLE_RADIUS`, `DELTA_TOWER_ANGLE_TRIM` (towers at 210°,
//! 330°, 90° plus the trim), `DELTA_ENDSTOP_ADJ` and `Z_MIN_POS`.
//!
//! Homing ends with every carriage at the height that puts the nozzle at (0, 0,
//! DELTA_HEIGHT): DELTA_HEIGHT + √(L² − R²), the same for the three towers. DELTA_ENDSTOP_ADJ
//! moves a carriage down from its switch before that position is set, so it says where the
//! switches are, not where the kinematics put the carriages; it does not move the base plane.
//!
//! Only active `#define NAME value` lines count: `//` and `/* */` comments are removed
//! first, so `//#define` is no define. `#if` blocks are not evaluated: a name defined twice
//! with different values is refused.

use std::collections::BTreeMap;

use super::printer::{centred_rise, missing_keys, number, rotary_refused, Firmware, PrinterDelta};
use crate::Error;

/// Name → (value text, line number).
type Defines = BTreeMap<String, (String, usize)>;

fn defines(text: &str, origin: &str) -> Result<Defines, Error> {
    let mut defines = Defines::new();
    let mut in_block = false;
    for (index, raw) in text.lines().enumerate() {
        let mut line = String::new();
        let mut rest = raw;
        loop {
            if in_block {
                match rest.find("*/") {
                    Some(at) => {
                        rest = &rest[at + 2..];
                        in_block = false;
                    }
                    None => break,
                }
            } else {
                let block = rest.find("/*");
                let comment = rest.find("//");
                match (block, comment) {
                    (Some(b), c) if c.is_none_or(|c| b < c) => {
                        line.push_str(&rest[..b]);
                        rest = &rest[b + 2..];
                        in_block = true;
                    }
                    (_, Some(c)) => {
                        line.push_str(&rest[..c]);
                        break;
                    }
                    _ => {
                        line.push_str(rest);
                        break;
                    }
                }
            }
        }
        let Some(body) = line.trim().strip_prefix('#') else {
            continue;
        };
        let Some(body) = body.trim_start().strip_prefix("define") else {
            continue;
        };
        if !body.starts_with([' ', '\t']) {
            continue;
        }
        let body = body.trim();
        let (name, value) = body
            .split_once(char::is_whitespace)
            .map_or((body, ""), |(name, value)| (name, value.trim()));
        let line_number = index + 1;
        if let Some((previous, at)) = defines.get(name) {
            if !same_value(previous, value) {
                return Err(Error::input(
                    origin,
                    format!(
                        "{name} is defined twice with different values ('{previous}' on line \
                         {at}, '{value}' on line {line_number}), probably under #if branches, \
                         which this reader does not evaluate: keep the one your printer uses"
                    ),
                ));
            }
        }
        defines.insert(name.to_string(), (value.to_string(), line_number));
    }
    Ok(defines)
}

/// Whether two define values are the same: the same text, or the same numbers however
/// written (`250` and `250.0`, `{ 0, 0, 0 }` and `{0.0,0,0}`).
fn same_value(a: &str, b: &str) -> bool {
    let numbers = |text: &str| -> Option<Vec<f64>> {
        let inner = text.trim();
        let inner = inner
            .strip_prefix('{')
            .and_then(|rest| rest.strip_suffix('}'))
            .unwrap_or(inner);
        inner
            .split(',')
            .map(|part| part.trim().parse::<f64>().ok())
            .collect()
    };
    a == b || numbers(a).is_some_and(|x| numbers(b).is_some_and(|y| x == y))
}

/// A define's number, following a define that names another (`Z_MAX_POS MANUAL_Z_HOME_POS`).
fn resolve(defines: &Defines, name: &str, origin: &str) -> Result<Option<f64>, Error> {
    let mut current = name;
    for _ in 0..8 {
        let Some((value, line)) = defines.get(current) else {
            return Ok(None);
        };
        if let Some(value) = number(value) {
            return Ok(Some(value));
        }
        let inner = value
            .trim()
            .trim_start_matches('(')
            .trim_end_matches(')')
            .trim();
        if defines.contains_key(inner) {
            current = inner;
            continue;
        }
        return Err(Error::input(
            origin,
            format!("{name} = '{value}' (line {line}): accepted a number"),
        ));
    }
    Ok(None)
}

/// A `{ a, b, c }` define; `None` when absent.
fn triple(defines: &Defines, name: &str, origin: &str) -> Result<Option<[f64; 3]>, Error> {
    let Some((value, line)) = defines.get(name) else {
        return Ok(None);
    };
    let inner = value
        .trim()
        .strip_prefix('{')
        .and_then(|v| v.strip_suffix('}'));
    let numbers: Option<Vec<f64>> = inner.and_then(|inner| inner.split(',').map(number).collect());
    match numbers.as_deref() {
        Some(&[a, b, c]) => Ok(Some([a, b, c])),
        _ => Err(Error::input(
            origin,
            format!("{name} = '{value}' (line {line}): accepted three numbers {{ a, b, c }}"),
        )),
    }
}

pub(super) fn parse(text: &str, origin: &str) -> Result<PrinterDelta, Error> {
    let defines = defines(text, origin)?;
    if defines.contains_key("ROTARY_DELTA") {
        return Err(rotary_refused(
            Firmware::Marlin,
            origin,
            "#define ROTARY_DELTA",
        ));
    }
    let get = |name| resolve(&defines, name, origin);
    let rod = get("DELTA_DIAGONAL_ROD")?;
    let effector_offset = get("DELTA_EFFECTOR_OFFSET")?;
    let radius = match defines.get("DELTA_RADIUS").map(|(value, _)| number(value)) {
        Some(Some(radius)) => Some(radius),
        // The older form: DELTA_RADIUS = (SMOOTH_ROD_OFFSET − EFFECTOR_OFFSET − CARRIAGE_OFFSET).
        _ => match (
            get("DELTA_SMOOTH_ROD_OFFSET")?,
            effector_offset,
            get("DELTA_CARRIAGE_OFFSET")?,
        ) {
            (Some(smooth), Some(effector), Some(carriage)) => Some(smooth - effector - carriage),
            _ => get("DELTA_RADIUS")?,
        },
    };
    let (height, height_name) = match get("DELTA_HEIGHT")? {
        Some(height) => (Some(height), "DELTA_HEIGHT"),
        None => (get("MANUAL_Z_HOME_POS")?, "MANUAL_Z_HOME_POS"),
    };
    let mut missing = Vec::new();
    if rod.is_none() {
        missing.push("#define DELTA_DIAGONAL_ROD");
    }
    if radius.is_none() {
        missing.push("#define DELTA_RADIUS (or DELTA_SMOOTH_ROD_OFFSET, DELTA_EFFECTOR_OFFSET and DELTA_CARRIAGE_OFFSET)");
    }
    if height.is_none() {
        missing.push("#define DELTA_HEIGHT");
    }
    let (Some(rod), Some(radius), Some(height)) = (rod, radius, height) else {
        let hint = if defines.contains_key("DELTA") {
            ""
        } else {
            " (and no active #define DELTA: is this a delta's Configuration.h?)"
        };
        return Err(missing_keys(Firmware::Marlin, origin, &missing, hint));
    };
    for name in ["DELTA_RADIUS_TRIM_TOWER", "DELTA_DIAGONAL_ROD_TRIM_TOWER"] {
        if let Some(trim) = triple(&defines, name, origin)? {
            if trim != [trim[0]; 3] {
                return Err(super::printer::differing(
                    origin,
                    name,
                    &trim,
                    "deltaspace models one delta radius and one rod length for all three towers",
                ));
            }
        }
    }
    let radius =
        radius + triple(&defines, "DELTA_RADIUS_TRIM_TOWER", origin)?.map_or(0.0, |trim| trim[0]);
    let rod = rod
        + triple(&defines, "DELTA_DIAGONAL_ROD_TRIM_TOWER", origin)?.map_or(0.0, |trim| trim[0]);
    let trim = triple(&defines, "DELTA_TOWER_ANGLE_TRIM", origin)?.unwrap_or([0.0; 3]);
    let endstop_adj = triple(&defines, "DELTA_ENDSTOP_ADJ", origin)?.unwrap_or([0.0; 3]);
    let top = height + centred_rise(rod, radius);
    let notes = vec![
        format!(
            "Marlin: DELTA_DIAGONAL_ROD = {rod}, DELTA_RADIUS = {radius}, {height_name} = {height} (every carriage's top = {height_name} + √(L² − R²)), DELTA_TOWER_ANGLE_TRIM = {trim:?} (towers at 210°, 330°, 90° + trim)."
        ),
        format!(
            "DELTA_ENDSTOP_ADJ = {endstop_adj:?}: where the switches sit above the homed carriages; it does not move the base plane."
        ),
    ];
    Ok(PrinterDelta {
        firmware: Firmware::Marlin,
        origin: origin.to_string(),
        rod_length: rod,
        delta_radius: radius,
        effector_radius: effector_offset,
        tower_angles_deg: [210.0 + trim[0], 330.0 + trim[1], 90.0 + trim[2]],
        carriage_top_mm: [top; 3],
        z_min_mm: get("Z_MIN_POS")?.unwrap_or(0.0),
        print_radius_mm: get("DELTA_PRINTABLE_RADIUS")?,
        notes,
    })
}
