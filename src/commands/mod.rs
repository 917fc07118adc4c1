//! One module per command: its arguments, the one library call, and what it prints.

pub mod bench;
pub mod check;
pub mod demo;
pub mod forces;
pub mod ikfk;
pub mod info;
pub mod jointmap;
pub mod map;
pub mod render;
pub mod robots;
pub mod simulate;
pub mod sweep;
pub mod traj;

/// Every `--json` answer is printed the same way: pretty JSON, one value per run.
/// The values are built from plain data (no maps with non-string keys), so
/// serialising cannot fail.
pub(crate) fn print_json<T: serde::Serialize + ?Sized>(value: &T) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("plain JSON")
    );
}
