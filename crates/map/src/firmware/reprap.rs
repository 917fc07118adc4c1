//! RepRapFirmware's `config.g`, as src/Movement/Kinematics/LinearDeltaKinematics.cpp uses
//! it: `M665 L R H B X Y Z` (diagonal, delta radius, homed nozzle height, printable radius,
//! tower angle corrections: towers at 210° + X, 330° + Y, 90° + Z), `M666 X Y Z` (endstop
//! corrections; A and B, a bed tilt, must be 0) and `M208 S1 Z` (the Z minimum; also the
//! `M208 Zmin:max` form). A tower's homed carriage height is H + √(L² − R²) + its M666
//! correction. Parameters of a repeated command add to or replace the earlier ones, as the
//! firmware applies them. A config that selects a rotary delta (`M669 K10`) is read by
//! `reprap_rotary_parse`; any other M669 kinematics than K3 (linear delta) is refused. Comments
//! start with `;`; a parameter letter given twice in one command of those read is refused.

use super::gcode::{command, texts, Params};
use super::printer::{centred_rise, differing, missing_keys, Firmware, PrinterDelta};
use super::printers::Printer;
use super::reprap_rotary_parse;
use super::written::{DeltaKeys, Written};
use crate::Error;

fn single(params: &Params, letter: char, what: &str, origin: &str) -> Result<Option<f64>, Error> {
    match params.get(&letter).map(Vec::as_slice) {
        None => Ok(None),
        Some([value]) => Ok(Some(*value)),
        Some(values) if !values.is_empty() && values.iter().all(|v| *v == values[0]) => {
            Ok(Some(values[0]))
        }
        Some([]) => Err(Error::input(origin, format!("{what} has no value"))),
        Some(values) => Err(differing(
            origin,
            what,
            values,
            "deltaspace models one value for all three towers",
        )),
    }
}

/// Reads a config.g: a rotary delta where an M669 selects K10, else a linear delta.
pub(super) fn parse(text: &str, origin: &str) -> Result<Printer, Error> {
    for (index, line) in text.lines().enumerate() {
        if let Some((name, params)) = command(line, origin, index + 1)? {
            if name == "M669" && params.get(&'K').map(Vec::as_slice) == Some(&[10.0][..]) {
                return reprap_rotary_parse::parse(text, origin).map(Printer::ReprapRotary);
            }
        }
    }
    parse_linear(text, origin).map(Printer::Linear)
}

fn parse_linear(text: &str, origin: &str) -> Result<PrinterDelta, Error> {
    let mut m665 = Params::new();
    let mut m666 = Params::new();
    let mut z_min = None;
    // Each parameter of M665 and M666 as the file last writes it, and M208's Z minimum.
    let mut written = std::collections::BTreeMap::<String, Written>::new();
    let mut z_min_written = None;
    for (index, line) in text.lines().enumerate() {
        let Some((name, params)) = command(line, origin, index + 1)? else {
            continue;
        };
        if name == "M665" || name == "M666" {
            for (letter, text) in texts(line) {
                let key = format!("{name} {letter}");
                let shown = format!("line {}: {name} {letter}{text}", index + 1);
                written.insert(key.clone(), Written::given(key, shown));
            }
        }
        match name.as_str() {
            "M665" => m665.extend(params),
            "M666" => m666.extend(params),
            "M669" => match params.get(&'K').map(Vec::as_slice) {
                Some([k]) if *k != 3.0 => {
                    return Err(Error::input(
                        origin,
                        format!(
                            "line {}: M669 K{k}: accepted K3 (a linear delta) or K10 (a rotary \
                             delta)",
                            index + 1
                        ),
                    ))
                }
                _ => {}
            },
            "M208" => {
                let minima = params.get(&'S').is_some_and(|s| s.first() == Some(&1.0));
                let low = match params.get(&'Z').map(Vec::as_slice) {
                    Some([low, _high]) => Some(*low),
                    Some([value]) if minima => Some(*value),
                    _ => None,
                };
                if low.is_some() {
                    z_min = low;
                    let command = line.split(';').next().unwrap_or("").trim();
                    let shown = format!("line {}: {command}", index + 1);
                    z_min_written = Some(Written::given("M208 S1 Z", shown));
                }
            }
            _ => {}
        }
    }
    let rod = single(&m665, 'L', "M665 L (diagonal rod length per tower)", origin)?;
    let radius = single(&m665, 'R', "M665 R", origin)?;
    let height = single(&m665, 'H', "M665 H", origin)?;
    let missing: Vec<&str> = [("M665 L", rod), ("M665 R", radius), ("M665 H", height)]
        .into_iter()
        .filter(|(_, value)| value.is_none())
        .map(|(name, _)| name)
        .collect();
    let (Some(rod), Some(radius), Some(height)) = (rod, radius, height) else {
        return Err(missing_keys(Firmware::Reprap, origin, &missing, ""));
    };
    let per_tower = |params: &Params, command: &str| -> Result<[f64; 3], Error> {
        let mut values = [0.0; 3];
        for (tower, letter) in ['X', 'Y', 'Z'].into_iter().enumerate() {
            values[tower] =
                single(params, letter, &format!("{command} {letter}"), origin)?.unwrap_or(0.0);
        }
        Ok(values)
    };
    let corrections = per_tower(&m665, "M665")?;
    let endstops = per_tower(&m666, "M666")?;
    for letter in ['A', 'B'] {
        if let Some(tilt) = single(&m666, letter, &format!("M666 {letter}"), origin)? {
            if tilt != 0.0 {
                return Err(Error::input(
                    origin,
                    format!(
                        "M666 {letter}{tilt}: accepted 0 (a tilted bed is not modelled: level \
                         the bed or leave the tilt out)"
                    ),
                ));
            }
        }
    }
    let rise = centred_rise(rod, radius);
    let key = |command: &str, letter: char| {
        let key = format!("{command} {letter}");
        written
            .get(&key)
            .cloned()
            .unwrap_or_else(|| Written::default(key, 0.0))
    };
    let top_why = format!(
        "a tower's carriage top is M665 H + √(L² − R²) + its M666 = M665 H + {rise} mm + M666"
    );
    let height_written = key("M665", 'H').plus(rise, top_why.clone());
    let towers = ['X', 'Y', 'Z'];
    let keys = DeltaKeys {
        rod: key("M665", 'L'),
        radius: key("M665", 'R'),
        effector: None,
        angles: std::array::from_fn(|tower| {
            let nominal = NOMINAL_ANGLES_DEG[tower];
            let letter = towers[tower];
            key("M665", letter).plus(
                nominal,
                format!("the tower's angle is {nominal}° + M665 {letter}"),
            )
        }),
        height: Some((height_written.clone(), height + rise)),
        tops: std::array::from_fn(|tower| {
            let letter = towers[tower];
            match written.get(&format!("M666 {letter}")) {
                Some(given) => given.clone().plus(height + rise, top_why.clone()),
                None => height_written.clone(),
            }
        }),
        z_min: z_min_written.unwrap_or_else(|| Written::default("M208 S1 Z", 0.0)),
        print_radius: written.get("M665 B").cloned(),
    };
    let notes = vec![format!(
        "RepRapFirmware: M665 L{rod} R{radius} H{height}, tower corrections {corrections:?} (towers at 210°, 330°, 90° + X, Y, Z), M666 {endstops:?} (a tower's top = H + √(L² − R²) + its M666)."
    )];
    Ok(PrinterDelta {
        firmware: Firmware::Reprap,
        origin: origin.to_string(),
        rod_length: rod,
        delta_radius: radius,
        effector_radius: None,
        tower_angles_deg: std::array::from_fn(|tower| {
            NOMINAL_ANGLES_DEG[tower] + corrections[tower]
        }),
        carriage_top_mm: endstops.map(|adjust| height + rise + adjust),
        z_min_mm: z_min.unwrap_or(0.0),
        print_radius_mm: single(&m665, 'B', "M665 B", origin)?,
        notes,
        written: Box::new(keys),
    })
}

/// RepRapFirmware's towers before M665 X, Y, Z, degrees.
const NOMINAL_ANGLES_DEG: [f64; 3] = [210.0, 330.0, 90.0];
