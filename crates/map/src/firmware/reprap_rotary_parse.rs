//! config.g of a rotary delta (`M669 K10`) read into a [`ReprapRotary`], with the command
//! semantics of RepRapFirmware (see `reprap_rotary` for the parameters and their sources):
//! M669 K10 from another kinematics starts from the defaults (M669 and M666 lines before it
//! configured another kinematics); later lines replace a parameter, as RRF applies them, and
//! the notes say so; M665 (which would switch RRF to a linear delta) and another M669 K are
//! refused, as is a parameter given twice in one command (`gcode`). U, L, R, H are required
//! (RRF's defaults describe no machine); A and B default to RRF's, stated in the notes.

use deltaspace_model::MAX_LENGTH_MM;

use super::gcode::{command, texts, Params};
use super::printer::{differing, missing_keys, Firmware, DEFAULT_EFFECTOR_RADIUS_MM};
use super::reprap_rotary::shown_limit;
use super::reprap_rotary::{
    ReprapRotary, ReprapRotaryConfig, DEFAULT_ARM_ANGLES_DEG, DEFAULT_PRINT_RADIUS_MM,
    RRF_ARM_ANGLE_LIMIT_DEG, RRF_TOWER_ANGLES_DEG,
};
use super::written::{distinct_towers, Range, Written};
use crate::Error;

/// One parameter as the file last set it: its values and line.
type Seen = std::collections::BTreeMap<char, (Vec<f64>, usize)>;

/// Reads a config.g that selects `M669 K10` (see the module's documentation).
pub(super) fn parse(text: &str, origin: &str) -> Result<ReprapRotary, Error> {
    let mut m669 = Seen::new();
    let mut m666 = Seen::new();
    let mut z_limits = [None, None];
    let mut selected: Option<usize> = None;
    let mut replaced = Vec::new();
    let record = |seen: &mut Seen, params: Params, line: usize, replaced: &mut Vec<String>| {
        for (letter, values) in params {
            if let Some((_, earlier)) = seen.insert(letter, (values, line)) {
                replaced.push(format!("{letter} of line {line} replaces line {earlier}'s"));
            }
        }
    };
    for (index, line) in text.lines().enumerate() {
        let number = index + 1;
        let Some((name, mut params)) = command(line, origin, number)? else {
            continue;
        };
        match name.as_str() {
            "M669" => match params.remove(&'K').as_deref() {
                Some([k]) if *k == 10.0 => {
                    if selected.is_none() {
                        // From another kinematics RRF starts the rotary one from its defaults.
                        m669.clear();
                        m666.clear();
                        replaced.clear();
                        selected = Some(number);
                    }
                    record(&mut m669, params, number, &mut replaced);
                }
                Some(k) => {
                    return Err(Error::input(
                        origin,
                        format!(
                            "line {number}: M669 K{}: this config selects a rotary delta (M669 \
                             K10); accepted one kinematics per config",
                            k.iter().map(f64::to_string).collect::<Vec<_>>().join(":")
                        ),
                    ))
                }
                None if selected.is_some() => record(&mut m669, params, number, &mut replaced),
                // Before K10 an M669 configures another kinematics, which K10 replaces.
                None => {}
            },
            "M666" if selected.is_some() => record(&mut m666, params, number, &mut replaced),
            "M665" => {
                return Err(Error::input(
                    origin,
                    format!(
                        "line {number}: M665 in a config that selects a rotary delta (M669 K10): \
                         RRF's rotary kinematics reads M669 U L R H A B X Y Z (an M665 L would \
                         switch it to a linear delta); accepted one kinematics per config"
                    ),
                ))
            }
            "M208" => {
                let minima = params.get(&'S').is_some_and(|s| s.first() == Some(&1.0));
                match params.get(&'Z').map(Vec::as_slice) {
                    Some([low, high]) => z_limits = [Some(*low), Some(*high)],
                    Some([value]) if minima => z_limits[0] = Some(*value),
                    Some([value]) => z_limits[1] = Some(*value),
                    _ => {}
                }
            }
            _ => {}
        }
    }
    let selected = selected.unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    // A parameter as its line writes it (`1e9`, not 1000000000).
    let as_written =
        |letter: char, line: usize| texts(lines[line - 1]).remove(&letter).unwrap_or_default();
    let bad = |letter: char, what: &str, accepted: &str| {
        let line = m669[&letter].1;
        Error::input(
            origin,
            format!(
                "line {line}: M669 {letter}{} ({what}): accepted {accepted}",
                as_written(letter, line)
            ),
        )
    };
    // U, L, H: one value or three equal ones (deltaspace has one per robot).
    let per_arm = |letter: char, what: &str| -> Result<Option<f64>, Error> {
        match m669.get(&letter) {
            None => Ok(None),
            Some((values, line)) => match values.as_slice() {
                [value] => Ok(Some(*value)),
                [a, b, c] if a == b && b == c => Ok(Some(*a)),
                [_, _, _] => Err(differing(
                    origin,
                    &format!("line {line}: M669 {letter} ({what})"),
                    values,
                    "deltaspace models one value for all three arms",
                )),
                _ => Err(bad(letter, what, "one value or three (X:Y:Z)")),
            },
        }
    };
    let single = |letter: char, what: &str| -> Result<Option<f64>, Error> {
        match m669.get(&letter).map(|(values, _)| values.as_slice()) {
            None => Ok(None),
            Some([value]) => Ok(Some(*value)),
            Some(_) => Err(bad(letter, what, "one number")),
        }
    };
    let arm = per_arm('U', "arm length")?;
    let rod = per_arm('L', "rod length")?;
    let height = per_arm('H', "bearing height above the bed")?;
    let radius = single('R', "delta radius")?;
    let missing: Vec<String> = [
        ('U', arm, "arm length"),
        ('L', rod, "rod length"),
        ('R', radius, "delta radius"),
        ('H', height, "bearing height"),
    ]
    .into_iter()
    .filter(|(_, value, _)| value.is_none())
    .map(|(letter, _, what)| format!("M669 {letter} ({what})"))
    .collect();
    let (Some(arm), Some(rod), Some(radius), Some(height)) = (arm, rod, radius, height) else {
        let missing: Vec<&str> = missing.iter().map(String::as_str).collect();
        let hint = format!(
            " (M669 K10 on line {selected}; RRF's defaults describe no particular machine)"
        );
        return Err(missing_keys(Firmware::Reprap, origin, &missing, &hint));
    };
    let length = format!("a length in (0, {MAX_LENGTH_MM:e}] mm");
    for (letter, value, what) in [('U', arm, "arm length"), ('L', rod, "rod length")] {
        if !(value > 0.0 && value <= MAX_LENGTH_MM) {
            return Err(bad(letter, what, &length));
        }
    }
    // The robot's base radius is R + the default effector radius, which must fit too.
    let radius_max = MAX_LENGTH_MM - DEFAULT_EFFECTOR_RADIUS_MM;
    if !(radius > 0.0 && radius <= radius_max) {
        return Err(bad(
            'R',
            "delta radius",
            &format!(
                "a length in (0, {radius_max}] mm (the base radius, R + the effector radius \
                 {DEFAULT_EFFECTOR_RADIUS_MM} mm, within {MAX_LENGTH_MM:e} mm)"
            ),
        ));
    }
    if height.abs() > MAX_LENGTH_MM {
        return Err(bad(
            'H',
            "bearing height",
            &format!("a height in [-{MAX_LENGTH_MM:e}, {MAX_LENGTH_MM:e}] mm"),
        ));
    }
    let limit = RRF_ARM_ANGLE_LIMIT_DEG;
    let arm_angles = match m669.get(&'A').map(|(values, _)| values.as_slice()) {
        None => DEFAULT_ARM_ANGLES_DEG,
        Some([low, high]) if -limit <= *low && low < high && *high <= limit => [*low, *high],
        Some(_) => {
            return Err(bad(
                'A',
                "the arms' minimum:maximum angle above the horizontal",
                &format!(
                    "two angles min:max, min < max, within [-{limit}, {limit}] degrees (RRF's \
                     arm angle is an arc sine: it cannot pass the vertical)"
                ),
            ))
        }
    };
    let print_radius = match single('B', "print radius")? {
        None => DEFAULT_PRINT_RADIUS_MM,
        Some(value) if value > 0.0 && value <= MAX_LENGTH_MM => value,
        Some(_) => return Err(bad('B', "print radius", &length)),
    };
    let mut corrections = [0.0; 3];
    for (tower, letter) in ['X', 'Y', 'Z'].into_iter().enumerate() {
        if let Some(value) = single(letter, "tower angle correction, degrees")? {
            if (RRF_TOWER_ANGLES_DEG[tower] + value).abs() > 720.0 {
                return Err(bad(
                    letter,
                    "tower angle correction",
                    &format!(
                        "a correction that puts the tower within [-720, 720] degrees (its \
                         nominal angle is {})",
                        RRF_TOWER_ANGLES_DEG[tower]
                    ),
                ));
            }
            corrections[tower] = value;
        }
    }
    // Two towers at one azimuth: named by the correction that puts them there.
    let angle_keys: [Written; 3] = std::array::from_fn(|tower| {
        let letter = ['X', 'Y', 'Z'][tower];
        let key = format!("M669 {letter}");
        let nominal = RRF_TOWER_ANGLES_DEG[tower];
        let written = match m669.get(&letter) {
            Some((_, line)) => Written::given(
                &key,
                format!("line {line}: {key}{}", as_written(letter, *line)),
            ),
            None => Written::default(&key, 0.0),
        };
        written.plus(nominal, format!("the tower's angle is {nominal}° + {key}"))
    });
    let angles = std::array::from_fn(|tower| RRF_TOWER_ANGLES_DEG[tower] + corrections[tower]);
    distinct_towers(
        origin,
        &angles,
        &angle_keys,
        Range::closed(-720.0, 720.0, "degrees"),
    )?;
    let mut trims = [0.0; 3];
    for (tower, letter) in ['X', 'Y', 'Z'].into_iter().enumerate() {
        if let Some((values, line)) = m666.get(&letter) {
            let homed = values.first().map(|trim| arm_angles[1] + trim);
            match (values.as_slice(), homed) {
                ([trim], Some(homed)) if homed.abs() <= limit && homed > arm_angles[0] => {
                    trims[tower] = *trim
                }
                _ => {
                    return Err(Error::input(
                        origin,
                        format!(
                            "line {line}: M666 {letter}{} (the homing switch's trim, \
                             degrees): accepted one number that keeps the homing angle A max + \
                             trim within ({}, {limit}] degrees",
                            as_written(letter, *line),
                            arm_angles[0]
                        ),
                    ))
                }
            }
        }
    }
    for (index, value) in z_limits.iter().enumerate() {
        if let Some(value) = value {
            if value.abs() > MAX_LENGTH_MM {
                return Err(Error::input(
                    origin,
                    format!(
                        "M208 Z{value} (the nozzle's {} height): accepted a height in \
                         [-{MAX_LENGTH_MM:e}, {MAX_LENGTH_MM:e}] mm",
                        ["lowest", "highest"][index]
                    ),
                ));
            }
        }
    }
    let config = ReprapRotaryConfig {
        arm_length: arm,
        rod_length: rod,
        delta_radius: radius,
        bearing_height: height,
        arm_angles_deg: arm_angles,
        print_radius,
        angle_corrections_deg: corrections,
        endstop_adjustments_deg: trims,
        z_limits,
    };
    let mut notes = vec![format!(
        "RepRapFirmware (M669 K10, line {selected}): U{arm} L{rod} R{radius} H{height} A{}:{} B{print_radius}, tower angles {:?} (-150, -30, 90 + X, Y, Z), M666 trims {trims:?} deg, M208 Z {} to {} mm.",
        arm_angles[0],
        arm_angles[1],
        config.tower_angles_deg(),
        shown_limit(z_limits[0]),
        shown_limit(z_limits[1]),
    )];
    for (letter, default) in [('A', "-45:45"), ('B', "80")] {
        if !m669.contains_key(&letter) {
            notes.push(format!(
                "M669 {letter} absent: RRF's default {letter}{default} (RotaryDeltaKinematics.h)."
            ));
        }
    }
    if !replaced.is_empty() {
        notes.push(format!(
            "Repeated M669/M666 parameters, the later kept as RRF applies them: {}.",
            replaced.join("; ")
        ));
    }
    let printer = ReprapRotary {
        origin: origin.to_string(),
        config,
        notes,
    };
    printer.to_geometry()?;
    Ok(printer)
}
