//! Shared by tests/outputs.rs, tests/map_folder.rs and tests/folder_lock.rs (each with
//! `mod common`): the entries of a folder, the temporaries a killed run leaves, a walk over a
//! tree, and a CPU map into a folder.
#![allow(
    dead_code,
    reason = "each test binary uses a different part of this module"
)]

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Output;

/// The entries of `dir`, by name.
pub fn names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|err| panic!("{}: {err}", dir.display()))
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// The temporaries (`.deltaspace-*.partial`) in `dir`.
pub fn leftovers(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|name| name.starts_with(".deltaspace-") && name.ends_with(".partial"))
        .collect()
}

pub fn path_str(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Calls `each` on every file (not folder) under `dir`, and on every empty folder.
pub fn walk(dir: &Path, each: &mut dyn FnMut(&Path)) {
    let mut empty = true;
    for entry in std::fs::read_dir(dir).unwrap() {
        empty = false;
        let path = entry.unwrap().path();
        if path.is_dir() && !path.is_symlink() {
            walk(&path, each);
        } else {
            each(&path);
        }
    }
    if empty {
        each(dir);
    }
}

/// `deltaspace map --backend cpu --no-render ARGS --out OUT`.
pub fn cpu_map(out: &Path, args: &[&str]) -> Output {
    cpu_map_command(out, args)
        .output()
        .expect("the binary runs")
}

/// The command of [`cpu_map`], to start and kill.
pub fn cpu_map_command(out: &Path, args: &[&str]) -> std::process::Command {
    let out = path_str(out);
    crate::common::command(
        &[
            &["map", "--backend", "cpu", "--no-render"],
            args,
            &["--out", out],
        ]
        .concat(),
    )
}
