//! Shared by tests/hardening.rs and tests/hardening_inputs.rs: a refused run and a file
//! written for a test. The including test file declares `mod common;` beside this module.
#![allow(
    dead_code,
    reason = "each test binary uses a different part of this module"
)]

use std::path::Path;

use crate::common::stderr;

/// A run that must fail with exit 1 and name each of `needles` on stderr.
#[track_caller]
pub fn refused(output: std::process::Output, needles: &[&str]) {
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    for needle in needles {
        // Rust writes NaN where a user types nan.
        let found = err.to_lowercase().contains(&needle.to_lowercase());
        assert!(found, "{needle:?} not in: {err}");
    }
}

pub fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// `map` on the CPU at 20 mm without figures into `out`: a quick run to add flags to.
pub fn quick_map(out: &str) -> [&str; 8] {
    [
        "map",
        "--backend",
        "cpu",
        "--step",
        "20",
        "--no-render",
        "--out",
        out,
    ]
}
