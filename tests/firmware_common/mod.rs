//! Shared by tests/firmware.rs, tests/firmware_inputs.rs and tests/firmware_map.rs: Klipper's
//! and Marlin's example geometries and the import through `robots --from-*`.
#![allow(
    dead_code,
    reason = "each test binary uses a different part of this module"
)]

use std::path::Path;

use deltaspace_model::{Geometry, Model};

use super::common::run_cli as deltaspace;

/// From Klipper3d/klipper config/example-delta.cfg (commit 15b5dbaf): the geometry keys only.
pub const KLIPPER_EXAMPLE: &str = "\
# This file is an example config file for linear delta style printers.
[stepper_a]
step_pin: ar54
position_endstop: 297.05
arm_length: 333.0

[stepper_b]
step_pin: ar60

[stepper_c]
step_pin: ar46

[printer]
kinematics: delta
max_velocity: 300
delta_radius: 174.75
";

/// From MarlinFirmware/Configurations config/examples/delta/FLSUN/kossel_mini/Configuration.h
/// (commit 004e326c): the delta settings, with the file's commented-out trims.
pub const MARLIN_EXAMPLE: &str = "\
#define DELTA
  #define DELTA_PRINTABLE_RADIUS 85.0     // (mm)
  #define DELTA_DIAGONAL_ROD 218.0        // (mm)
  #define DELTA_HEIGHT 280.00             // (mm) Get this value from G33 auto calibrate
  #define DELTA_ENDSTOP_ADJ { 0.0, 0.0, 0.0 } // Get these values from G33 auto calibrate
  #define DELTA_RADIUS 101.0              // (mm) Get this value from G33 auto calibrate
  #define DELTA_TOWER_ANGLE_TRIM { 0.0, 0.0, 0.0 } // Get these values from G33 auto calibrate
  //#define DELTA_RADIUS_TRIM_TOWER { 0.0, 0.0, 0.0 }
  //#define DELTA_DIAGONAL_ROD_TRIM_TOWER { 0.0, 0.0, 0.0 }
#define Z_MIN_POS 0
";

/// Imports `text` with `robots FLAG FILE` and returns the printed robot file and its model.
pub fn import(dir: &Path, flag: &str, file: &str, text: &str) -> (String, Model) {
    std::fs::write(dir.join(file), text).unwrap();
    let run = deltaspace(dir, &["robots", flag, file], "");
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let geometry = Geometry::from_toml_str(&run.stdout, file).unwrap();
    (run.stdout.clone(), Model::new(&geometry).unwrap())
}

/// The number after `prefix` on the robot file's comment line that holds it.
pub fn comment_number(text: &str, prefix: &str) -> f64 {
    let line = text
        .lines()
        .find(|line| line.starts_with('#') && line.contains(prefix))
        .unwrap_or_else(|| panic!("no '{prefix}' in {text}"));
    let rest = &line[line.find(prefix).unwrap() + prefix.len()..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}
