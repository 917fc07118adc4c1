//! A firmware value out of range is refused by the file's own key, with the value as the file
//! writes it and the range that key accepts (`robots --from-*`, exit 1): never by a robot
//! file's field derived from it (`azimuths_deg`, `effector_radius`, `base_radius`,
//! `stroke_max`), a derived sum (`1000000090` for a trim of 1e9) or a formula. Missing keys,
//! rotary deltas in the wrong form and contradictions: tests/firmware_inputs.rs.

mod common;
mod firmware_common;

use std::path::Path;

use common::run_cli as deltaspace;
use firmware_common::{import, KLIPPER_EXAMPLE, MARLIN_EXAMPLE};

const KLIPPER_ROTARY: &str = include_str!("../examples/printer-klipper-rotary.cfg");
const REPRAP_ROTARY: &str = include_str!("../examples/printer-reprap-rotary.g");

/// A refusal: `text` as `file` for `robots FLAG`, the message's needles, and the derived
/// names it must not give instead.
struct Refusal<'a> {
    flag: &'a str,
    file: &'a str,
    text: String,
    needles: &'a [&'a str],
    derived: &'a [&'a str],
}

/// Each refusal exits 1 with nothing on stdout, and its message starts with the file and
/// holds every needle and none of the derived names; every case that does not is reported.
fn assert_refused(dir: &Path, refusals: &[Refusal]) {
    let mut failures = Vec::new();
    for case in refusals {
        std::fs::write(dir.join(case.file), &case.text).unwrap();
        let run = deltaspace(dir, &["robots", case.flag, case.file], "");
        let prefix = format!("error: {}: ", case.file);
        let mut wrong: Vec<String> = case
            .needles
            .iter()
            .chain([&prefix.as_str()])
            .filter(|needle| !run.stderr.contains(**needle))
            .map(|needle| format!("lacks '{needle}'"))
            .collect();
        wrong.extend(
            case.derived
                .iter()
                .filter(|derived| run.stderr.contains(**derived))
                .map(|derived| format!("names '{derived}'")),
        );
        if run.code != Some(1) || !run.stdout.is_empty() {
            wrong.push(format!(
                "exit {:?}, {} bytes on stdout",
                run.code,
                run.stdout.len()
            ));
        }
        if !wrong.is_empty() {
            failures.push(format!(
                "{}: {}\n  {}",
                case.file,
                wrong.join("; "),
                run.stderr
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn klipper<'a>(text: String, needles: &'a [&'a str], derived: &'a [&'a str]) -> Refusal<'a> {
    Refusal {
        flag: "--from-klipper",
        file: "printer.cfg",
        text,
        needles,
        derived,
    }
}

fn marlin<'a>(text: String, needles: &'a [&'a str], derived: &'a [&'a str]) -> Refusal<'a> {
    Refusal {
        flag: "--from-marlin",
        file: "Configuration.h",
        text,
        needles,
        derived,
    }
}

fn reprap<'a>(text: String, needles: &'a [&'a str], derived: &'a [&'a str]) -> Refusal<'a> {
    Refusal {
        flag: "--from-reprap",
        file: "config.g",
        text,
        needles,
        derived,
    }
}

#[test]
fn klipper_refusals_name_the_stepper_key_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut cases = vec![
        // Two towers at one azimuth: B's angle written, A's the default.
        klipper(
            format!("{KLIPPER_EXAMPLE}[stepper_b]\nangle: 210\n"),
            &[
                "[stepper_b] angle = 210: puts its tower at 210°, the azimuth of the tower of \
                 [stepper_a] angle = 210 (the default): accepted a value in [-720, 720] degrees \
                 at least 1e-6° from 210 (mod 360°)",
            ],
            &["azimuths_deg", "leg 1"],
        ),
        // One tower's top: the stepper named, the range its position_endstop takes.
        klipper(
            format!("{KLIPPER_EXAMPLE}[stepper_c]\nposition_endstop: 1e9\n"),
            &[
                "[stepper_c] position_endstop = 1e9: accepted a value in \
                 [-1000283.4632912742, 999716.5367087258] mm",
                "a carriage top in [-1e6, 1e6] mm above the bed",
            ],
            &["1000000283"],
        ),
        // The nozzle's lowest height above the carriages' top: no stroke.
        klipper(
            format!("{KLIPPER_EXAMPLE}minimum_z_position: 600\n"),
            &[
                "[printer] minimum_z_position = 600: accepted a height in \
                 [-999419.4867087258, 580.5132912741965) mm",
                "below the lowest carriage top 580.5132912741965 mm ([stepper_a] \
                 position_endstop = 297.05",
            ],
            &["stroke_max", "carriage top above the lowest nozzle height"],
        ),
    ];
    // print_radius was echoed into the robot file whatever it was (exit 0).
    let radii = ["-5", "1e9", "0"];
    let needles: Vec<String> = radii
        .iter()
        .map(|radius| {
            format!("[printer] print_radius = {radius}: accepted a printable radius in (0, 1e6] mm")
        })
        .collect();
    let needles: Vec<[&str; 1]> = needles.iter().map(|needle| [needle.as_str()]).collect();
    for (radius, needles) in radii.iter().zip(&needles) {
        let text = format!("{KLIPPER_EXAMPLE}print_radius: {radius}\n");
        cases.push(klipper(text, needles, &["printable radius: "]));
    }
    assert_refused(dir.path(), &cases);
    // In range, it is the robot file's comment, as before.
    let text = format!("{KLIPPER_EXAMPLE}print_radius: 150.5\n");
    let (robot, _) = import(dir.path(), "--from-klipper", "ok.cfg", &text);
    assert!(
        robot.contains("# The firmware's own printable radius: 150.5 mm."),
        "{robot}"
    );
}

#[test]
fn marlin_refusals_name_the_define_and_element_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let angle_trim = "DELTA_TOWER_ANGLE_TRIM { 0.0, 0.0, 0.0 }";
    let cases = [
        marlin(
            format!("{MARLIN_EXAMPLE}#define DELTA_EFFECTOR_OFFSET -24.0\n"),
            &[
                "DELTA_EFFECTOR_OFFSET = -24.0 (line 11): accepted an effector radius in \
               (0, 1e6] mm",
            ],
            &["effector_radius"],
        ),
        marlin(
            MARLIN_EXAMPLE.replace(angle_trim, "DELTA_TOWER_ANGLE_TRIM { 10.0, -5.0, 1e9 }"),
            &[
                "DELTA_TOWER_ANGLE_TRIM[2] = 1e9 (line 7): accepted an angle in [-810, 630] \
                 degrees (the tower's angle is 90° + DELTA_TOWER_ANGLE_TRIM[2]",
            ],
            &["1000000090", "DELTA_TOWER_ANGLE_TRIM ="],
        ),
        // A trim that puts tower B on tower A.
        marlin(
            MARLIN_EXAMPLE.replace(angle_trim, "DELTA_TOWER_ANGLE_TRIM { 0.0, -120, 0.0 }"),
            &[
                "DELTA_TOWER_ANGLE_TRIM[1] = -120 (line 7): puts its tower at 210°, the \
                 azimuth of the tower of DELTA_TOWER_ANGLE_TRIM[0] = 0.0 (line 7): accepted a \
                 value in [-1050, 390] degrees at least 1e-6° from -120 (mod 360°)",
            ],
            &["azimuths_deg"],
        ),
        marlin(
            MARLIN_EXAMPLE.replace("DELTA_HEIGHT 280.00", "DELTA_HEIGHT 1e9"),
            &[
                "DELTA_HEIGHT = 1e9 (line 4): accepted a height in [",
                "a carriage top in [-1e6, 1e6] mm above the bed",
            ],
            &["1000000193"],
        ),
        marlin(
            MARLIN_EXAMPLE.replace("RADIUS 85.0", "RADIUS -85.0"),
            &[
                "DELTA_PRINTABLE_RADIUS = -85.0 (line 2): accepted a printable radius in \
               (0, 1e6] mm",
            ],
            &[],
        ),
    ];
    assert_refused(dir.path(), &cases);
    // An effector radius in range is the robot's.
    let text = format!("{MARLIN_EXAMPLE}#define DELTA_EFFECTOR_OFFSET 24.0\n");
    let (robot, _) = import(dir.path(), "--from-marlin", "ok.h", &text);
    assert!(robot.contains("effector_radius = 24.0"), "{robot}");
}

#[test]
fn reprap_refusals_name_the_gcode_word_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let plain = "M665 L250 R160 H240";
    let cases = [
        reprap(
            format!("{plain}\nM665 X120\n"),
            &[
                "line 2: M665 X120: puts its tower at 330°, the azimuth of the tower of M665 Y = \
               0 (the default)",
            ],
            &["azimuths_deg"],
        ),
        reprap(
            format!("{plain} B-5\n"),
            &["line 1: M665 B-5: accepted a printable radius in (0, 1e6] mm"],
            &["printable radius: "],
        ),
        reprap(
            "M665 L250 R160 H1e9\n".into(),
            &[
                "line 1: M665 H1e9: accepted a height in [",
                "a carriage top in [-1e6, 1e6] mm above the bed",
            ],
            &["1000000192"],
        ),
        reprap(
            format!("{plain} Z1e9\n"),
            &["line 1: M665 Z1e9: accepted an angle in [-810, 630] degrees"],
            &["1000000090", "M665 X/Y/Z"],
        ),
        reprap(
            format!("{plain}\nM208 S1 Z-999999\n"),
            &[
                "line 2: M208 S1 Z-999999: accepted a height in [",
                "the carriages' stroke in (0, 1e6] mm",
            ],
            &["stroke_max"],
        ),
        reprap(
            "M665 L1000000 R999990 H240\n".into(),
            &["line 1: M665 R999990: accepted a delta radius in (0, 999980] mm"],
            &["base_radius ="],
        ),
    ];
    assert_refused(dir.path(), &cases);
}

#[test]
fn rotary_refusals_name_the_key_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let corrections = "X180 Y180 Z180";
    let cases = [
        klipper(
            format!("{KLIPPER_ROTARY}\n[stepper_b]\nangle: 30\n"),
            &[
                "[stepper_b] angle = 30: puts its tower at 30°, the azimuth of the tower of \
               [stepper_a] angle = 30 (the default)",
            ],
            &["azimuths_deg"],
        ),
        // Accepted before (base_radius = 15 passed the robot file's check).
        klipper(
            KLIPPER_ROTARY.replace("shoulder_radius: 33.900", "shoulder_radius: -5"),
            &["[printer] shoulder_radius = -5: accepted a shoulder radius in (0, 999980] mm"],
            &[],
        ),
        klipper(
            format!("{KLIPPER_ROTARY}minimum_z_position: 1e9\n"),
            &["[printer] minimum_z_position = 1e9: accepted a height in [-1e6, 1e6] mm"],
            &[],
        ),
        reprap(
            REPRAP_ROTARY.replace(corrections, "X180 Y300 Z180"),
            &[
                "line 14: M669 Z180: puts its tower at 270°, the azimuth of the tower of line 14: \
               M669 Y300",
            ],
            &["azimuths_deg"],
        ),
        reprap(
            REPRAP_ROTARY.replace("R33.9", "R999990"),
            &["line 14: M669 R999990 (delta radius): accepted a length in (0, 999980] mm"],
            &["base_radius"],
        ),
        reprap(
            REPRAP_ROTARY.replace("B166.8", "B1e9"),
            &["line 14: M669 B1e9 (print radius): accepted a length in (0, 1e6] mm"],
            &["B1000000000"],
        ),
    ];
    assert_refused(dir.path(), &cases);
}
