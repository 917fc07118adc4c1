//! The built `simulate` run in a test's folder: the seed's pick, files written there, a
//! run or a batch and its report (tests/simulate_inputs.rs, tests/simulate_gains.rs).
#![allow(
    dead_code,
    reason = "each test file uses a different part of this module"
)]

use std::path::Path;

use crate::common::{self, Run};

/// The seed's pick at 2 g, two points.
pub const PICK: &str = "planner = \"trapezoid\"\nmode = \"linear\"\noffset = [0, 0, 70]\n\
                    points = [[-60, 40, 335], [-40, -90, 335]]\nv_max = 1000\na_max = 19620\n";

pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// `deltaspace simulate ARGS --out DIR/out` in `dir`.
pub fn simulate(dir: &Path, args: &[&str]) -> Run {
    let out = dir.join("out").display().to_string();
    let base = ["simulate", "--out", out.as_str()];
    common::run_cli(dir, &[&base[..], args].concat(), "")
}

/// `deltaspace simulate --batch SPEC --backend cpu ARGS --out DIR/batch` in `dir`.
pub fn batch(dir: &Path, spec: &str, args: &[&str]) -> Run {
    let out = dir.join("batch").display().to_string();
    let base = [
        "simulate",
        "--batch",
        spec,
        "--backend",
        "cpu",
        "--out",
        out.as_str(),
    ];
    common::run_cli(dir, &[&base[..], args].concat(), "")
}

pub fn report(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("out/report.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}
