//! Every way a rotary robot file or IK/FK input can be refused: each message names the
//! field (or leg), the value and the accepted range, and nothing panics. The checker of
//! messages is itself shown to refuse a message that lacks the value.

use deltaspace_model::{
    rotary_fk_deg, rotary_ik, GeometryError, Point, RotaryActuators, RotaryFkError, RotaryGeometry,
    RotaryIkFailure, RotaryMasses, RotaryModel,
};

mod rotary_common;
use rotary_common::example;

fn with(edit: impl FnOnce(&mut RotaryGeometry)) -> RotaryGeometry {
    let mut geometry = example();
    edit(&mut geometry);
    geometry
}

/// Whether `message` names every one of `parts`.
fn names_all(message: &str, parts: &[&str]) -> bool {
    parts.iter().all(|part| message.contains(part))
}

/// The geometry is refused by `validate` and `RotaryModel::new` alike, with a message that
/// names `field`, `value` and `accepted`.
fn assert_refused(geometry: &RotaryGeometry, field: &str, value: f64, accepted: &str) {
    let err = geometry.validate().expect_err("invalid geometry");
    let model_err = RotaryModel::new(geometry).expect_err("invalid geometry");
    assert_eq!(err.to_string(), model_err.to_string());
    match &err {
        GeometryError::OutOfRange {
            field: found,
            value: found_value,
            accepted: found_accepted,
        } => {
            assert_eq!(found, field);
            assert!(found_value == &value || (found_value.is_nan() && value.is_nan()));
            assert!(found_accepted.contains(accepted), "{found_accepted:?}");
        }
        other => panic!("{field} = {value}: {other:?}"),
    }
    let message = err.to_string();
    assert!(
        names_all(&message, &[field, &value.to_string(), accepted]),
        "{message:?}"
    );
}

#[test]
fn the_message_checker_can_fail() {
    let message = "rod_length = 0 is out of range: accepted a length in (0, 1e6] mm";
    assert!(names_all(message, &["rod_length", "0", "(0, 1e6] mm"]));
    assert!(!names_all(message, &["rod_length", "-3"]));
    assert!(!names_all(message, &["upper_arm_length", "0"]));
}

/// One of a geometry's lengths, to be overwritten.
type LengthField = fn(&mut RotaryGeometry) -> &mut f64;

#[test]
fn lengths_must_be_positive_and_finite() {
    let fields: [(&str, LengthField); 4] = [
        ("base_radius", |g| &mut g.base_radius),
        ("effector_radius", |g| &mut g.effector_radius),
        ("upper_arm_length", |g| &mut g.upper_arm_length),
        ("rod_length", |g| &mut g.rod_length),
    ];
    for (field, slot) in fields {
        for value in [0.0, -1.0, -0.0, f64::NAN, f64::INFINITY, 2e6] {
            let geometry = with(|g| *slot(g) = value);
            assert_refused(&geometry, field, value, "a length in (0, 1e6] mm");
        }
    }
}

#[test]
fn joint_limits_lie_in_minus_180_to_180_and_min_below_max() {
    let accepted = "an angle in (−180, 180] degrees";
    for value in [-180.0, -180.5, 180.5, 400.0, f64::NAN, f64::NEG_INFINITY] {
        assert_refused(
            &with(|g| g.joint_min_deg = value),
            "joint_min_deg",
            value,
            accepted,
        );
        assert_refused(
            &with(|g| g.joint_max_deg = value),
            "joint_max_deg",
            value,
            accepted,
        );
    }
    // 180 itself is inside; −179.9 too.
    let widest = with(|g| (g.joint_min_deg, g.joint_max_deg) = (-179.9, 180.0));
    assert!(widest.validate().is_ok());
    for (min, max) in [(30.0, 30.0), (60.0, -10.0)] {
        let geometry = with(|g| (g.joint_min_deg, g.joint_max_deg) = (min, max));
        let range = format!("(joint_min_deg = {min}, 180] degrees");
        assert_refused(&geometry, "joint_max_deg", max, &range);
    }
}

#[test]
fn azimuths_cones_spacings_and_masses_are_checked() {
    let geometry = with(|g| g.azimuths_deg = [90.0, 210.0, 450.0]);
    let err = geometry
        .validate()
        .expect_err("legs 1 and 3 coincide")
        .to_string();
    assert!(names_all(&err, &["leg 1", "leg 3", "90", "450"]), "{err}");
    let azimuth = with(|g| g.azimuths_deg[1] = f64::NAN);
    assert_refused(&azimuth, "azimuths_deg[1]", f64::NAN, "[−720, 720] degrees");
    for cone in [0.0, -5.0, 180.5, f64::NAN] {
        let geometry = with(|g| g.ball_joint_cone_deg = Some(cone));
        assert_refused(&geometry, "ball_joint_cone_deg", cone, "(0, 180] degrees");
    }
    assert!(with(|g| g.ball_joint_cone_deg = Some(180.0))
        .validate()
        .is_ok());
    let spacing = with(|g| g.rod_pair_spacing = Some(-1.0));
    assert_refused(&spacing, "rod_pair_spacing", -1.0, "[0, 1e6] mm");
    let masses = RotaryMasses {
        arm_kg: 0.3,
        arm_com_mm: 60.0,
        arm_inertia_kgm2: 1e-3,
        rotor_inertia_kgm2: 0.0,
        rod_kg: 0.02,
        platform_kg: 0.1,
        payload_kg: 0.0,
    };
    assert!(with(|g| g.masses = Some(masses)).validate().is_ok());
    let heavy = with(|g| {
        g.masses = Some(RotaryMasses {
            arm_kg: -1.0,
            ..masses
        })
    });
    assert_refused(&heavy, "masses.arm_kg", -1.0, "[0, 1e4] kg");
    let inertia = with(|g| {
        g.masses = Some(RotaryMasses {
            arm_inertia_kgm2: f64::NAN,
            ..masses
        })
    });
    assert_refused(&inertia, "masses.arm_inertia_kgm2", f64::NAN, "kg·m²");
    let torque = RotaryActuators {
        torque_max_nm: Some(0.0),
        ..RotaryActuators::default()
    };
    let torque = with(|g| g.actuators = Some(torque));
    assert_refused(&torque, "actuators.torque_max_nm", 0.0, "(0, 1e9] N·m");
}

#[test]
fn a_robot_that_cannot_assemble_at_home_names_rod_length() {
    let geometry = with(|g| g.rod_length = 50.0);
    let err = RotaryModel::new(&geometry)
        .expect_err("rods too short")
        .to_string();
    assert!(
        names_all(&err, &["rod_length = 50", "mid-range (20°)", "do not meet"]),
        "{err}"
    );
}

#[test]
fn robot_files_round_trip_and_refuse_what_they_cannot_read() {
    let geometry = with(|g| g.ball_joint_cone_deg = Some(40.0));
    let text = geometry.to_toml();
    assert!(text.contains("architecture = \"rotary-delta\""), "{text}");
    assert_eq!(
        RotaryGeometry::from_toml_str(&text, "t.toml").unwrap(),
        geometry
    );
    let parse = |text: &str| {
        RotaryGeometry::from_toml_str(text, "t.toml")
            .unwrap_err()
            .to_string()
    };
    let linear = text.replace("rotary-delta", "linear-delta");
    assert!(
        parse(&linear).contains("linear-delta"),
        "{}",
        parse(&linear)
    );
    let unknown = format!("{text}\nrail_angle_deg = 45\n");
    assert!(
        parse(&unknown).contains("rail_angle_deg"),
        "{}",
        parse(&unknown)
    );
    let missing: String = text
        .lines()
        .filter(|line| !line.starts_with("upper_arm_length"))
        .map(|line| format!("{line}\n"))
        .collect();
    assert!(
        parse(&missing).contains("upper_arm_length"),
        "{}",
        parse(&missing)
    );
    let two = text.replace(
        "azimuths_deg = [90.0, 210.0, 330.0]",
        "azimuths_deg = [90.0, 210.0]",
    );
    assert!(
        parse(&two).contains("azimuths_deg holds 2 value(s)"),
        "{}",
        parse(&two)
    );
    let zero = text.replace("rod_length = 320.0", "rod_length = 0.0");
    assert!(
        names_all(&parse(&zero), &["rod_length = 0", "(0, 1e6] mm"]),
        "{}",
        parse(&zero)
    );
}

#[test]
fn ik_and_fk_refuse_bad_input_without_panicking() {
    let model = RotaryModel::new(&example()).expect("valid");
    for p in [
        Point::new(f64::NAN, 0.0, 200.0),
        Point::new(0.0, f64::INFINITY, 200.0),
        Point::new(0.0, 0.0, 2e6),
    ] {
        let err = rotary_ik(&model, p).expect_err("out of range");
        assert_eq!(err.leg, 0);
        assert!(matches!(
            err.failure,
            RotaryIkFailure::PointOutOfRange { .. }
        ));
        assert!(err.to_string().contains("1e6 mm"), "{err}");
    }
    let err = rotary_ik(&model, Point::new(0.0, 0.0, 5000.0)).expect_err("too far");
    assert!(
        names_all(&err.to_string(), &["leg 1", "no real solution"]),
        "{err}"
    );
    let err = rotary_fk_deg(&model, [20.0, f64::NAN, 20.0]).expect_err("NaN");
    assert!(
        matches!(err, RotaryFkError::NotFinite { leg: 2, .. }),
        "{err}"
    );
    let err = rotary_fk_deg(&model, [20.0, 20.0, 101.0]).expect_err("past joint_max_deg");
    assert!(
        names_all(&err.to_string(), &["q3", "101", "[-60, 100]"]),
        "{err}"
    );
    // The angle as given, not converted to radians and back (1000000000.0000001°).
    let err = rotary_fk_deg(&model, [1e9, 0.0, 0.0]).expect_err("past joint_max_deg");
    assert!(
        err.to_string().contains("q1 = 1000000000° is outside"),
        "{err}"
    );
    let err = rotary_fk_deg(&model, [0.0, -123.456789, 0.0]).expect_err("past joint_min_deg");
    assert!(
        err.to_string().contains("q2 = -123.456789° is outside"),
        "{err}"
    );
}
