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

use deltaspace_model::MAX_LENGTH_MM;

use super::printer::{centred_rise, missing_keys, number, rotary_refused, Firmware, PrinterDelta};
use super::written::{DeltaKeys, Range, Written};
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

/// A define's number as the file writes it: `NAME = text (line N)`, through any define it
/// names (`DELTA_HEIGHT = MANUAL_Z_HOME_POS = 280.0 (line 9)`).
fn written(name: &str, chain: &[&str], value: &str, line: usize) -> Written {
    let via: String = chain.iter().map(|link| format!(" = {link}")).collect();
    Written::given(name, format!("{name}{via} = {value} (line {line})"))
}

/// A define's number, following a define that names another (`Z_MAX_POS MANUAL_Z_HOME_POS`).
fn resolve(defines: &Defines, name: &str, origin: &str) -> Result<Option<(f64, Written)>, Error> {
    let mut current = name;
    let mut chain = Vec::new();
    for _ in 0..8 {
        let Some((value, line)) = defines.get(current) else {
            return Ok(None);
        };
        if let Some(number) = number(value) {
            return Ok(Some((number, written(name, &chain, value, *line))));
        }
        let inner = value
            .trim()
            .trim_start_matches('(')
            .trim_end_matches(')')
            .trim();
        if let Some((link, _)) = defines.get_key_value(inner) {
            current = link;
            chain.push(link.as_str());
            continue;
        }
        return Err(Error::input(
            origin,
            format!("{name} = '{value}' (line {line}): accepted a number"),
        ));
    }
    Ok(None)
}

/// A `{ a, b, c }` define: each element's number and its text as written (`NAME[2] = 1e9
/// (line 7)`); `None` when absent.
fn triple(
    defines: &Defines,
    name: &str,
    origin: &str,
) -> Result<Option<[(f64, Written); 3]>, Error> {
    let Some((value, line)) = defines.get(name) else {
        return Ok(None);
    };
    let inner = value
        .trim()
        .strip_prefix('{')
        .and_then(|v| v.strip_suffix('}'));
    let parts: Vec<&str> = inner.map_or(Vec::new(), |inner| inner.split(',').collect());
    let numbers: Option<Vec<f64>> = parts.iter().map(|part| number(part)).collect();
    match (numbers.as_deref(), parts.as_slice()) {
        (Some(&[a, b, c]), texts) => {
            let element = |index: usize, number: f64| {
                let key = format!("{name}[{index}]");
                let shown = format!("{key} = {} (line {line})", texts[index].trim());
                (number, Written::given(key, shown))
            };
            Ok(Some([element(0, a), element(1, b), element(2, c)]))
        }
        _ => Err(Error::input(
            origin,
            format!("{name} = '{value}' (line {line}): accepted three numbers {{ a, b, c }}"),
        )),
    }
}

/// The numbers of a triple, or `[0; 3]` where absent.
fn numbers(triple: &Option<[(f64, Written); 3]>) -> [f64; 3] {
    triple
        .as_ref()
        .map_or([0.0; 3], |t| t.each_ref().map(|(n, _)| *n))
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
    let effector = get("DELTA_EFFECTOR_OFFSET")?;
    let radius = match defines.get("DELTA_RADIUS").map(|(value, _)| number(value)) {
        Some(Some(_)) => get("DELTA_RADIUS")?,
        // The older form: DELTA_RADIUS = (SMOOTH_ROD_OFFSET − EFFECTOR_OFFSET − CARRIAGE_OFFSET).
        _ => match (
            get("DELTA_SMOOTH_ROD_OFFSET")?,
            &effector,
            get("DELTA_CARRIAGE_OFFSET")?,
        ) {
            (Some((smooth, written)), Some((effector, _)), Some((carriage, carriage_written))) => {
                // A term only: its own range, so that the smooth rod offset is not blamed.
                carriage_written.check(
                    origin,
                    carriage,
                    Range::closed(-MAX_LENGTH_MM, MAX_LENGTH_MM, "mm"),
                    "a length",
                    "",
                )?;
                let offset = -effector - carriage;
                let why = format!(
                    "DELTA_RADIUS = DELTA_SMOOTH_ROD_OFFSET − DELTA_EFFECTOR_OFFSET {effector} − \
                     DELTA_CARRIAGE_OFFSET {carriage} = DELTA_SMOOTH_ROD_OFFSET {}",
                    signed(offset)
                );
                Some((smooth + offset, written.plus(offset, why)))
            }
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
    let (Some((rod, rod_written)), Some((radius, radius_written)), Some((height, height_written))) =
        (rod, radius, height)
    else {
        let hint = if defines.contains_key("DELTA") {
            ""
        } else {
            " (and no active #define DELTA: is this a delta's Configuration.h?)"
        };
        return Err(missing_keys(Firmware::Marlin, origin, &missing, hint));
    };
    // One trim for the three towers, added to DELTA_RADIUS or DELTA_DIAGONAL_ROD.
    let one_trim = |name: &str, base: Written| -> Result<(f64, Written), Error> {
        let Some(elements) = triple(&defines, name, origin)? else {
            return Ok((0.0, base));
        };
        let trims = elements.each_ref().map(|(trim, _)| *trim);
        let [(trim, written), ..] = elements;
        if trims != [trim; 3] {
            return Err(super::printer::differing(
                origin,
                name,
                &trims,
                "deltaspace models one delta radius and one rod length for all three towers",
            ));
        }
        written.check(
            origin,
            trim,
            Range::closed(-MAX_LENGTH_MM, MAX_LENGTH_MM, "mm"),
            "a trim",
            "",
        )?;
        let why = format!("{name} adds {trim} mm to {}", base.key);
        Ok((trim, base.plus(trim, why)))
    };
    let (radius_trim, radius_written) = one_trim("DELTA_RADIUS_TRIM_TOWER", radius_written)?;
    let (rod_trim, rod_written) = one_trim("DELTA_DIAGONAL_ROD_TRIM_TOWER", rod_written)?;
    let (radius, rod) = (radius + radius_trim, rod + rod_trim);
    let angle_trims = triple(&defines, "DELTA_TOWER_ANGLE_TRIM", origin)?;
    let trim = numbers(&angle_trims);
    let endstop_adj = numbers(&triple(&defines, "DELTA_ENDSTOP_ADJ", origin)?);
    let rise = centred_rise(rod, radius);
    let top = height + rise;
    let notes = vec![
        format!(
            "Marlin: DELTA_DIAGONAL_ROD = {rod}, DELTA_RADIUS = {radius}, {height_name} = {height} (every carriage's top = {height_name} + √(L² − R²)), DELTA_TOWER_ANGLE_TRIM = {trim:?} (towers at 210°, 330°, 90° + trim)."
        ),
        format!(
            "DELTA_ENDSTOP_ADJ = {endstop_adj:?}: where the switches sit above the homed carriages; it does not move the base plane."
        ),
    ];
    let angles = std::array::from_fn(|tower| {
        let key = format!("DELTA_TOWER_ANGLE_TRIM[{tower}]");
        let written = angle_trims.as_ref().map_or_else(
            || Written::default(&key, 0.0),
            |trims| trims[tower].1.clone(),
        );
        let nominal = NOMINAL_ANGLES_DEG[tower];
        written.plus(nominal, format!("the tower's angle is {nominal}° + {key}"))
    });
    let top_why = format!(
        "every carriage's top is {height_name} + √(DELTA_DIAGONAL_ROD² − DELTA_RADIUS²) = \
         {height_name} + {rise} mm"
    );
    let height_written = height_written.plus(rise, top_why);
    let z_min = get("Z_MIN_POS")?;
    let print_radius = get("DELTA_PRINTABLE_RADIUS")?;
    let written = DeltaKeys {
        rod: rod_written,
        radius: radius_written,
        effector: effector.as_ref().map(|(_, written)| written.clone()),
        angles,
        height: Some((height_written.clone(), top)),
        tops: [(); 3].map(|_| height_written.clone()),
        z_min: z_min.as_ref().map_or_else(
            || Written::default("Z_MIN_POS", 0.0),
            |(_, written)| written.clone(),
        ),
        print_radius: print_radius.as_ref().map(|(_, written)| written.clone()),
    };
    Ok(PrinterDelta {
        firmware: Firmware::Marlin,
        origin: origin.to_string(),
        rod_length: rod,
        delta_radius: radius,
        effector_radius: effector.map(|(radius, _)| radius),
        tower_angles_deg: std::array::from_fn(|tower| NOMINAL_ANGLES_DEG[tower] + trim[tower]),
        carriage_top_mm: [top; 3],
        z_min_mm: z_min.map_or(0.0, |(z, _)| z),
        print_radius_mm: print_radius.map(|(radius, _)| radius),
        notes,
        written: Box::new(written),
    })
}

/// Marlin's towers before DELTA_TOWER_ANGLE_TRIM, degrees.
const NOMINAL_ANGLES_DEG: [f64; 3] = [210.0, 330.0, 90.0];

/// `x` with its sign, as a term: `+ 5`, `− 24`.
fn signed(x: f64) -> String {
    if x < 0.0 {
        format!("− {}", -x)
    } else {
        format!("+ {x}")
    }
}
