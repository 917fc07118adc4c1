//! How a simulation is controlled and integrated: the waypoint file's `[control]` table and
//! the command line's replacements, validated into a [`ControlSpec`]. Every value names its
//! field and accepted range when it is refused.

use deltaspace_model::Architecture;

use crate::trajectory::fields::Reader;
use crate::trajectory::TrajectoryError;

/// The closed loop's units for one architecture (joints in interface units, DESIGN §11.2):
/// the gains, the joint-space mass, the encoder and the effort limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GainUnits {
    /// kp: "N/mm" or "N·m/deg".
    pub kp: &'static str,
    /// kd: "N·s/mm" or "N·m·s/deg".
    pub kd: &'static str,
    /// The joint-space mass: "N·s²/mm" or "N·m·s²/deg".
    pub mass: &'static str,
    /// The joint value: "mm" or "deg".
    pub joint: &'static str,
    /// The effort: "N" or "N·m".
    pub effort: &'static str,
    /// "a force" or "a torque".
    pub effort_kind: &'static str,
}

pub const fn gain_units(architecture: Architecture) -> GainUnits {
    match architecture {
        Architecture::LinearDelta => GainUnits {
            kp: "N/mm",
            kd: "N·s/mm",
            mass: "N·s²/mm",
            joint: "mm",
            effort: "N",
            effort_kind: "a force",
        },
        Architecture::RotaryDelta => GainUnits {
            kp: "N·m/deg",
            kd: "N·m·s/deg",
            mass: "N·m·s²/deg",
            joint: "deg",
            effort: "N·m",
            effort_kind: "a torque",
        },
    }
}

/// The joint-space controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Controller {
    /// PD on the joint errors plus the model's holding effort at the commanded pose.
    PdGravity,
    /// The model's inverse dynamics of the planned motion plus PD.
    ComputedEffort,
    /// No effort at all: the carriages are free (the energy check).
    None,
}

const CONTROLLERS: &str = "\"pd-gravity\", \"computed-effort\" or \"none\"";

impl Controller {
    pub fn name(self) -> &'static str {
        match self {
            Controller::PdGravity => "pd-gravity",
            Controller::ComputedEffort => "computed-effort",
            Controller::None => "none",
        }
    }

    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "pd-gravity" => Some(Controller::PdGravity),
            "computed-effort" => Some(Controller::ComputedEffort),
            "none" => Some(Controller::None),
            _ => None,
        }
    }
}

/// The integration step's accepted range, s.
pub const DT_RANGE: (f64, f64) = (1e-6, 1e-3);
/// The most integration steps one run may take.
pub const MAX_STEPS: u64 = 2_000_000;
/// The most instants one run records (samples.csv and the figures; about 170 bytes each,
/// 85 MB at the most).
pub const MAX_SAMPLES: u64 = 500_000;

/// A validated control and integration setup. Gains are per joint in interface units (N/mm
/// and N·s/mm on a linear delta, N·m/deg and N·m·s/deg on a rotary one); `None` gains come
/// from `bandwidth_hz` and `damping_ratio` on the joint-space mass at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlSpec {
    /// The robot's architecture: the units of the gains, the encoder and the effort limit.
    pub architecture: Architecture,
    pub controller: Controller,
    pub kp: Option<f64>,
    pub kd: Option<f64>,
    /// The closed loop's natural frequency that default gains aim at, Hz.
    pub bandwidth_hz: f64,
    pub damping_ratio: f64,
    /// The integration step, s.
    pub dt_s: f64,
    /// The controller's period, s: a whole number of integration steps.
    pub control_period_s: Option<f64>,
    /// The encoder's resolution in joint units, mm or deg (0: exact joint values and rates).
    pub encoder_mm: f64,
    /// The plant's payload minus the controller model's, kg.
    pub payload_error_kg: f64,
    /// The controller model's carriage, rod and platform masses over the plant's.
    pub model_mass_scale: f64,
    /// Further factors on the model's carriage (a rotary delta's arm: its mass and inertia),
    /// rod and platform masses alone.
    pub model_slider_scale: f64,
    pub model_rod_scale: f64,
    pub model_platform_scale: f64,
    /// Time simulated after the plan ends, s.
    pub settle_s: f64,
    /// The effort limit, N (N·m on a rotary delta), in place of `[actuators] force_max_n`
    /// (`torque_max_nm`).
    pub effort_max_n: Option<f64>,
    /// The run stops where t2 = |det[ρ̂₁ ρ̂₂ ρ̂₃]| falls below this.
    pub t2_min: f64,
    /// The step of samples.csv and the figures, s: a whole number of control periods.
    pub sample_dt_s: f64,
    /// Who set each key of [`CONTROL_KEYS`] (same order); `None`: the default, or a caller
    /// that wrote the field itself.
    pub set_by: [Option<SetBy>; CONTROL_KEYS.len()],
}

impl Default for ControlSpec {
    fn default() -> Self {
        ControlSpec {
            architecture: Architecture::LinearDelta,
            controller: Controller::ComputedEffort,
            kp: None,
            kd: None,
            bandwidth_hz: 20.0,
            damping_ratio: 1.0,
            dt_s: 1e-4,
            control_period_s: None,
            encoder_mm: 0.0,
            payload_error_kg: 0.0,
            model_mass_scale: 1.0,
            model_slider_scale: 1.0,
            model_rod_scale: 1.0,
            model_platform_scale: 1.0,
            settle_s: 0.2,
            effort_max_n: None,
            t2_min: 0.02,
            sample_dt_s: 1e-3,
            set_by: [None; CONTROL_KEYS.len()],
        }
    }
}

/// The `[control]` keys, each with its accepted range (checked in [`ControlSpec::check`]).
pub const CONTROL_KEYS: [&str; 17] = [
    "controller",
    "kp",
    "kd",
    "bandwidth_hz",
    "damping_ratio",
    "dt_s",
    "control_period_s",
    "encoder_mm",
    "payload_error_kg",
    "model_mass_scale",
    "model_slider_scale",
    "model_rod_scale",
    "model_platform_scale",
    "settle_s",
    "effort_max_n",
    "t2_min",
    "sample_dt_s",
];

/// The command line's replacements, each `None` where not given.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ControlOverrides {
    pub controller: Option<Controller>,
    pub kp: Option<f64>,
    pub kd: Option<f64>,
    pub dt_s: Option<f64>,
    pub control_period_s: Option<f64>,
    pub encoder_mm: Option<f64>,
    pub payload_error_kg: Option<f64>,
    pub model_mass_scale: Option<f64>,
    pub model_slider_scale: Option<f64>,
    pub model_rod_scale: Option<f64>,
    pub model_platform_scale: Option<f64>,
    pub settle_s: Option<f64>,
    pub effort_max_n: Option<f64>,
    pub sample_dt_s: Option<f64>,
}

impl ControlSpec {
    /// The spec from a waypoint file's `[control]` table (`origin` names the file), with the
    /// command line's replacements applied, checked: a linear delta's.
    pub fn from_table(
        table: Option<&toml::Table>,
        origin: &str,
        overrides: &ControlOverrides,
    ) -> Result<Self, TrajectoryError> {
        Self::from_table_for(Architecture::LinearDelta, table, origin, overrides)
    }

    /// [`ControlSpec::from_table`] for a robot of `architecture` (its units in the checks).
    pub fn from_table_for(
        architecture: Architecture,
        table: Option<&toml::Table>,
        origin: &str,
        overrides: &ControlOverrides,
    ) -> Result<Self, TrajectoryError> {
        let mut spec = ControlSpec {
            architecture,
            ..ControlSpec::default()
        };
        if let Some(table) = table {
            let reader = Reader { origin };
            reader.reject_unknown(table, "control.", &CONTROL_KEYS)?;
            for (key, value) in table {
                let field = format!("control.{key}");
                if key == "controller" {
                    let name = reader.string(value, &field)?;
                    spec.controller = Controller::parse(name)
                        .ok_or_else(|| reader.choice(&field, name, CONTROLLERS))?;
                    continue;
                }
                // Any number: `check` refuses it with the key's own range (NaN too).
                let number = reader.raw_number(value, &field)?;
                spec.set_from(key, number, SetBy::Table);
            }
            spec.check(&|field, value, accepted| spec.refuse(origin, field, value, accepted))?;
        }
        let o = overrides;
        spec.controller = o.controller.unwrap_or(spec.controller);
        for (key, value) in [
            ("kp", o.kp),
            ("kd", o.kd),
            ("dt_s", o.dt_s),
            ("control_period_s", o.control_period_s),
            ("encoder_mm", o.encoder_mm),
            ("payload_error_kg", o.payload_error_kg),
            ("model_mass_scale", o.model_mass_scale),
            ("model_slider_scale", o.model_slider_scale),
            ("model_rod_scale", o.model_rod_scale),
            ("model_platform_scale", o.model_platform_scale),
            ("settle_s", o.settle_s),
            ("effort_max_n", o.effort_max_n),
            ("sample_dt_s", o.sample_dt_s),
        ] {
            if let Some(value) = value {
                spec.set_from(key, value, SetBy::Flag);
            }
        }
        spec.check(&|field, value, accepted| spec.refuse(origin, field, value, accepted))?;
        Ok(spec)
    }

    /// Sets the numeric `[control]` key `key` (one of [`CONTROL_KEYS`] but `controller`) as a
    /// batch run's `[vary]` value: messages name it `vary.KEY`.
    pub fn set(&mut self, key: &str, value: f64) {
        self.set_from(key, value, SetBy::Vary);
    }

    /// Sets `key` (one of [`CONTROL_KEYS`] but `controller`) to `value`, set by `by`.
    pub fn set_from(&mut self, key: &str, value: f64, by: SetBy) {
        self.assign(key, value);
        if let Some(index) = key_index(key) {
            self.set_by[index] = Some(by);
        }
    }

    fn assign(&mut self, key: &str, value: f64) {
        match key {
            "kp" => self.kp = Some(value),
            "kd" => self.kd = Some(value),
            "bandwidth_hz" => self.bandwidth_hz = value,
            "damping_ratio" => self.damping_ratio = value,
            "dt_s" => self.dt_s = value,
            "control_period_s" => self.control_period_s = Some(value),
            "encoder_mm" => self.encoder_mm = value,
            "payload_error_kg" => self.payload_error_kg = value,
            "model_mass_scale" => self.model_mass_scale = value,
            "model_slider_scale" => self.model_slider_scale = value,
            "model_rod_scale" => self.model_rod_scale = value,
            "model_platform_scale" => self.model_platform_scale = value,
            "settle_s" => self.settle_s = value,
            "effort_max_n" => self.effort_max_n = Some(value),
            "t2_min" => self.t2_min = value,
            "sample_dt_s" => self.sample_dt_s = value,
            _ => unreachable!("every key of CONTROL_KEYS but `controller` is a number"),
        }
    }

    /// Every value within its range; `error(field, value, accepted)` names the first that
    /// is not.
    pub fn check(
        &self,
        error: &dyn Fn(&str, f64, &str) -> TrajectoryError,
    ) -> Result<(), TrajectoryError> {
        let max_gain = 1e6;
        let units = gain_units(self.architecture);
        let in_range = |field: &str, value: f64, low: f64, high: f64, accepted: &str| {
            if value.is_finite() && (low..=high).contains(&value) {
                Ok(())
            } else {
                Err(error(field, value, accepted))
            }
        };
        if let Some(kp) = self.kp {
            in_range(
                "kp",
                kp,
                0.0,
                max_gain,
                &format!("a gain in [0, 1e6] {}", units.kp),
            )?;
        }
        if let Some(kd) = self.kd {
            in_range(
                "kd",
                kd,
                0.0,
                max_gain,
                &format!("a gain in [0, 1e6] {}", units.kd),
            )?;
        }
        in_range(
            "bandwidth_hz",
            self.bandwidth_hz,
            0.01,
            1e4,
            "a frequency in [0.01, 1e4] Hz",
        )?;
        in_range(
            "damping_ratio",
            self.damping_ratio,
            0.0,
            100.0,
            "a ratio in [0, 100]",
        )?;
        let (dt_low, dt_high) = DT_RANGE;
        in_range(
            "dt_s",
            self.dt_s,
            dt_low,
            dt_high,
            "a step in [1e-6, 1e-3] s",
        )?;
        let period = self.control_period_s.unwrap_or(self.dt_s);
        let ticks = period / self.dt_s;
        if !(period.is_finite() && (1.0 - 1e-9..=1e4).contains(&ticks) && whole(ticks)) {
            return Err(error(
                "control_period_s",
                period,
                &format!(
                    "a whole multiple of the integration step ({}), at most 1e4 of them",
                    self.describe("dt_s", self.dt_s, "s")
                ),
            ));
        }
        in_range(
            "encoder_mm",
            self.encoder_mm,
            0.0,
            10.0,
            &format!("a resolution in [0, 10] {} (0: exact)", units.joint),
        )?;
        let mass = deltaspace_model::MAX_MASS_KG;
        in_range(
            "payload_error_kg",
            self.payload_error_kg,
            -mass,
            mass,
            "a mass in [-1e4, 1e4] kg that leaves both payloads >= 0",
        )?;
        for (field, value) in [
            ("model_mass_scale", self.model_mass_scale),
            ("model_slider_scale", self.model_slider_scale),
            ("model_rod_scale", self.model_rod_scale),
            ("model_platform_scale", self.model_platform_scale),
        ] {
            in_range(field, value, 1e-3, 1e3, "a factor in [1e-3, 1e3]")?;
        }
        in_range(
            "settle_s",
            self.settle_s,
            0.0,
            100.0,
            "a time in [0, 100] s",
        )?;
        if let Some(limit) = self.effort_max_n {
            in_range(
                "effort_max_n",
                limit,
                f64::MIN_POSITIVE,
                deltaspace_model::MAX_FORCE_N,
                &format!("{} in (0, 1e9] {}", units.effort_kind, units.effort),
            )?;
        }
        in_range("t2_min", self.t2_min, 0.0, 1.0, "a threshold in [0, 1]")?;
        let samples = self.sample_dt_s / period;
        if !(self.sample_dt_s.is_finite()
            && (1.0 - 1e-9..=1e6).contains(&samples)
            && whole(samples))
        {
            let period_is = match self.control_period_s {
                Some(period) => self.describe("control_period_s", period, "s"),
                None => format!(
                    "one integration step, {}",
                    self.describe("dt_s", self.dt_s, "s")
                ),
            };
            return Err(error(
                "sample_dt_s",
                self.sample_dt_s,
                &format!(
                    "a whole multiple of the control period ({period_is}), from 1 to 1e6 \
                     periods ({period} … {} s)",
                    1e6 * period
                ),
            ));
        }
        Ok(())
    }

    /// Integration steps per control period.
    pub fn steps_per_control(&self) -> u32 {
        (self.control_period_s.unwrap_or(self.dt_s) / self.dt_s).round() as u32
    }

    /// Control periods per sample.
    pub fn controls_per_sample(&self) -> u32 {
        (self.sample_dt_s / (self.dt_s * self.steps_per_control() as f64)).round() as u32
    }
}

fn whole(ratio: f64) -> bool {
    (ratio - ratio.round()).abs() <= 1e-6 * ratio.max(1.0)
}

/// The flag that sets a `[control]` key.
pub fn flag_of(field: &str) -> &'static str {
    match field {
        "kp" => "--kp",
        "kd" => "--kd",
        "dt_s" => "--step",
        "control_period_s" => "--control-period",
        "encoder_mm" => "--encoder",
        "payload_error_kg" => "--payload-error",
        "model_mass_scale" => "--model-mass-scale",
        "model_slider_scale" => "--model-slider-scale",
        "model_rod_scale" => "--model-rod-scale",
        "model_platform_scale" => "--model-platform-scale",
        "settle_s" => "--settle",
        "effort_max_n" => "--effort-max",
        "sample_dt_s" => "--dt",
        "bandwidth_hz" => "control.bandwidth_hz",
        "damping_ratio" => "control.damping_ratio",
        "t2_min" => "control.t2_min",
        _ => "control",
    }
}

/// Who set a `[control]` value: messages, notes and the report name it as the user wrote it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetBy {
    /// The `[control]` table of the waypoint file (or of a batch spec): `control.KEY`.
    Table,
    /// The command line: the key's flag (`--kp`).
    Flag,
    /// A batch run's `[vary]` list: `vary.KEY`.
    Vary,
}

/// The index of `key` in [`CONTROL_KEYS`].
pub(super) fn key_index(key: &str) -> Option<usize> {
    CONTROL_KEYS.iter().position(|&known| known == key)
}
