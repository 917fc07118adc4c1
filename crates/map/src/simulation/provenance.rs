//! Who set each `[control]` value (the waypoint file's table, a flag, a batch run's
//! `[vary]`, or the default), so that a refusal, a note and the report name a setting as the
//! user wrote it, and a range that depends on another setting says where that one came from.

use super::control::{flag_of, key_index, ControlSpec, SetBy};
use crate::trajectory::TrajectoryError;

impl ControlSpec {
    /// Who set `key`; `None` for a default.
    pub fn set_by(&self, key: &str) -> Option<SetBy> {
        key_index(key).and_then(|index| self.set_by[index])
    }

    /// `key` as its setter wrote it: `--kp`, `control.kp` or `vary.kp` (the bare key where
    /// no setter is known).
    pub fn name_of(&self, key: &str) -> String {
        match self.set_by(key) {
            Some(SetBy::Flag) => flag_of(key).to_string(),
            Some(SetBy::Table) => format!("control.{key}"),
            Some(SetBy::Vary) => format!("vary.{key}"),
            None => key.to_string(),
        }
    }

    /// `key`'s `value` and where it came from, for an accepted range that depends on it:
    /// "--step 0.0003 s", "control.dt_s = 0.0003 s", "0.0001 s, the default".
    pub fn describe(&self, key: &str, value: f64, unit: &str) -> String {
        match self.set_by(key) {
            Some(SetBy::Flag) => format!("{} {value} {unit}", flag_of(key)),
            Some(_) => format!("{} = {value} {unit}", self.name_of(key)),
            None => format!("{value} {unit}, the default"),
        }
    }

    /// The error that refuses `key`'s `value` (`accepted` says what would do), naming it as
    /// its setter wrote it: the flag, `origin`'s `control.KEY`, `origin`'s `vary.KEY` (origin
    /// names the batch run), or the default's flag.
    pub fn refuse(&self, origin: &str, key: &str, value: f64, accepted: &str) -> TrajectoryError {
        let bad_option = |option: String| TrajectoryError::BadOption {
            option,
            value,
            accepted: accepted.into(),
        };
        match self.set_by(key) {
            Some(SetBy::Flag) => bad_option(flag_of(key).into()),
            Some(SetBy::Table) => TrajectoryError::OutOfRange {
                origin: origin.into(),
                field: format!("control.{key}"),
                value,
                accepted: accepted.into(),
            },
            Some(SetBy::Vary) => bad_option(format!("{origin}: vary.{key}")),
            None => bad_option(format!("the default {}", flag_of(key))),
        }
    }

    /// Notes on gain settings that another setting makes moot, or that do less than their
    /// name says: a bandwidth or damping ratio given with both gains (ignored), a damping
    /// ratio given with kd alone (ignored: kp = m·ω² does not depend on it), and a bandwidth
    /// given with one gain (it sets the other alone). `origin(key)` names the file whose
    /// `[control]` table set `key`.
    pub fn gain_notes(&self, origin: &dyn Fn(&str) -> String) -> Vec<String> {
        let setting = |key: &str, value: f64, unit: &str| match self.set_by(key) {
            Some(SetBy::Table) => format!("control.{key} = {value}{unit} ({})", origin(key)),
            _ => format!("{} = {value}{unit}", self.name_of(key)),
        };
        let bandwidth = self
            .set_by("bandwidth_hz")
            .map(|_| setting("bandwidth_hz", self.bandwidth_hz, " Hz"));
        let damping = self
            .set_by("damping_ratio")
            .map(|_| setting("damping_ratio", self.damping_ratio, ""));
        let (kp, kd) = (self.name_of("kp"), self.name_of("kd"));
        let mut notes = Vec::new();
        match (self.kp.is_some(), self.kd.is_some()) {
            (true, true) => {
                for ignored in bandwidth.into_iter().chain(damping) {
                    notes.push(format!(
                        "{ignored} is ignored: kp and kd are both given ({kp}, {kd}), and the \
                         bandwidth and damping ratio only set a gain that is not given"
                    ));
                }
            }
            (true, false) => {
                if let Some(bandwidth) = bandwidth {
                    notes.push(format!(
                        "kp is given ({kp}), so {bandwidth} sets kd alone (kd = 2ζ·m·ω): the \
                         loop's natural frequency is √(kp/m), not {} Hz",
                        self.bandwidth_hz
                    ));
                }
            }
            (false, true) => {
                if let Some(bandwidth) = bandwidth {
                    notes.push(format!(
                        "kd is given ({kd}), so {bandwidth} sets kp alone (kp = m·ω²)"
                    ));
                }
                if let Some(damping) = damping {
                    notes.push(format!(
                        "{damping} is ignored: kd is given ({kd}), and kp = m·ω² does not \
                         depend on the damping ratio"
                    ));
                }
            }
            (false, false) => {}
        }
        notes
    }
}
