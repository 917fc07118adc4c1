//! Firmware configurations in and out (crates/map/src/firmware): `robots --from-klipper`,
//! `--from-marlin` and `--from-reprap` on snippets of each project's own example files, each
//! imported robot's deltaspace IK held against that firmware's own carriage-height formula
//! (transcribed below, in the printer frame, z up from the bed) with the frames converted,
//! (refusals and odd files: tests/firmware_inputs.rs; `map --firmware`:
//! tests/firmware_map.rs).

use deltaspace_model::{ik, Model, Point};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;
mod firmware_common;

use firmware_common::{comment_number, import, KLIPPER_EXAMPLE, MARLIN_EXAMPLE};

/// The example of the M665 page of the Duet3D documentation (duet3d.dozuki.com/Wiki/M665).
const REPRAP_EXAMPLE: &str =
    "M665 L250 R160 B80 H240 X0 Y0 Z0 ; Set the delta calibration variables\n";

/// A tower: its angle in the printer frame (degrees, about z up) and its delta radius.
#[derive(Clone, Copy)]
struct Tower {
    x: f64,
    y: f64,
}

fn at_angle(angle_deg: f64, radius: f64) -> Tower {
    let a = angle_deg.to_radians();
    Tower {
        x: a.cos() * radius,
        y: a.sin() * radius,
    }
}

/// Klipper, klippy/kinematics/delta.py `calc_stable_position`:
/// `math.sqrt(a**2 - (t[0]-coord[0])**2 - (t[1]-coord[1])**2) + coord[2]`, and likewise
/// Marlin's `DELTA_Z(V, T)` = `V.z + SQRT(delta_diagonal_rod_2_tower[T] - HYPOT2(...))` and
/// RepRapFirmware's `LinearDeltaKinematics::Transform` (without bed tilt).
fn carriage_height(tower: Tower, arm: f64, p: [f64; 3]) -> f64 {
    (arm * arm - (tower.x - p[0]).powi(2) - (tower.y - p[1]).powi(2)).sqrt() + p[2]
}

/// Klipper's towers: `(cos(radians(angle)) * radius, sin(radians(angle)) * radius)`.
fn klipper_towers(angles: [f64; 3], radius: f64) -> [Tower; 3] {
    angles.map(|angle| at_angle(angle, radius))
}

/// Marlin's `recalc_delta_settings`: towers at 210 + trim.a, 330 + trim.b, 90 + trim.c.
fn marlin_towers(trim: [f64; 3], radius: f64) -> [Tower; 3] {
    [
        at_angle(210.0 + trim[0], radius),
        at_angle(330.0 + trim[1], radius),
        at_angle(90.0 + trim[2], radius),
    ]
}

/// RepRapFirmware's `LinearDeltaKinematics::Recalc`, term for term.
fn reprap_towers(corrections: [f64; 3], radius: f64) -> [Tower; 3] {
    let r = |deg: f64| deg.to_radians();
    [
        Tower {
            x: -(radius * r(30.0 + corrections[0]).cos()),
            y: -(radius * r(30.0 + corrections[0]).sin()),
        },
        Tower {
            x: radius * r(30.0 - corrections[1]).cos(),
            y: -(radius * r(30.0 - corrections[1]).sin()),
        },
        Tower {
            x: -(radius * r(corrections[2]).sin()),
            y: radius * r(corrections[2]).cos(),
        },
    ]
}

/// A firmware's machine as the test reads it: towers, rod, tower tops (mm above the bed).
struct Machine {
    towers: [Tower; 3],
    arm: f64,
    tops: [f64; 3],
    z_min: f64,
}

impl Machine {
    fn top(&self) -> f64 {
        self.tops.into_iter().fold(f64::INFINITY, f64::min)
    }
}

/// How the comparison maps the printer to deltaspace: right, or wrong on purpose.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Conversion {
    Right,
    /// y kept as it is (a mirror image).
    YNotFlipped,
    /// Legs 1 and 2 exchanged (towers A and B).
    TowersSwapped,
}

/// The largest |s_deltaspace − (h_top − h_firmware)| over random points in the printer's
/// volume (∞ where deltaspace's IK refuses a point the firmware reaches).
fn worst_gap(model: &Model, machine: &Machine, radius: f64, conversion: Conversion) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let top = machine.top();
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let (r, phi) = (
            radius * rng.random::<f64>().sqrt(),
            rng.random_range(0.0..360.0f64),
        );
        // Every carriage stays below the lowest top and above z_min: z ∈ [z_min, top − L].
        let z = rng.random_range(machine.z_min..top - machine.arm);
        let p = [r * phi.to_radians().cos(), r * phi.to_radians().sin(), z];
        let expected = machine
            .towers
            .map(|tower| top - carriage_height(tower, machine.arm, p));
        let y = if conversion == Conversion::YNotFlipped {
            p[1]
        } else {
            -p[1]
        };
        let Ok(mut q) = ik(model, Point::new(p[0], y, top - p[2])) else {
            return f64::INFINITY;
        };
        if conversion == Conversion::TowersSwapped {
            q.swap(0, 1);
        }
        for leg in 0..3 {
            worst = worst.max((q[leg] - expected[leg]).abs());
        }
    }
    worst
}

/// The right conversion agrees with the firmware to rounding; both wrong ones miss by mm.
#[track_caller]
fn assert_matches_firmware(model: &Model, machine: &Machine, radius: f64) {
    let right = worst_gap(model, machine, radius, Conversion::Right);
    assert!(right < 1e-9, "deltaspace IK vs the firmware's: {right} mm");
    for wrong in [Conversion::YNotFlipped, Conversion::TowersSwapped] {
        let gap = worst_gap(model, machine, radius, wrong);
        assert!(
            gap > 1.0,
            "{wrong:?} should fail the comparison, gap {gap} mm"
        );
    }
}

fn rise(arm: f64, radius: f64) -> f64 {
    (arm * arm - radius * radius).sqrt()
}

#[test]
fn klipper_example_imports_and_its_ik_matches_klipper() {
    let dir = tempfile::tempdir().unwrap();
    let (text, model) = import(dir.path(), "--from-klipper", "printer.cfg", KLIPPER_EXAMPLE);
    let machine = Machine {
        towers: klipper_towers([210.0, 330.0, 90.0], 174.75),
        arm: 333.0,
        tops: [297.05 + rise(333.0, 174.75); 3],
        z_min: 0.0,
    };
    assert!(text.contains("printer.cfg"), "{text}");
    assert_eq!(
        comment_number(&text, "Bed plane (printer z = 0): z = "),
        machine.top()
    );
    let g = &model.linear().unwrap().geometry;
    assert_eq!(g.azimuths_deg, [150.0, 30.0, 270.0]);
    assert_eq!((g.rail_angle_deg, g.stroke_min), (90.0, 0.0));
    assert_eq!(g.stroke_max, machine.top());
    assert_eq!(g.base_radius - g.effector_radius, 174.75);
    assert_matches_firmware(&model, &machine, 150.0);
}

/// Per-tower angles and endstops, as DELTA_CALIBRATE's SAVE_CONFIG block writes them (the
/// values are made up): the base plane sits at the lowest tower top.
#[test]
fn klipper_calibrated_towers_and_the_save_config_block() {
    let dir = tempfile::tempdir().unwrap();
    let config = format!(
        "{KLIPPER_EXAMPLE}[printer]\nminimum_z_position: -5 ; probing below the bed\n\
         #*# <---------------------- SAVE_CONFIG ---------------------->\n\
         #*# [stepper_a]\n#*# angle = 210.6\n#*# position_endstop = 296.2\n\
         #*# [stepper_b]\n#*# angle = 329.1\n#*# position_endstop = 298.4\n\
         #*# [stepper_c]\n#*# position_endstop = 297.9\n\
         #*# [printer]\n#*# delta_radius = 172.3\n"
    );
    let (text, model) = import(dir.path(), "--from-klipper", "printer.cfg", &config);
    let rise = rise(333.0, 172.3);
    let machine = Machine {
        towers: klipper_towers([210.6, 329.1, 90.0], 172.3),
        arm: 333.0,
        tops: [296.2 + rise, 298.4 + rise, 297.9 + rise],
        z_min: -5.0,
    };
    assert_eq!(machine.top(), 296.2 + rise);
    assert_eq!(
        model.linear().unwrap().geometry.stroke_max,
        machine.top() + 5.0
    );
    assert_eq!(
        comment_number(&text, "Bed plane (printer z = 0): z = "),
        machine.top()
    );
    assert_matches_firmware(&model, &machine, 140.0);
}

#[test]
fn marlin_example_imports_and_its_ik_matches_marlin() {
    let dir = tempfile::tempdir().unwrap();
    let (_, model) = import(
        dir.path(),
        "--from-marlin",
        "Configuration.h",
        MARLIN_EXAMPLE,
    );
    let machine = Machine {
        towers: marlin_towers([0.0; 3], 101.0),
        arm: 218.0,
        tops: [280.0 + rise(218.0, 101.0); 3],
        z_min: 0.0,
    };
    assert_eq!(model.linear().unwrap().geometry.stroke_max, machine.top());
    assert_matches_firmware(&model, &machine, 85.0);
}

/// The older Marlin form: DELTA_RADIUS from the three offsets, whose effector offset is
/// the effector radius; trims as G33 writes them (made-up values); a block comment.
#[test]
fn marlin_offsets_trims_and_comments() {
    let dir = tempfile::tempdir().unwrap();
    let config = "\
#define DELTA_SMOOTH_ROD_OFFSET 145.0 /* mm */
#define DELTA_EFFECTOR_OFFSET 19.9
#define DELTA_CARRIAGE_OFFSET 19.5
#define DELTA_RADIUS (DELTA_SMOOTH_ROD_OFFSET-(DELTA_EFFECTOR_OFFSET)-(DELTA_CARRIAGE_OFFSET))
#define DELTA_DIAGONAL_ROD 215.0
/*
#define DELTA_HEIGHT 999.0
*/
#define DELTA_HEIGHT 250.0
#define DELTA_TOWER_ANGLE_TRIM { -0.4, 0.7, 0.0 }
#define DELTA_ENDSTOP_ADJ { -1.2, 0.0, -0.3 }
#define Z_MIN_POS -2
";
    let (_, model) = import(dir.path(), "--from-marlin", "Configuration.h", config);
    let radius = 145.0 - 19.9 - 19.5;
    let machine = Machine {
        towers: marlin_towers([-0.4, 0.7, 0.0], radius),
        arm: 215.0,
        tops: [250.0 + rise(215.0, radius); 3],
        z_min: -2.0,
    };
    assert_eq!(model.linear().unwrap().geometry.effector_radius, 19.9);
    assert_eq!(model.linear().unwrap().geometry.base_radius, 145.0 - 19.5);
    assert_matches_firmware(&model, &machine, 80.0);
}

#[test]
fn reprap_example_imports_and_its_ik_matches_reprapfirmware() {
    let dir = tempfile::tempdir().unwrap();
    let (_, model) = import(dir.path(), "--from-reprap", "config.g", REPRAP_EXAMPLE);
    let machine = Machine {
        towers: reprap_towers([0.0; 3], 160.0),
        arm: 250.0,
        tops: [240.0 + rise(250.0, 160.0); 3],
        z_min: 0.0,
    };
    assert_matches_firmware(&model, &machine, 80.0);
}

/// Tower corrections, endstop corrections and a Z minimum, as auto-calibration and M208
/// write them (made-up values).
#[test]
fn reprap_corrections_and_m208() {
    let dir = tempfile::tempdir().unwrap();
    let config = "\
M665 L250 R160 B80 H240 ; geometry
M665 X0.31 Y-0.52 Z0   ; auto-calibration's tower corrections
M666 X-0.8 Y0.35 Z0.45 ; endstop corrections
M208 X-80 Y-80 Z-1.5 S1 ; minima
M208 X80 Y80 Z240 S0
";
    let (_, model) = import(dir.path(), "--from-reprap", "config.g", config);
    let rise = rise(250.0, 160.0);
    let machine = Machine {
        towers: reprap_towers([0.31, -0.52, 0.0], 160.0),
        arm: 250.0,
        tops: [240.0 + rise - 0.8, 240.0 + rise + 0.35, 240.0 + rise + 0.45],
        z_min: -1.5,
    };
    assert_eq!(
        model.linear().unwrap().geometry.stroke_max,
        machine.top() + 1.5
    );
    assert_matches_firmware(&model, &machine, 80.0);
}
