//! Firmware configs that `robots --from-klipper`, `--from-marlin` and `--from-reprap` must
//! refuse, naming the key (missing geometry, rotary deltas in the wrong form, contradictions,
//! overflows), and the odd files they must read as the plain one (a Windows editor's, a value
//! written twice the same way). The imports and their IK: tests/firmware.rs.

mod common;
mod firmware_common;

use common::run_cli as deltaspace;
use firmware_common::{import, KLIPPER_EXAMPLE, MARLIN_EXAMPLE};

#[test]
fn files_without_the_geometry_are_refused_naming_the_missing_keys() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str, &[&str]); 3] = [
        (
            "--from-klipper",
            "printer.cfg",
            "[printer]\nkinematics: delta\n[stepper_a]\nposition_endstop = 297\n",
            &["missing [printer] delta_radius, [stepper_a] arm_length"],
        ),
        (
            "--from-marlin",
            "Configuration.h",
            "#define DELTA\n//#define DELTA_DIAGONAL_ROD 218.0\n#define DELTA_RADIUS 101.0\n",
            &["missing #define DELTA_DIAGONAL_ROD", "#define DELTA_HEIGHT"],
        ),
        (
            "--from-reprap",
            "config.g",
            "M665 R160 ; no rod, no height\nM666 X0 Y0 Z0\n",
            &["missing M665 L, M665 H"],
        ),
    ];
    for (flag, file, text, needles) in cases {
        std::fs::write(dir.path().join(file), text).unwrap();
        let run = deltaspace(dir.path(), &["robots", flag, file], "");
        run.assert_exit(1, needles);
        assert!(run.stderr.contains(file), "{}", run.stderr);
        assert!(run.stdout.is_empty(), "{}", run.stdout);
    }
}

#[test]
fn rotary_deltas_and_contradictions_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, String, &[&str]); 6] = [
        (
            "--from-klipper",
            "printer.cfg",
            // A rotary delta is read (tests/firmware_rotary.rs), but not without its keys.
            "[printer]\nkinematics: rotary_delta\n".into(),
            &["[printer] shoulder_radius", "[stepper_a] upper_arm_length"],
        ),
        (
            "--from-reprap",
            "config.g",
            // A rotary delta is read (tests/firmware_reprap_rotary.rs), but not with M665.
            "M669 K10 ; rotary delta\nM665 L250 R160 H240\n".into(),
            &["line 2: M665", "rotary delta", "one kinematics per config"],
        ),
        (
            "--from-klipper",
            "printer.cfg",
            format!("{KLIPPER_EXAMPLE}[stepper_b]\narm_length: 334.5\n"),
            &[
                "arm_length differs",
                "[333.0, 334.5, 333.0]",
                "one rod_length",
            ],
        ),
        (
            "--from-reprap",
            "config.g",
            "M665 L260.1:260.2:260.0 R160 H240\n".into(),
            &["M665 L", "differs", "[260.1, 260.2, 260.0]"],
        ),
        (
            "--from-marlin",
            "Configuration.h",
            format!("{MARLIN_EXAMPLE}#define DELTA_RADIUS_TRIM_TOWER {{ 0.1, 0.0, 0.0 }}\n"),
            &["DELTA_RADIUS_TRIM_TOWER differs", "[0.1, 0.0, 0.0]"],
        ),
        (
            "--from-marlin",
            "Configuration.h",
            format!("{MARLIN_EXAMPLE}#define DELTA_DIAGONAL_ROD 218.5\n"),
            &[
                "DELTA_DIAGONAL_ROD is defined twice",
                "'218.0' on line 3, '218.5'",
            ],
        ),
    ];
    for (flag, file, text, needles) in cases {
        std::fs::write(dir.path().join(file), text).unwrap();
        deltaspace(dir.path(), &["robots", flag, file], "").assert_exit(1, needles);
    }
    // One value written two ways is one value, not a contradiction.
    let (plain, _) = import(dir.path(), "--from-marlin", "plain.h", MARLIN_EXAMPLE);
    let twice = format!(
        "{MARLIN_EXAMPLE}#define DELTA_DIAGONAL_ROD 218\n#define DELTA_TOWER_ANGLE_TRIM {{0,0.0,0}}\n"
    );
    let (again, _) = import(dir.path(), "--from-marlin", "twice.h", &twice);
    assert_eq!(plain.replace("plain.h", "twice.h"), again);
}

#[test]
fn windows_editors_continuations_and_overflows() {
    let dir = tempfile::tempdir().unwrap();
    // A byte-order mark and CRLF line ends (a Windows editor) import as the plain file.
    let (plain, _) = import(dir.path(), "--from-klipper", "plain.cfg", KLIPPER_EXAMPLE);
    let windows = format!("\u{feff}{}", KLIPPER_EXAMPLE.replace('\n', "\r\n"));
    let (bom, _) = import(dir.path(), "--from-klipper", "bom.cfg", &windows);
    let body = |text: &str| {
        text.lines()
            .filter(|l| !l.starts_with('#'))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(body(&plain), body(&bom));
    // An indented line continues the value before it, as Klipper reads it: a number
    // continued on the next line is no number.
    let continued = KLIPPER_EXAMPLE.replace("arm_length: 333.0\n", "arm_length: 333.0\n  400\n");
    std::fs::write(dir.path().join("continued.cfg"), continued).unwrap();
    let run = deltaspace(
        dir.path(),
        &["robots", "--from-klipper", "continued.cfg"],
        "",
    );
    run.assert_exit(1, &["[stepper_a] arm_length", "333.0 400"]);
    // A value that overflows the conversion is refused by its own key and range.
    let huge = KLIPPER_EXAMPLE.replace("arm_length: 333.0", "arm_length: 1e200");
    std::fs::write(dir.path().join("huge.cfg"), huge).unwrap();
    let run = deltaspace(dir.path(), &["robots", "--from-klipper", "huge.cfg"], "");
    run.assert_exit(1, &["[stepper_a] arm_length = 1e200", "(0, 1e6] mm"]);
    // Each tower's top is bounded, not only the lowest one (which sets the base plane), and
    // the refusal names the tower's M666 word as written.
    for trim in ["X1e300", "Y1e300", "X-1e300"] {
        let config = format!("M665 L250 R124 H250\nM666 {trim}\n");
        std::fs::write(dir.path().join("trim.g"), config).unwrap();
        let run = deltaspace(dir.path(), &["robots", "--from-reprap", "trim.g"], "");
        let word = format!("trim.g: line 2: M666 {trim}: accepted a value in");
        run.assert_exit(1, &[&word, "a carriage top in [-1e6, 1e6] mm"]);
    }
    // An [include] is not followed, and the terminal is told.
    let included = format!("{KLIPPER_EXAMPLE}[include macros.cfg]\n");
    std::fs::write(dir.path().join("included.cfg"), included).unwrap();
    let run = deltaspace(
        dir.path(),
        &["robots", "--from-klipper", "included.cfg"],
        "",
    );
    run.assert_exit(0, &["note: [include] files were not followed"]);
}
