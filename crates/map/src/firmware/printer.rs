//! The printer a firmware file describes (printer frame, z up from the bed) and its
//! conversion to a deltaspace robot (see the parent module's documentation), with the
//! helpers the three readers share.

use deltaspace_model::{LinearGeometry, MAX_LENGTH_MM};

use super::written::{distinct_towers, DeltaKeys, Range};
use crate::Error;

/// The effector pivot radius used where a firmware file does not give one, mm: a Kossel-size
/// effector. It changes drawings only (the kinematics read R_b − r_e).
pub const DEFAULT_EFFECTOR_RADIUS_MM: f64 = 20.0;

/// The firmwares whose configurations deltaspace reads and writes values for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Firmware {
    Klipper,
    Marlin,
    Reprap,
}

impl Firmware {
    /// Every firmware, in the order the command line lists them.
    pub const ALL: [Firmware; 3] = [Firmware::Klipper, Firmware::Marlin, Firmware::Reprap];

    /// The name the command line takes: klipper, marlin, reprap.
    pub fn name(self) -> &'static str {
        match self {
            Firmware::Klipper => "klipper",
            Firmware::Marlin => "marlin",
            Firmware::Reprap => "reprap",
        }
    }

    /// The firmware's name and its configuration file, in words.
    pub fn describe(self) -> &'static str {
        match self {
            Firmware::Klipper => "Klipper config (printer.cfg)",
            Firmware::Marlin => "Marlin Configuration.h",
            Firmware::Reprap => "RepRapFirmware config.g",
        }
    }

    /// The firmware a command-line name gives.
    pub fn from_name(name: &str) -> Option<Firmware> {
        Firmware::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// A linear delta as a firmware describes it, in the printer frame (z up from the bed, mm,
/// degrees). Towers in the firmware's order (A, B, C = X, Y, Z): legs 1, 2, 3.
#[derive(Debug, Clone, PartialEq)]
pub struct PrinterDelta {
    pub firmware: Firmware,
    /// Where the text came from (a path), for messages and the robot file's comments.
    pub origin: String,
    /// L, mm.
    pub rod_length: f64,
    /// R = R_b − r_e, mm.
    pub delta_radius: f64,
    /// r_e where the file gives it, mm.
    pub effector_radius: Option<f64>,
    /// θ of towers A, B, C in the printer frame, degrees about +z (up), 0° = +x.
    pub tower_angles_deg: [f64; 3],
    /// The carriage pivot height of each tower at its top endstop, mm above the bed.
    pub carriage_top_mm: [f64; 3],
    /// The lowest nozzle height the firmware allows, mm.
    pub z_min_mm: f64,
    /// The firmware's own printable radius, where it has one, mm.
    pub print_radius_mm: Option<f64>,
    /// Facts of the conversion a reader of the robot file should know, one line each.
    pub notes: Vec<String>,
    /// The file's numbers these fields are made of, as written, for its refusals.
    pub(crate) written: Box<DeltaKeys>,
}

impl PrinterDelta {
    /// h_top: the base plane's height above the bed, the lowest tower top, mm.
    pub fn top_mm(&self) -> f64 {
        self.carriage_top_mm
            .into_iter()
            .fold(f64::INFINITY, f64::min)
    }

    /// The bed plane's z in the deltaspace frame (z down from the base plane), mm.
    pub fn bed_z_mm(&self) -> f64 {
        self.top_mm()
    }

    /// The effector radius the robot file takes, mm.
    pub fn effector_radius_mm(&self) -> f64 {
        self.effector_radius.unwrap_or(DEFAULT_EFFECTOR_RADIUS_MM)
    }

    /// The printer point (x, y, z up from the bed) in the deltaspace frame, mm.
    pub fn to_deltaspace(&self, printer: [f64; 3]) -> [f64; 3] {
        [printer[0], -printer[1], self.top_mm() - printer[2]]
    }

    /// Every quantity within what a robot file holds, each refusal naming the file's key and
    /// value as written (`Written`), then the robot itself (a last guard, with the file named).
    pub(super) fn check(&self) -> Result<(), Error> {
        let (origin, keys) = (self.origin.as_str(), &self.written);
        let max = MAX_LENGTH_MM;
        let length = Range::above(0.0, max, "mm");
        if let (Some(radius), Some(written)) = (self.effector_radius, &keys.effector) {
            written.check(origin, radius, length, "an effector radius", "")?;
        }
        let effector = self.effector_radius_mm();
        keys.radius.check(
            origin,
            self.delta_radius,
            Range::above(0.0, max - effector, "mm"),
            "a delta radius",
            &format!(
                "the base radius, delta radius + effector radius {effector} mm, within {max:e} mm"
            ),
        )?;
        keys.rod
            .check(origin, self.rod_length, length, "a rod length", "")?;
        keys.rod.check(
            origin,
            self.rod_length,
            Range::above(self.delta_radius, max, "mm"),
            "a rod length",
            &format!(
                "longer than the delta radius {} mm ({}), else a centred effector cannot hang \
                 below the carriages",
                self.delta_radius, keys.radius.key
            ),
        )?;
        let angle = Range::closed(-720.0, 720.0, "degrees");
        for (tower, written) in keys.angles.iter().enumerate() {
            written.check(
                origin,
                self.tower_angles_deg[tower],
                angle,
                "an angle",
                "a tower angle in [-720, 720] degrees",
            )?;
        }
        distinct_towers(origin, &self.tower_angles_deg, &keys.angles, angle)?;
        let height = Range::closed(-max, max, "mm");
        let top_range = format!("a carriage top in [-{max:e}, {max:e}] mm above the bed");
        keys.z_min
            .check(origin, self.z_min_mm, height, "a height", "")?;
        if let Some((written, top)) = &keys.height {
            written.check(origin, *top, height, "a height", &top_range)?;
        }
        // Every tower's top, not only the lowest (h_top): the header prints them all.
        for (tower, written) in keys.tops.iter().enumerate() {
            written.check(
                origin,
                self.carriage_top_mm[tower],
                height,
                "a value",
                &top_range,
            )?;
        }
        // The stroke, the lowest top less z_min, in (0, max]: the file's z_min is named where
        // it writes one, else the lowest tower's top.
        let lowest = (0..3)
            .min_by(|&a, &b| self.carriage_top_mm[a].total_cmp(&self.carriage_top_mm[b]))
            .unwrap_or(0);
        let (top, top_key) = (self.top_mm(), &keys.tops[lowest]);
        let stroke = format!("the carriages' stroke in (0, {max:e}] mm");
        if keys.z_min.default {
            top_key.check(
                origin,
                top,
                Range::above(self.z_min_mm, self.z_min_mm + max, "mm"),
                "a value",
                &format!(
                    "{stroke}: the lowest carriage top above the lowest nozzle height ({})",
                    keys.z_min.shown
                ),
            )?;
        } else if !(top > self.z_min_mm && top - self.z_min_mm <= max) {
            let accepted = Range {
                high_open: true,
                ..Range::closed(top - max, top, "mm")
            };
            return Err(keys.z_min.refused(
                origin,
                &accepted,
                "a height",
                &format!(
                    "{stroke}: below the lowest carriage top {top} mm ({}; {})",
                    top_key.shown, top_key.offset_why
                ),
            ));
        }
        if let (Some(radius), Some(written)) = (self.print_radius_mm, &keys.print_radius) {
            written.check(origin, radius, length, "a printable radius", "")?;
        }
        self.to_geometry().map(drop)
    }

    /// The deltaspace robot: vertical rails, azimuths −θ, the base plane at the lowest tower
    /// top and the stroke [0, h_top − z_min] (see the module's documentation).
    pub fn to_geometry(&self) -> Result<LinearGeometry, Error> {
        let effector_radius = self.effector_radius_mm();
        let geometry = LinearGeometry {
            name: String::new(),
            architecture: Default::default(),
            base_radius: self.delta_radius + effector_radius,
            effector_radius,
            rod_length: self.rod_length,
            rail_angle_deg: 90.0,
            azimuths_deg: self
                .tower_angles_deg
                .map(|theta| (-theta).rem_euclid(360.0)),
            stroke_min: 0.0,
            stroke_max: self.top_mm() - self.z_min_mm,
            ball_joint_cone_deg: None,
            rod_pair_spacing: None,
            masses: None,
            actuators: None,
        };
        // `check` refuses, by the file's keys, every value this refuses: the file is named
        // should a case slip through.
        geometry.validate().map_err(|err| {
            Error::input(
                &self.origin,
                format!("the robot this file describes: {err}"),
            )
        })?;
        Ok(geometry)
    }

    /// The robot file `deltaspace robots --from-*` prints: leading `#` comments that state
    /// the conversion and the bed plane's z, then [`LinearGeometry::to_toml`].
    pub fn robot_file(&self) -> Result<String, Error> {
        let geometry = self.to_geometry()?;
        let tops = self.carriage_top_mm.map(|h| format!("{h}")).join(", ");
        let bed_z = self.bed_z_mm();
        let mut text = format!(
            "# deltaspace robot file, imported from {} (a {}): lengths in mm, angles in degrees, z down from the base plane.\n\
             # Frame: a printer point (x, y, z up from the bed) is (x, -y, h_top - z) here (a 180° turn about x), so a tower at angle θ in the printer has azimuth -θ here (towers A, B, C at {:?}° are legs 1, 2, 3).\n\
             # Base plane (s = 0): the carriage pivots at the top endstop, h_top = {} mm above the bed (the lowest of the towers' tops {tops} mm: conservative where they differ).\n\
             # Stroke: vertical rails (rail_angle_deg = 90, s down); a carriage stays above the nozzle and the nozzle at or above z_min = {} mm, so s in [0, h_top - z_min] = [0, {}] mm.\n\
             # effector_radius = {} mm{}; base_radius = delta_radius {} + effector_radius (only their difference enters the kinematics).\n",
            self.origin,
            self.firmware.describe(),
            self.tower_angles_deg,
            self.top_mm(),
            self.z_min_mm,
            geometry.stroke_max,
            geometry.effector_radius,
            match self.effector_radius {
                Some(_) => " (from the file)",
                None => " (a default: the firmware gives only delta_radius = R_b - r_e)",
            },
            self.delta_radius,
        );
        if let Some(radius) = self.print_radius_mm {
            text.push_str(&format!(
                "# The firmware's own printable radius: {radius} mm.\n"
            ));
        }
        for note in &self.notes {
            text.push_str(&format!("# {note}\n"));
        }
        text.push_str(&format!(
            "# Bed plane (printer z = 0): z = {bed_z} mm in this frame; use it as `deltaspace map --robot FILE --firmware {} --bed-z {bed_z}`.\n",
            self.firmware.name()
        ));
        text.push_str(&geometry.to_toml());
        Ok(text)
    }
}

/// The error for a file that lacks the keys in `missing` (each as the file spells it).
pub(super) fn missing_keys(
    firmware: Firmware,
    origin: &str,
    missing: &[&str],
    hint: &str,
) -> Error {
    Error::input(
        origin,
        format!(
            "this {} does not define the delta geometry: missing {}{hint}",
            firmware.describe(),
            missing.join(", ")
        ),
    )
}

/// The error for a rotary delta's config, which the import does not read.
pub(super) fn rotary_refused(firmware: Firmware, origin: &str, what: &str) -> Error {
    Error::input(
        origin,
        format!(
            "{what}: this {} describes a rotary delta; `robots --from-*` does not support \
             rotary delta configs (it reads kinematics: delta). Start a rotary robot file from \
             `deltaspace robots klipper-rotary-delta` (DESIGN §7's keys; its comments give \
             Klipper's conversion)",
            firmware.describe()
        ),
    )
}

/// The error for per-tower values that differ where deltaspace has one value for all three.
pub(super) fn differing(origin: &str, field: &str, values: &[f64], why: &str) -> Error {
    Error::input(
        origin,
        format!("{field} differs between the towers ({values:?}): {why}"),
    )
}

/// A number as a firmware file writes it: `297.05`, `-1`, `218.0f`, `(85.0)`.
pub(super) fn number(text: &str) -> Option<f64> {
    let mut text = text.trim();
    while let Some(inner) = text.strip_prefix('(').and_then(|t| t.strip_suffix(')')) {
        text = inner.trim();
    }
    let text = text.strip_suffix(['f', 'F']).unwrap_or(text);
    text.parse::<f64>().ok().filter(|value| value.is_finite())
}

/// √(L² − R²): the carriage's height above a centred nozzle, mm.
pub(super) fn centred_rise(rod_length: f64, delta_radius: f64) -> f64 {
    (rod_length * rod_length - delta_radius * delta_radius).sqrt()
}
