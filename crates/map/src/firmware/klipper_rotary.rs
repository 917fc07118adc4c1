//! Klipper's `printer.cfg` of a rotary delta, `[printer] kinematics: rotary_delta`, as
//! klippy/kinematics/rotary_delta.py reads it: `shoulder_radius`, `shoulder_height` and
//! `minimum_z_position` (default 0) in `[printer]`; in `[stepper_a|b|c]` `upper_arm_length`,
//! `lower_arm_length` and `position_endstop` (B and C default to A's) and `angle` (defaults
//! 30°, 150°, 270°). The conversion (DESIGN §11.1): shoulder_radius = R − r, a tower's angle
//! is its azimuth, z = shoulder_height − z_klipper (the shoulder plane is z = 0, the bed at
//! z = shoulder_height), and the arm angle q = −Klipper's.
//!
//! Klipper gives no effector radius and no joint limits. The effector radius is
//! [`DEFAULT_EFFECTOR_RADIUS_MM`] (only R − r enters the kinematics); the joint range is
//! derived: from the homing angle (the arms on their endstops, the nozzle on the axis at
//! position_endstop) to the largest arm angle Klipper's own move bound asks for (its faces
//! sampled every [`BOUND_SAMPLE_MM`] mm), each taken half a degree outward and rounded
//! outward to a whole degree, so that the robot file holds Klipper's bound and a map of it
//! tests reach and assembly. Klipper's example gives the `klipper-rotary-delta` preset's
//! −45° … 102°.

use deltaspace_model::{
    rotary_leg_root, KlipperRotaryConfig, Point, RotaryArchitecture, RotaryGeometry, RotaryModel,
    MAX_LENGTH_MM,
};

use super::printer::{differing, missing_keys, Firmware, DEFAULT_EFFECTOR_RADIUS_MM};
use super::written::{distinct_towers, Range, Written};
use crate::Error;

const TOWERS: [&str; 3] = ["stepper_a", "stepper_b", "stepper_c"];
const DEFAULT_ANGLES_DEG: [f64; 3] = [30.0, 150.0, 270.0];

/// The spacing of the points of Klipper's bound the joint range is derived from, mm.
pub const BOUND_SAMPLE_MM: f64 = 0.5;

/// A rotary-delta printer as its Klipper configuration describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct PrinterRotary {
    pub origin: String,
    pub config: KlipperRotaryConfig,
    /// Facts of the conversion a reader of the robot file should know, one line each.
    pub notes: Vec<String>,
}

/// A number of the parsed printer.cfg by section and key, `None` where absent (klipper.rs).
pub(super) type Value<'a> = dyn Fn(&str, &str) -> Result<Option<f64>, Error> + 'a;

/// A key of the parsed printer.cfg as written, or its default (the number given) where
/// absent (klipper.rs).
pub(super) type Shown<'a> = dyn Fn(&str, &str, f64) -> Written + 'a;

/// Reads a rotary delta through `value` of a parsed printer.cfg (klipper.rs), `shown` naming
/// its keys in refusals.
pub(super) fn parse(
    value: &Value,
    shown: &Shown,
    includes: bool,
    origin: &str,
) -> Result<PrinterRotary, Error> {
    let shoulder_radius = value("printer", "shoulder_radius")?;
    let shoulder_height = value("printer", "shoulder_height")?;
    let upper = value(TOWERS[0], "upper_arm_length")?;
    let lower = value(TOWERS[0], "lower_arm_length")?;
    let endstop = value(TOWERS[0], "position_endstop")?;
    let mut missing = Vec::new();
    for (present, key) in [
        (shoulder_radius.is_some(), "[printer] shoulder_radius"),
        (shoulder_height.is_some(), "[printer] shoulder_height"),
        (upper.is_some(), "[stepper_a] upper_arm_length"),
        (lower.is_some(), "[stepper_a] lower_arm_length"),
        (endstop.is_some(), "[stepper_a] position_endstop"),
    ] {
        if !present {
            missing.push(key);
        }
    }
    let (Some(shoulder_radius), Some(shoulder_height), Some(upper), Some(lower), Some(endstop)) =
        (shoulder_radius, shoulder_height, upper, lower, endstop)
    else {
        let hint = if includes {
            " ([include] files are not followed: pass the file that holds these)"
        } else {
            ""
        };
        return Err(missing_keys(Firmware::Klipper, origin, &missing, hint));
    };
    let mut uppers = [upper; 3];
    let mut lowers = [lower; 3];
    let mut endstops = [endstop; 3];
    let mut angles = DEFAULT_ANGLES_DEG;
    for (tower, section) in TOWERS.iter().enumerate() {
        if tower > 0 {
            uppers[tower] = value(section, "upper_arm_length")?.unwrap_or(upper);
            lowers[tower] = value(section, "lower_arm_length")?.unwrap_or(lower);
            endstops[tower] = value(section, "position_endstop")?.unwrap_or(endstop);
        }
        angles[tower] = value(section, "angle")?.unwrap_or(DEFAULT_ANGLES_DEG[tower]);
    }
    let one_value = "deltaspace models one value for all three arms";
    for (field, values) in [
        ("[stepper_a|b|c] upper_arm_length", uppers),
        ("[stepper_a|b|c] lower_arm_length", lowers),
        ("[stepper_a|b|c] position_endstop", endstops),
    ] {
        if values.iter().any(|&v| v != values[0]) {
            return Err(differing(origin, field, &values, one_value));
        }
    }
    let max = MAX_LENGTH_MM;
    let length = Range::above(0.0, max, "mm");
    let effector = DEFAULT_EFFECTOR_RADIUS_MM;
    shown("printer", "shoulder_radius", shoulder_radius).check(
        origin,
        shoulder_radius,
        Range::above(0.0, max - effector, "mm"),
        "a shoulder radius",
        &format!(
            "the base radius, shoulder_radius + the effector radius {effector} mm, within \
             {max:e} mm"
        ),
    )?;
    for (section, key, number) in [
        ("printer", "shoulder_height", shoulder_height),
        (TOWERS[0], "upper_arm_length", upper),
        (TOWERS[0], "lower_arm_length", lower),
    ] {
        shown(section, key, number).check(origin, number, length, "a length", "")?;
    }
    let angle = Range::closed(-720.0, 720.0, "degrees");
    let angle_keys: [Written; 3] =
        std::array::from_fn(|tower| shown(TOWERS[tower], "angle", DEFAULT_ANGLES_DEG[tower]));
    for (tower, written) in angle_keys.iter().enumerate() {
        written.check(origin, angles[tower], angle, "an angle", "")?;
    }
    distinct_towers(origin, &angles, &angle_keys, angle)?;
    let minimum_z = value("printer", "minimum_z_position")?.unwrap_or(0.0);
    shown("printer", "minimum_z_position", 0.0).check(
        origin,
        minimum_z,
        Range::closed(-max, max, "mm"),
        "a height",
        "",
    )?;
    let config = KlipperRotaryConfig {
        shoulder_radius,
        shoulder_height,
        upper_arm_length: upper,
        lower_arm_length: lower,
        angles_deg: angles,
        position_endstop: endstop,
        minimum_z_position: minimum_z,
    };
    let mut notes = vec![format!(
        "Klipper: shoulder_radius = {shoulder_radius}, shoulder_height = {shoulder_height}, upper_arm_length = {upper}, lower_arm_length = {lower}, position_endstop = {endstop}, angle = {angles:?}."
    )];
    if includes {
        notes.push("[include] files were not followed.".into());
    }
    let printer = PrinterRotary {
        origin: origin.to_string(),
        config,
        notes,
    };
    printer.to_geometry()?;
    Ok(printer)
}

impl PrinterRotary {
    /// The bed plane's z in the deltaspace frame, mm: the shoulders' height above it.
    pub fn bed_z_mm(&self) -> f64 {
        self.config.shoulder_height
    }

    /// The homing pose's arm angle, degrees in our sense (down positive).
    pub fn home_q_deg(&self) -> f64 {
        -self.config.endstop_angle().to_degrees()
    }

    /// The deltaspace robot (see the module's documentation), validated.
    pub fn to_geometry(&self) -> Result<RotaryGeometry, Error> {
        let c = &self.config;
        let bad = |field: &str, value: f64, accepted: &str| {
            Error::input(
                &self.origin,
                format!("{field} = {value}: accepted {accepted}"),
            )
        };
        let home = self.home_q_deg();
        if !home.is_finite() {
            return Err(bad(
                "[stepper_a] position_endstop",
                c.position_endstop,
                "a height the arms reach with the nozzle on the axis",
            ));
        }
        let effector_radius = DEFAULT_EFFECTOR_RADIUS_MM;
        let geometry = |joint_min_deg: f64, joint_max_deg: f64| RotaryGeometry {
            name: String::new(),
            architecture: RotaryArchitecture::RotaryDelta,
            base_radius: c.shoulder_radius + effector_radius,
            effector_radius,
            upper_arm_length: c.upper_arm_length,
            rod_length: c.lower_arm_length,
            azimuths_deg: c.angles_deg,
            joint_min_deg,
            joint_max_deg,
            ball_joint_cone_deg: None,
            rod_pair_spacing: None,
            masses: None,
            actuators: None,
        };
        // `parse` refuses the file's out-of-range values by their keys; what is left (a
        // robot that does not assemble) is named by the file.
        let refused = |err: deltaspace_model::GeometryError| {
            Error::input(
                &self.origin,
                format!("the robot this file describes: {err}"),
            )
        };
        // A range about the homing angle only, for the legs' roots over Klipper's bound.
        let probe = RotaryModel::new(&geometry(home - 0.5, home + 0.5)).map_err(refused)?;
        let deepest = self.deepest_angle_deg(&probe);
        let (joint_min, joint_max) = ((home - 0.5).floor(), (deepest + 0.5).ceil().min(180.0));
        let robot = geometry(joint_min.max(-179.0), joint_max);
        robot.validate().map_err(refused)?;
        RotaryModel::new(&robot).map_err(refused)?;
        Ok(robot)
    }

    /// The largest arm angle (degrees, down positive) any leg takes at a point of Klipper's
    /// move bound that it reaches: the bound's faces (the cylinder's wall and bottom, the
    /// taper's cone), where a leg's largest angle lies, every [`BOUND_SAMPLE_MM`].
    fn deepest_angle_deg(&self, model: &RotaryModel) -> f64 {
        let claim = self.config.claim();
        let (top, bottom) = claim.z_extent();
        let mut deepest = self.home_q_deg();
        let mut visit = |p: Point| {
            for leg in 0..3 {
                let root = rotary_leg_root(model, leg, p);
                if root.discriminant >= 0.0 {
                    deepest = deepest.max(root.q.to_degrees());
                }
            }
        };
        // A circle of `radius` at depth `z`, a point every BOUND_SAMPLE_MM.
        let mut ring = |radius: f64, z: f64| {
            let around =
                ((std::f64::consts::TAU * radius / BOUND_SAMPLE_MM).ceil() as usize).max(8);
            for i in 0..around {
                let azimuth = std::f64::consts::TAU * i as f64 / around as f64;
                visit(Point::new(
                    radius * azimuth.cos(),
                    radius * azimuth.sin(),
                    z,
                ));
            }
        };
        // The wall and the taper, layer by layer.
        let layers = ((bottom - top) / BOUND_SAMPLE_MM).ceil() as usize;
        for k in 0..=layers {
            let z = (top + k as f64 * BOUND_SAMPLE_MM).min(bottom);
            if let Some(radius) = claim.radius_at(z) {
                ring(radius, z);
            }
        }
        // The bed: the bottom face, ring by ring.
        let rings = (claim.radius_mm / BOUND_SAMPLE_MM).ceil() as usize;
        for k in 0..rings {
            ring(k as f64 * BOUND_SAMPLE_MM, bottom);
        }
        deepest
    }

    /// The robot file `deltaspace robots --from-klipper` prints: comments that state the
    /// conversion, what was derived and the bed plane's z, then the robot's TOML.
    pub fn robot_file(&self) -> Result<String, Error> {
        let geometry = self.to_geometry()?;
        let c = &self.config;
        Ok(format!(
            "# deltaspace robot file, imported from {} (Klipper's rotary_delta): lengths in mm, angles in degrees, z down from the shoulder plane.\n\
             # Frame: the shoulder axes lie in z = 0; a printer point (x, y, z up from the bed) is (x, y, {} - z) here; a tower's angle is its azimuth; the arm angle q = -Klipper's (Klipper counts it upward).\n\
             # base_radius - effector_radius = shoulder_radius = {}; effector_radius = {} mm is a default (Klipper gives none; only the difference enters the kinematics).\n\
             # Joint range (derived; Klipper sets none): from the homing angle q = {:.3} deg (the nozzle on the axis at position_endstop = {} mm) to the largest angle Klipper's move bound asks for, each rounded outward.\n\
             # Bed plane: z = {} mm (the shoulders' height above the bed).\n{}",
            self.origin,
            c.shoulder_height,
            c.shoulder_radius,
            geometry.effector_radius,
            self.home_q_deg(),
            c.position_endstop,
            self.bed_z_mm(),
            geometry.to_toml()
        ))
    }
}
