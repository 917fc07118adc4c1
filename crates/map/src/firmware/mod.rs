//! Printer firmware configurations in and out: a linear delta read from Klipper's
//! `printer.cfg`, Marlin's `Configuration.h` or RepRapFirmware's `config.g`, a rotary delta
//! from Klipper's (`klipper_rotary`) or RepRapFirmware's (`reprap_rotary`) (each module
//! takes the file's text, never a path), turned into a deltaspace robot
//! ([`deltaspace_model::Geometry`]), and the values a map says that firmware should be given
//! (`export`).
//!
//! # The conversion
//!
//! Every firmware describes the same machine: towers at angles θᵢ in the bed plane (printer
//! frame: x, y on the bed, z up from it, mm), a diagonal rod L, a delta radius R = R_b − r_e
//! (the horizontal distance bridged by a rod when the effector is centred) and the carriage
//! heights hᵢ = z + √(L² − (x − R cos θᵢ)² − (y − R sin θᵢ)²) of a nozzle point (x, y, z).
//! Each also names the height of every carriage at its top endstop, h_top,ᵢ.
//!
//! deltaspace's frame (DESIGN §1) has z pointing down from the base plane. A printer point
//! (x, y, z) is the deltaspace point (x, −y, h_top − z): a 180° turn about x, which keeps the
//! frame right-handed, so a tower at θ in the printer sits at azimuth −θ here (taken into
//! [0°, 360°)). The base plane (s = 0) is at the carriage pivots' height at the top endstop;
//! where the towers' tops differ, at the lowest of them (conservative: the higher towers
//! could travel further up, which one stroke cannot say). Rails are vertical (α = 90°, w = +z
//! down), so the carriage travel is sᵢ = h_top − hᵢ. A carriage stays above the nozzle
//! (hᵢ ≥ z), and the firmware keeps the nozzle at or above its lowest height z_min
//! (Klipper `minimum_z_position`, Marlin `Z_MIN_POS`, RepRapFirmware `M208 S1 Z`; default 0),
//! so the carriages never go below z_min either: the stroke is s ∈ [0, h_top − z_min]. The bed
//! plane (printer z = 0) lies at deltaspace z = h_top.
//!
//! The firmware gives only R = R_b − r_e, which is all the kinematics read. The effector
//! radius is the file's where it has one (Marlin's older `DELTA_EFFECTOR_OFFSET`), else
//! [`DEFAULT_EFFECTOR_RADIUS_MM`]; base_radius = R + effector_radius.
//!
//! A value outside what a robot file holds is refused by the file's own key with the value
//! as the file writes it and the range that key accepts (`written`), never by the robot
//! file's field derived from it: `[stepper_c] position_endstop = 1e9`, not a carriage top.

mod export;
mod gcode;
mod klipper;
mod klipper_rotary;
mod marlin;
mod printer;
mod printers;
mod reprap;
mod reprap_rotary;
mod reprap_rotary_parse;
mod settings;
mod written;

use crate::Error;

pub use export::{firmware_settings, FirmwarePlan, FirmwareRequest};
pub use klipper_rotary::{PrinterRotary, BOUND_SAMPLE_MM};
pub use printer::{Firmware, PrinterDelta, DEFAULT_EFFECTOR_RADIUS_MM};
pub use printers::Printer;
pub use reprap_rotary::{
    ReprapRotary, ReprapRotaryConfig, RRF_ARM_ANGLE_LIMIT_DEG, RRF_TOWER_ANGLES_DEG,
};
pub use settings::{FirmwareSetting, FirmwareSettings};

/// Reads the printer that `text` (of `origin`, a `firmware` configuration) describes.
pub fn import(firmware: Firmware, text: &str, origin: &str) -> Result<Printer, Error> {
    let printer = match firmware {
        Firmware::Klipper => klipper::parse(text, origin)?,
        Firmware::Marlin => Printer::Linear(marlin::parse(text, origin)?),
        Firmware::Reprap => reprap::parse(text, origin)?,
    };
    if let Printer::Linear(delta) = &printer {
        delta.check()?;
    }
    Ok(printer)
}
