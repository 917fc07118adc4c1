//! Closed-loop simulation (DESIGN §10), the seed's Simulink runs: a planned trajectory
//! ([`command`]) followed by a joint-space controller ([`control`]) driving the dynamic
//! model of the plant ([`run`], RK4 on the forward dynamics), set up by [`setup`] and
//! reported by [`report`], [`samples_csv`], [`plot_tracking`] and [`plot_efforts`].
//! Batches of runs ([`batch`]) go to a [`batch::BatchRunner`]: the CPU here, the GPU in
//! deltaspace-gpu.

pub mod batch;
pub mod command;
pub mod control;
pub mod plot_efforts;
pub mod plot_tracking;
pub mod run;
pub mod setup;

pub use command::{Command, Commanded, PlanCommand};
pub use control::{ControlOverrides, ControlSpec, Controller};
pub use run::{default_gains, simulate, SimRun, SimSample, SimSetup, Stop};
pub use setup::{resolve, Resolved};
