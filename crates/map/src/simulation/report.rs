//! report.json of `simulate` (and what `--json` prints): the setup, the tracking error
//! overall and per segment, the final settling error, peak efforts, time in saturation and
//! where, the actuators' energy, why a run stopped, and the simulation rate.

use serde::Serialize;

use deltaspace_model::Architecture;

use super::control::{gain_units, ControlSpec, GainUnits};
use super::run::{SimRun, SimSetup};
use super::setup::Resolved;

/// The most saturation intervals listed (the count says how many there were).
pub const MAX_LISTED: usize = 100;

#[derive(Debug, Clone, Serialize)]
pub struct SimReport {
    pub robot: String,
    pub waypoints: String,
    pub name: Option<String>,
    pub planner: &'static str,
    pub controller: &'static str,
    /// A rotary delta's units (DESIGN §11.2: joints in degrees, efforts in N·m); absent on
    /// a linear delta, whose keys say mm and N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<Units>,
    pub gains: Gains,
    pub integration: Integration,
    pub payload_kg: Payload,
    /// The controller model's carriage (a rotary delta's arm), rod and platform masses over
    /// the plant's.
    pub model_mass_ratio: [f64; 3],
    /// The effort limit, N (null: none), and where it came from; `effort_limit_nm` in N·m
    /// on a rotary delta.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effort_limit_n: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effort_limit_nm: Option<Option<f64>>,
    pub effort_limit_source: &'static str,
    pub friction: Friction,
    /// The plan's duration and what was simulated (less where the run stopped), s.
    pub planned_s: f64,
    pub simulated_s: f64,
    pub tracking_error_mm: Errors,
    pub segments: Vec<SegmentErrors>,
    /// |p − p_cmd| at the end of the run (after `settle_s`), mm.
    pub final_error_mm: f64,
    pub effort_unit: &'static str,
    /// The largest |effort| applied, after saturation, N.
    pub effort_max: [f64; 3],
    /// The largest |effort| the controller asked for, before saturation, N.
    pub effort_demand_max: [f64; 3],
    pub saturated_s: [f64; 3],
    pub saturations: Vec<SaturationReport>,
    pub saturation_count: usize,
    /// ∫ Σ Fᵢ·q̇ᵢ dt (J) and the actuators' positive work alone.
    pub energy_j: f64,
    pub positive_work_j: f64,
    pub stopped: Option<StopReport>,
    /// "ok", "saturated" or "stopped" (exit 4 unless "ok").
    pub outcome: &'static str,
    pub rate: Rate,
    pub files: Vec<String>,
    /// Settings another made moot, or that did less than their name says (a bandwidth with
    /// both gains given); the command line prints each as a note.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// The words of the summary text.
    #[serde(skip)]
    pub gain_units: GainUnits,
}

/// A rotary run's units block.
#[derive(Debug, Clone, Serialize)]
pub struct Units {
    pub joint: &'static str,
    pub effort: &'static str,
    pub kp: &'static str,
    pub kd: &'static str,
}

/// The gains per joint: N/mm and N·s/mm keys on a linear delta, N·m/deg and N·m·s/deg
/// (`kp_nm_per_deg`, `kd_nm_s_per_deg`) on a rotary one.
#[derive(Debug, Clone, Serialize)]
pub struct Gains {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_n_per_mm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_n_s_per_mm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_nm_per_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_nm_s_per_deg: Option<f64>,
    /// "given" (both), "bandwidth" (both: kp = m·ω², kd = 2ζ·m·ω on the joint-space mass)
    /// or "mixed" (one of each: `kp_source` and `kd_source` say which).
    pub source: &'static str,
    /// Each gain's: "given" or "bandwidth".
    pub kp_source: &'static str,
    pub kd_source: &'static str,
    /// Where a given gain was set: "--kp", "control.kp" (the waypoint file's); absent where
    /// it came from the bandwidth.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_given_by: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_given_by: Option<String>,
    /// What the bandwidth gains aim at (used only by a gain that is not given).
    pub bandwidth_hz: f64,
    pub damping_ratio: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Integration {
    pub method: &'static str,
    pub step_s: f64,
    pub control_period_s: f64,
    /// The encoder's resolution, mm, or `encoder_deg` on a rotary delta.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub encoder_mm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub encoder_deg: Option<f64>,
    pub settle_s: f64,
    pub t2_min: f64,
    pub sample_dt_s: f64,
    pub steps: u64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Payload {
    pub plant: f64,
    pub model: f64,
    pub error: f64,
}

/// The plant's friction per actuator: N per mm/s and N, or on a rotary delta N·m per
/// deg/s and N·m (the `forces` report's names).
#[derive(Debug, Clone, Serialize)]
pub struct Friction {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscous_n_s_per_mm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coulomb_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscous_nm_s_per_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coulomb_nm: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Errors {
    pub max: f64,
    pub rms: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct SegmentErrors {
    /// 1-based, or "settle" for the time after the plan ends.
    pub segment: String,
    /// None where no control tick fell in the segment (a period longer than it).
    pub max_mm: Option<f64>,
    pub rms_mm: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SaturationReport {
    /// 1-based.
    pub actuator: usize,
    pub t_start_s: f64,
    pub t_end_s: f64,
    pub duration_s: f64,
    pub segment: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct StopReport {
    pub kind: &'static str,
    pub t_s: f64,
    pub p_mm: [f64; 3],
    pub message: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Rate {
    pub wall_s: f64,
    pub simulated_s_per_wall_s: f64,
}

fn segment_name(segment: usize, segments: usize) -> String {
    if segment >= segments {
        "settle".into()
    } else {
        (segment + 1).to_string()
    }
}

/// What report.json says about one run.
pub struct ReportInputs<'a> {
    pub robot: &'a str,
    pub waypoints: &'a str,
    pub name: Option<String>,
    pub planner: &'static str,
    pub planned_s: f64,
    pub segments: usize,
    pub spec: &'a ControlSpec,
    pub resolved: &'a Resolved,
    pub wall_s: f64,
    pub architecture: Architecture,
}

impl SimReport {
    pub fn build(inputs: &ReportInputs, run: &SimRun) -> Self {
        let setup: &SimSetup = &inputs.resolved.setup;
        let spec = inputs.spec;
        let outcome = if run.stop.is_some() {
            "stopped"
        } else if run.saturated_s.iter().any(|&s| s > 0.0) {
            "saturated"
        } else {
            "ok"
        };
        let rotary = inputs.architecture == Architecture::RotaryDelta;
        let units = gain_units(inputs.architecture);
        let linear_only = |x: f64| (!rotary).then_some(x);
        let rotary_only = |x: f64| rotary.then_some(x);
        SimReport {
            robot: inputs.robot.into(),
            waypoints: inputs.waypoints.into(),
            name: inputs.name.clone(),
            planner: inputs.planner,
            controller: setup.controller.name(),
            units: rotary.then_some(Units {
                joint: units.joint,
                effort: units.effort,
                kp: units.kp,
                kd: units.kd,
            }),
            gains: Gains {
                kp_n_per_mm: linear_only(setup.kp),
                kd_n_s_per_mm: linear_only(setup.kd),
                kp_nm_per_deg: rotary_only(setup.kp),
                kd_nm_s_per_deg: rotary_only(setup.kd),
                source: inputs.resolved.gains_source,
                kp_source: inputs.resolved.kp_source,
                kd_source: inputs.resolved.kd_source,
                kp_given_by: spec.kp.map(|_| spec.name_of("kp")),
                kd_given_by: spec.kd.map(|_| spec.name_of("kd")),
                bandwidth_hz: spec.bandwidth_hz,
                damping_ratio: spec.damping_ratio,
            },
            integration: Integration {
                method: "rk4",
                step_s: setup.dt,
                control_period_s: setup.dt * setup.steps_per_control as f64,
                encoder_mm: linear_only(setup.encoder_mm),
                encoder_deg: rotary_only(setup.encoder_mm),
                settle_s: spec.settle_s,
                t2_min: setup.t2_min,
                sample_dt_s: spec.sample_dt_s,
                steps: setup.steps,
            },
            payload_kg: Payload {
                plant: setup.plant.payload_kg(),
                model: setup.model_masses.payload_kg(),
                error: spec.payload_error_kg,
            },
            model_mass_ratio: [
                spec.model_mass_scale * spec.model_slider_scale,
                spec.model_mass_scale * spec.model_rod_scale,
                spec.model_mass_scale * spec.model_platform_scale,
            ],
            effort_limit_n: (!rotary).then_some(setup.effort_max),
            effort_limit_nm: rotary.then_some(setup.effort_max),
            effort_limit_source: inputs.resolved.effort_max_source,
            friction: Friction {
                viscous_n_s_per_mm: linear_only(setup.plant_friction.viscous),
                coulomb_n: linear_only(setup.plant_friction.coulomb),
                viscous_nm_s_per_deg: rotary_only(setup.plant_friction.viscous),
                coulomb_nm: rotary_only(setup.plant_friction.coulomb),
            },
            planned_s: inputs.planned_s,
            simulated_s: run.simulated_s,
            tracking_error_mm: Errors {
                max: run.tracking.max,
                rms: run.tracking.rms(),
            },
            segments: run
                .per_segment
                .iter()
                .enumerate()
                // The settling phase only where the run reached it.
                .filter(|(index, stats)| *index < inputs.segments || stats.count > 0)
                .map(|(index, stats)| SegmentErrors {
                    segment: segment_name(index, inputs.segments),
                    max_mm: (stats.count > 0).then_some(stats.max),
                    rms_mm: (stats.count > 0).then(|| stats.rms()),
                })
                .collect(),
            final_error_mm: run.final_error,
            effort_unit: units.effort,
            effort_max: run.effort_max,
            effort_demand_max: run.effort_demand_max,
            saturated_s: run.saturated_s,
            saturations: run
                .saturations
                .iter()
                .take(MAX_LISTED)
                .map(|s| SaturationReport {
                    actuator: s.actuator + 1,
                    t_start_s: s.t_start,
                    t_end_s: s.t_end,
                    duration_s: s.t_end - s.t_start,
                    segment: segment_name(s.segment, inputs.segments),
                })
                .collect(),
            saturation_count: run.saturations.len(),
            energy_j: run.energy_j,
            positive_work_j: run.positive_work_j,
            stopped: run.stop.as_ref().map(|stop| StopReport {
                kind: stop.kind,
                t_s: stop.t,
                p_mm: stop.p.to_array(),
                message: stop.message.clone(),
            }),
            outcome,
            rate: Rate {
                wall_s: inputs.wall_s,
                simulated_s_per_wall_s: run.simulated_s / inputs.wall_s.max(1e-9),
            },
            files: Vec::new(),
            notes: spec.gain_notes(&|_| inputs.waypoints.to_string()),
            gain_units: units,
        }
    }
}
