//! Helpers shared by the simulation test files.
#![allow(
    dead_code,
    unused_imports,
    reason = "each simulation test file uses a different part"
)]

pub use deltaspace_map::simulation::*;
pub use deltaspace_map::trajectory::{plan, Overrides, Plan, Waypoints};
pub use deltaspace_model::{Geometry, LinearGeometry, Masses, Model};
pub use glam::DVec3;

pub const SEED_PICK: &str = include_str!("../../examples/seed-pick.toml");
pub const SEED_PICK_2G: &str = include_str!("../../examples/seed-pick-2g.toml");

pub fn igus() -> (LinearGeometry, Model) {
    let geometry = LinearGeometry::igus_delta_360();
    let model = Model::new(&geometry).expect("the preset is valid");
    (geometry, model)
}

pub fn planned(model: &Model, text: &str, overrides: Overrides) -> (Waypoints, Plan) {
    let waypoints = Waypoints::parse(text, "test.toml", overrides).expect("valid waypoint file");
    let plan = plan(model, &waypoints).expect("plannable");
    (waypoints, plan)
}

/// The setup of `spec` for `command` on `geometry`'s masses (payload `payload_kg`).
pub fn setup_for(
    geometry: &LinearGeometry,
    model: &Model,
    command: &dyn Command,
    payload_kg: f64,
    spec: &ControlSpec,
) -> SimSetup {
    let masses = Masses {
        payload_kg,
        ..geometry.masses.expect("the robot has masses")
    };
    let origin = Origin {
        file: "test.toml",
        payload_error: "payload_error_kg",
        robot: "test-robot.toml",
    };
    resolve(
        model,
        command,
        masses,
        geometry.actuators.unwrap_or_default(),
        spec,
        origin,
    )
    .expect("a valid setup")
    .setup
}
