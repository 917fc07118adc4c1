//! The stability bound of the closed loop (DESIGN §9): RK4 with feedback held over the
//! control period is refused where the loop's fastest rate times the period exceeds
//! [`MAX_RATE_STEP`], naming the setting that made it so and what would do.

use super::control::{ControlSpec, GainUnits, DT_RANGE};
use crate::trajectory::TrajectoryError;

/// RK4 is stable for h·|λ| up to about 2.8 on the real and imaginary axes; a closed loop
/// whose fastest rate times the step (or the control period) exceeds this is refused.
pub const MAX_RATE_STEP: f64 = 2.0;

/// The closed loop's gains on the plant's lightest joint, for the stability bound.
pub(super) struct Stiffness {
    pub(super) kp: f64,
    pub(super) kd: f64,
    pub(super) kp_given: bool,
    pub(super) kd_given: bool,
    /// The plant's lightest joint-space mass at the start.
    pub(super) plant_mass: f64,
}

impl Stiffness {
    /// √(kp/m), the undamped rate.
    fn kp_rate(&self) -> f64 {
        (self.kp / self.plant_mass).sqrt()
    }

    /// kd/m, the damped rate where the damping dominates.
    fn kd_rate(&self) -> f64 {
        self.kd / self.plant_mass
    }

    /// The loop's fastest rate, /s.
    pub(super) fn rate(&self) -> f64 {
        self.kp_rate().max(self.kd_rate())
    }

    /// Why gains too stiff for the control period (the step where it is one step) are
    /// refused, naming the setting the user gave: an offending gain, else the bandwidth that
    /// set one, else the step or period, else the default bandwidth; and what would do.
    pub(super) fn refusal(
        &self,
        spec: &ControlSpec,
        origin: &str,
        units: GainUnits,
    ) -> TrajectoryError {
        let (interval_key, article, what, interval_flags) =
            if spec.control_period_s.is_some() && spec.steps_per_control() > 1 {
                (
                    "control_period_s",
                    "a",
                    "control period",
                    "--control-period or control.control_period_s",
                )
            } else {
                ("dt_s", "an", "integration step", "--step or control.dt_s")
            };
        let interval = match interval_key {
            "dt_s" => spec.dt_s,
            _ => spec.control_period_s.unwrap_or(spec.dt_s).max(spec.dt_s),
        };
        let limit = MAX_RATE_STEP / interval;
        let kp_off = self.kp_rate() > limit;
        let kd_off = self.kd_rate() > limit;
        // What would do: each given gain that is too stiff below its bound, and the
        // bandwidth (whose gains' rates are proportional to it) below its own.
        let mut gain_remedies = Vec::new();
        if kp_off && self.kp_given {
            let bound = round_sig(self.plant_mass * limit * limit);
            gain_remedies.push(format!("kp <= {bound} {}", units.kp));
        }
        if kd_off && self.kd_given {
            let bound = round_sig(self.plant_mass * limit);
            gain_remedies.push(format!("kd <= {bound} {}", units.kd));
        }
        let mut bandwidth_rate = 0.0_f64;
        if kp_off && !self.kp_given {
            bandwidth_rate = bandwidth_rate.max(self.kp_rate());
        }
        if kd_off && !self.kd_given {
            bandwidth_rate = bandwidth_rate.max(self.kd_rate());
        }
        let from_bandwidth = bandwidth_rate > 0.0;
        if from_bandwidth {
            let gains = match (self.kp_given, self.kd_given) {
                (false, false) => format!(
                    "its kp {} {} and kd {} {}",
                    round_sig(self.kp),
                    units.kp,
                    round_sig(self.kd),
                    units.kd
                ),
                (false, true) => format!("its kp {} {}", round_sig(self.kp), units.kp),
                _ => format!("its kd {} {}", round_sig(self.kd), units.kd),
            };
            let name = match spec.set_by("bandwidth_hz") {
                Some(_) => spec.name_of("bandwidth_hz"),
                None => "control.bandwidth_hz".into(),
            };
            gain_remedies.push(format!(
                "a bandwidth <= {} Hz ({name}; {gains} on the controller model's joint-space \
                 mass)",
                round_sig(spec.bandwidth_hz * limit / bandwidth_rate)
            ));
        }
        let gain_remedy = gain_remedies.join(" and ");
        let interval_max = MAX_RATE_STEP / self.rate();
        let interval_remedy = (interval_max >= DT_RANGE.0).then(|| {
            let name = match spec.set_by(interval_key) {
                Some(_) => spec.name_of(interval_key),
                None => interval_flags.into(),
            };
            format!("{article} {what} <= {} s ({name})", round_sig(interval_max))
        });
        let (key, value) = if kp_off && self.kp_given {
            ("kp", self.kp)
        } else if kd_off && self.kd_given {
            ("kd", self.kd)
        } else if from_bandwidth && spec.set_by("bandwidth_hz").is_some() {
            ("bandwidth_hz", spec.bandwidth_hz)
        } else if spec.set_by(interval_key).is_some() {
            (interval_key, interval)
        } else {
            ("bandwidth_hz", spec.bandwidth_hz)
        };
        let mut accepted = match interval_remedy {
            Some(interval_remedy) if key == interval_key => {
                format!("{interval_remedy}, or {gain_remedy}")
            }
            Some(interval_remedy) => format!("{gain_remedy}, or {interval_remedy}"),
            None => gain_remedy,
        };
        accepted += &format!(
            ": the loop's fastest rate, max(√(kp/m), kd/m) = {:.4e} /s on the plant's \
             lightest joint (m = {:.4e} {}), times the {what} ({}) must stay <= \
             {MAX_RATE_STEP} for RK4",
            self.rate(),
            self.plant_mass,
            units.mass,
            spec.describe(interval_key, interval, "s")
        );
        spec.refuse(origin, key, value, &accepted)
    }
}

/// An upper bound `x` > 0 rounded down to 4 significant digits, so that the value printed
/// is accepted.
fn round_sig(x: f64) -> f64 {
    let scale = 10f64.powi(3 - x.log10().floor() as i32);
    (x * scale).floor() / scale
}
