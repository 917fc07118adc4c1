//! Closed-loop simulation (DESIGN §9), the seed's Simulink runs: a planned trajectory
//! ([`command`]) followed by a joint-space controller ([`control`]) driving the dynamic
//! model of the plant ([`run`], RK4 on the forward dynamics), set up by [`setup`] (each
//! setting's [`provenance`] naming it in errors, notes and the report) and reported by
//! [`report`], [`summary_text`], [`samples_csv`], [`plot_tracking`] and [`plot_efforts`].
//! Batches of runs ([`batch`]) go to a [`batch::BatchRunner`]: the CPU here, the GPU in
//! deltaspace-gpu.

pub mod batch;
pub mod batch_spec;
pub mod command;
pub mod control;
pub mod plot_efforts;
pub mod plot_tracking;
pub mod provenance;
pub mod report;
pub mod run;
pub mod samples_csv;
pub mod setup;
mod stiffness;
pub mod summary_text;

pub use command::{Command, Commanded, PlanCommand};
pub use control::SetBy;
pub use control::{gain_units, ControlOverrides, ControlSpec, Controller, GainUnits};
pub use run::{
    default_gains, joint_masses, simulate, simulate_reporting, SimRun, SimSample, SimSetup, Stop,
};
pub use setup::{check_plan, model_masses, resolve, Origin, PlantActuators, Resolved};
