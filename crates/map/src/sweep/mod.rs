//! Design-parameter sweeps: many geometries evaluated over one common grid, on the GPU many
//! designs per dispatch (`shaders/sweep.wgsl`, [`crate::gpu::sweep`]), on the CPU through the
//! f64 reference. Only per-(design, layer) reductions come back; every summary field is then
//! [`crate::reduce`]'s (and, with `accel_mm_s2`, every `dynamics.*` field the summary's
//! [`crate::DynamicsSummary`]'s), so a row equals `map --summary-only [--accel A]`
//! of that design over the same grid.
//!
//! Data flow: [`spec`] (TOML: base robot, `[params]`, grid, `[objective]`, `[constraints]`) →
//! [`bounds`] (the common box) → [`batch`] (GPU or CPU) → [`results`] (results.csv, appended
//! per batch, each row with its `row_digest`) and [`state`] (sweep.json: what resuming
//! checks) → [`rank`] and [`finish`] (best.toml, [`plot`], the JSON). [`run`] drives one run
//! (resume, `--shard`); [`merge`] combines shards. Resuming compares the folder's spec with
//! this one key by key ([`changes`]: a refusal names what changed) and checks every row kept
//! ([`results`]: its swept values against the design list, its digest against its cells).

pub mod bounds;
pub mod changes;
pub mod criteria;
mod error;
pub mod fields;
pub mod finish;
pub mod merge;
pub mod params;
pub mod plot;
pub mod rank;
pub mod results;
pub mod run;
pub mod spec;
pub mod state;
mod toml_read;

pub use error::SweepError;
pub use finish::{finish, Finished};
pub use merge::merge;
pub use results::Row;
pub use run::{run, RunOptions, RunReport, RESULTS};
pub use spec::{SweepSpec, DEFAULT_MAX_DESIGNS};
pub use state::{Shard, State};
