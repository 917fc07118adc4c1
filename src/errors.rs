//! What a command can fail with, and how the command line says it: library errors name
//! parameters by their field names, and this layer turns those into the flags the user typed.

use thiserror::Error;

use deltaspace_map::trajectory::TrajectoryError;
use deltaspace_map::{Error as LibraryError, MapError};
use deltaspace_model::GridError;

/// A command's failure; `main.rs` prints it and exits with [`CommandError::exit_code`].
#[derive(Debug, Error)]
pub enum CommandError {
    #[error("{}", describe(.0))]
    Library(LibraryError),
    /// A flag's value outside its accepted range, caught by the command itself.
    #[error("{flag} {value}: accepted {accepted}")]
    Flag {
        flag: &'static str,
        value: String,
        accepted: String,
    },
}

impl<E: Into<LibraryError>> From<E> for CommandError {
    fn from(err: E) -> Self {
        CommandError::Library(err.into())
    }
}

impl CommandError {
    pub fn flag(
        flag: &'static str,
        value: impl std::fmt::Display,
        accepted: impl std::fmt::Display,
    ) -> Self {
        CommandError::Flag {
            flag,
            value: value.to_string(),
            accepted: accepted.to_string(),
        }
    }

    /// 1 for every failure; clap's usage errors exit with 2 and a partial batch with 3.
    pub fn exit_code(&self) -> u8 {
        1
    }
}

/// The flag that sets a library parameter, where the command line has one.
fn flag_of(parameter: &str) -> Option<&'static str> {
    Some(match parameter {
        "step" => "--step",
        "box" => "--box",
        "cylinder_diameter" => "--cylinder-diameter",
        "near_type1" => "--near-type1",
        "near_type2" => "--near-type2",
        "steps" => "--steps",
        "joint_step" => "--joint-step",
        "z" => "--z",
        "pose" => "--pose",
        "q" => "--q",
        "p" => "--p",
        "min_lci" => "--min-lci",
        "size" => "--size",
        "azimuth" => "--azimuth",
        "elevation" => "--elevation",
        "samples" => "--samples",
        "band_mm" => "--band-mm",
        "tol_q" => "--tol-q",
        "lci" => "--tol-lci",
        "sigma_max" | "sigma_min" => "--tol-sigma",
        "fk_steps" => "--fk-steps",
        "tol_fk" => "--tol-fk",
        _ => return None,
    })
}

/// A library error in the command line's words.
fn describe(err: &LibraryError) -> String {
    // `say` words the message for the flag that sets `name`; a name no flag sets keeps the
    // library's message.
    let for_flag = |name: &str, say: &dyn Fn(&str) -> String| {
        flag_of(name).map_or_else(|| err.to_string(), say)
    };
    match err {
        LibraryError::Map(MapError::BadParameter {
            parameter,
            value,
            accepted,
        }) => for_flag(parameter, &|flag| format!("{flag} {value}: accepted {accepted}")),
        LibraryError::Map(MapError::Grid(GridError::BadStep { step })) => {
            format!("--step {step}: the grid step must be a finite length > 0 mm")
        }
        LibraryError::Map(MapError::Grid(GridError::BadBox { axis, low, high })) => format!(
            "--box: {axis} range [{low}, {high}] is empty or inverted; accepted: finite {axis}0 < {axis}1 (mm)"
        ),
        LibraryError::Map(MapError::TooLargeForMemory {
            samples,
            what,
            needed_mib,
            limit_mib,
        }) => format!(
            "a map of {samples} samples: {what} {needed_mib} MiB of host memory (the estimate \
             holds the process, the per-sample arrays, the evaluator's slabs and the figures), \
             over the {limit_mib} MiB limit (--max-memory-mib); use --summary-only (per-layer \
             reductions only), a coarser --step or a smaller --box"
        ),
        LibraryError::Input { origin, message } => {
            for_flag(origin, &|flag| format!("{flag}: {message}"))
        }
        LibraryError::Trajectory(TrajectoryError::BadOption {
            option,
            value,
            accepted,
        }) => for_flag(option, &|flag| {
            format!("{flag} = {value} is out of range: accepted {accepted}")
        }),
        other => other.to_string(),
    }
}
