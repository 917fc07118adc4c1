//! `deltaspace forces`: the inverse dynamics (DESIGN §8) of one platform state, or of a CSV
//! batch of them streamed through [`run_batch`] (DESIGN §9): columns
//! x,y,z,vx,vy,vz,ax,ay,az and an optional payload_kg, one output row per input line.
//!
//! The payload of a state is, first, its row's payload_kg cell (a batch); then the
//! request's payload; then the robot file's `[masses] payload_kg`.

use std::path::Path;

use deltaspace_model::{
    check_mass, inverse_dynamics, Architecture, DynamicsError, Forces, Friction, Geometry,
    GeometryError, Model, Point, RobotMasses, RodModel, State, MAX_RATE,
};

use super::batch::{run_batch, BatchCounts, BatchSpec};
use crate::contract::MapDynamics;
use crate::{resolve_model, Error, MapError};

/// The columns every batch row needs: position mm, velocity mm/s, acceleration mm/s².
pub const FORCES_INPUT_COLUMNS: [&str; 9] = ["x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"];

/// The column whose cell, where filled, is that row's payload (kg).
pub const PAYLOAD_COLUMN: &str = "payload_kg";

/// What to compute the forces of.
#[derive(Debug, Clone)]
pub struct ForcesRequest {
    /// A preset name or a robot file (`--robot`).
    pub robot: String,
    /// The payload, kg, over the robot file's `[masses] payload_kg`.
    pub payload_kg: Option<f64>,
    pub rod_model: RodModel,
}

/// Where the payload of a state without its own (every state but a batch row with a
/// payload_kg cell) comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PayloadSource {
    /// The request's `payload_kg`.
    Request,
    /// The robot file's `[masses] payload_kg` (0 when it has none).
    Robot,
}

/// A robot checked for the dynamics: its masses (with the payload of every state that
/// does not give its own), friction and rod model.
#[derive(Debug, Clone)]
pub struct Dynamics {
    pub geometry: Geometry,
    pub model: Model,
    pub masses: RobotMasses,
    pub payload_source: PayloadSource,
    /// From the robot's `[actuators]`; none without one.
    pub friction: Friction,
    pub rod_model: RodModel,
}

/// The effort's name in an output column (`F1` or `T1`): N along the rail for a linear
/// delta.
pub fn effort_columns(architecture: Architecture) -> [&'static str; 3] {
    match architecture {
        Architecture::LinearDelta => ["F1", "F2", "F3"],
        Architecture::RotaryDelta => ["T1", "T2", "T3"],
    }
}

/// The columns a batch adds: the efforts, the leg forces (N, tension positive), the power.
fn output_columns(architecture: Architecture) -> [&'static str; 7] {
    let [e1, e2, e3] = effort_columns(architecture);
    [e1, e2, e3, "leg1", "leg2", "leg3", "power_w"]
}

/// The `[masses]` fields an architecture needs.
pub(crate) fn mass_fields(architecture: Architecture) -> &'static str {
    match architecture {
        Architecture::LinearDelta => "slider_kg, rod_kg, platform_kg",
        Architecture::RotaryDelta => "arm_kg, arm_com_mm, arm_inertia_kgm2, rod_kg, platform_kg",
    }
}

/// A preset of `architecture` with `[masses]`, for messages.
pub(crate) fn masses_example(architecture: Architecture) -> &'static str {
    match architecture {
        Architecture::LinearDelta => "igus-delta-360",
        Architecture::RotaryDelta => "irb360-class",
    }
}

/// A payload as `field` names it: [`check_mass`]'s range, as a parameter of the request.
fn check_payload(field: &'static str, kg: f64) -> Result<(), Error> {
    check_mass(field, kg).map_err(|err| match err {
        GeometryError::OutOfRange {
            value, accepted, ..
        } => MapError::bad_parameter(field, value, accepted).into(),
        other => other.into(),
    })
}

/// What a request calls the dynamics' two parameters, for its messages: `map`'s `accel`
/// and `payload`, a sweep spec's `accel_mm_s2` and `payload_kg`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DynamicsNames {
    pub accel: &'static str,
    pub payload: &'static str,
}

/// `map`'s names (the CLI maps them to `--accel` and `--payload`).
pub const MAP_DYNAMICS_NAMES: DynamicsNames = DynamicsNames {
    accel: "accel",
    payload: "payload",
};

/// The dynamics a map (or every design of a sweep) of `geometry` asks for, if any: its
/// `[masses]` with the `payload` over its own, accelerations up to `accel` mm/s² and its
/// `[actuators]` force limit. A payload without an acceleration, an acceleration or payload
/// out of range, and a robot without `[masses]` are refused, each parameter named as
/// `names` says.
/// The least moving mass a map's dynamics accepts, kg: below it f32 forces underflow.
pub const MIN_MOVING_KG: f64 = 1e-6;

pub fn map_dynamics(
    geometry: &Geometry,
    accel: Option<f64>,
    payload: Option<f64>,
    names: DynamicsNames,
) -> Result<Option<MapDynamics>, Error> {
    let accel = match (accel, payload) {
        (Some(accel), _) => accel,
        (None, Some(payload)) => {
            return Err(MapError::bad_parameter(
                names.payload,
                payload,
                format!(
                    "a payload only with {} (the dynamics it weighs in)",
                    names.accel
                ),
            )
            .into())
        }
        (None, None) => return Ok(None),
    };
    // −0 is 0 (and is written so).
    let accel = accel + 0.0;
    if !(accel.is_finite() && (0.0..=MAX_RATE).contains(&accel)) {
        return Err(MapError::bad_parameter(
            names.accel,
            accel,
            format!("an acceleration in [0, {MAX_RATE:e}] mm/s²"),
        )
        .into());
    }
    let mut masses = geometry.masses().ok_or_else(|| Error::NoMasses {
        robot: geometry.name().to_string(),
        fields: mass_fields(geometry.architecture()),
        example: masses_example(geometry.architecture()),
    })?;
    if let Some(kg) = payload {
        check_payload(names.payload, kg)?;
        masses = masses.with_payload(kg);
    }
    // A robot that moves no mass has no forces to map, and no acceleration it could not reach.
    let moving = masses.moving_kg();
    if moving < MIN_MOVING_KG {
        return Err(MapError::bad_parameter(
            "masses",
            moving,
            format!(
                "moving masses (3 carriages or arms, 6 rods, platform and payload) of at least \
                 {MIN_MOVING_KG:e} kg for the dynamics of a map"
            ),
        )
        .into());
    }
    Ok(Some(MapDynamics {
        masses,
        accel_mm_s2: accel,
        effort_max: geometry.effort_max(),
    }))
}

impl ForcesRequest {
    /// Resolves the robot and checks everything the dynamics read before any state:
    /// `[masses]` present, the payload within range.
    pub fn prepare(&self) -> Result<Dynamics, Error> {
        let (geometry, model) = resolve_model(&self.robot)?;
        let architecture = geometry.architecture();
        let mut masses = geometry.masses().ok_or_else(|| Error::NoMasses {
            robot: geometry.name().to_string(),
            fields: mass_fields(architecture),
            example: masses_example(architecture),
        })?;
        let payload_source = match self.payload_kg {
            Some(kg) => {
                check_payload("payload", kg)?;
                masses = masses.with_payload(kg);
                PayloadSource::Request
            }
            None => PayloadSource::Robot,
        };
        let friction = geometry.friction();
        Ok(Dynamics {
            geometry,
            model,
            masses,
            payload_source,
            friction,
            rod_model: self.rod_model,
        })
    }
}

impl Dynamics {
    /// The forces of `state`, with `payload_kg` (checked by the caller) over the prepared
    /// payload where given.
    pub fn forces(&self, state: &State, payload_kg: Option<f64>) -> Result<Forces, DynamicsError> {
        let masses = match payload_kg {
            Some(kg) => self.masses.with_payload(kg),
            None => self.masses,
        };
        let mut forces =
            inverse_dynamics(&self.model, &masses, self.friction, state, self.rod_model)?;
        // No motion does no work: 0 W, never −0 W.
        forces.power_w += 0.0;
        Ok(forces)
    }

    /// The columns a batch adds.
    pub fn output_columns(&self) -> [&'static str; 7] {
        output_columns(self.geometry.architecture())
    }
}

/// The forces of one state.
pub fn run_forces(dynamics: &Dynamics, state: &State) -> Result<Forces, Error> {
    Ok(dynamics.forces(state, None)?)
}

/// A state's field (`v.x`) as its batch column (`vx`).
fn column_of(field: &str) -> String {
    match field.split_once('.') {
        Some(("p", axis)) => axis.to_string(),
        Some((vector, axis)) => format!("{vector}{axis}"),
        None => field.to_string(),
    }
}

/// A row's failure in the batch's words: a state field is named by its column.
fn row_error(err: DynamicsError) -> String {
    match err {
        DynamicsError::StateOutOfRange {
            field,
            value,
            limit,
        } => {
            let column = column_of(&field);
            format!(
                "{column} = {value} is out of range: accepted a finite value with |{column}| \
                 <= {limit:e}"
            )
        }
        other => other.to_string(),
    }
}

/// The forces of every row of the CSV `input` ('-' = stdin) into `output` (see
/// [`run_batch`]): the input columns, then F1..F3, leg1..leg3, power_w and error.
pub fn run_forces_batch(
    dynamics: &Dynamics,
    input: &Path,
    output: Option<&Path>,
    json: bool,
) -> Result<BatchCounts, Error> {
    let convert = |values: &[f64], optional: &[Option<f64>], out: &mut [f64]| {
        let payload = optional[0];
        if let Some(kg) = payload {
            check_mass(PAYLOAD_COLUMN, kg).map_err(|err| err.to_string())?;
        }
        let vector = |at: usize| Point::new(values[at], values[at + 1], values[at + 2]);
        let state = State {
            p: vector(0),
            v: vector(3),
            a: vector(6),
        };
        let forces = dynamics.forces(&state, payload).map_err(row_error)?;
        out[..3].copy_from_slice(&forces.effort);
        out[3..6].copy_from_slice(&forces.leg_force);
        out[6] = forces.power_w;
        Ok(())
    };
    let output_columns = dynamics.output_columns();
    let spec = BatchSpec {
        input_columns: &FORCES_INPUT_COLUMNS,
        optional_columns: &[PAYLOAD_COLUMN],
        output_columns: &output_columns,
        convert: &convert,
    };
    run_batch(&spec, input, output, json)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_fields_are_named_by_their_columns() {
        assert_eq!(column_of("p.x"), "x");
        assert_eq!(column_of("v.y"), "vy");
        assert_eq!(column_of("a.z"), "az");
        let err = DynamicsError::StateOutOfRange {
            field: "v.z".into(),
            value: 2e9,
            limit: 1e9,
        };
        assert_eq!(
            row_error(err),
            "vz = 2000000000 is out of range: accepted a finite value with |vz| <= 1e9"
        );
    }
}
