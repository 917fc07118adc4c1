//! Shared by tests/outputs.rs and tests/map_folder.rs: the entries of a folder, the
//! temporaries a killed run leaves, and a walk over a tree.
#![allow(
    dead_code,
    reason = "each test binary uses a different part of this module"
)]

use std::collections::BTreeSet;
use std::path::Path;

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
