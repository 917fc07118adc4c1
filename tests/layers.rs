//! The layering of DESIGN §4, checked on the source text so that it needs no GPU and no
//! build of anything but this test (its scanner is tests/layers_scan/): the layers point down (model < map < gpu < the binary),
//! and inside each layer no files import from each other around a circle. A circle of
//! imports is where a split into files stops meaning anything: none of its files can be
//! read, changed or tested without all the others.

mod layers_scan;

use layers_scan::{cycles, lex, rust_files, Cycle, Tok};

/// The names each layer's files must never mention: the layers above it and the crates only
/// those use.
const FORBIDDEN: &[(&str, &[&str])] = &[
    (
        "crates/model",
        &[
            "deltaspace_map",
            "deltaspace_gpu",
            "wgpu",
            "clap",
            "indicatif",
        ],
    ),
    (
        "crates/map",
        &["deltaspace_gpu", "wgpu", "clap", "indicatif"],
    ),
    ("crates/gpu", &["clap", "indicatif"]),
];

/// Each layer's source tree and its root file.
const TREES: &[(&str, &str)] = &[
    ("crates/model/src", "lib.rs"),
    ("crates/map/src", "lib.rs"),
    ("crates/gpu/src", "lib.rs"),
    ("src", "main.rs"),
];

#[test]
fn no_file_imports_a_layer_above_it() {
    let mut found = Vec::new();
    for (dir, names) in FORBIDDEN {
        for (path, text) in rust_files(dir) {
            for token in lex(&text) {
                if let Tok::Ident(name) = &token.tok {
                    if names.contains(&name.as_str()) {
                        found.push(format!("{path}:{}: {name}", token.line));
                    }
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "files that name a layer above their own:\n{}",
        found.join("\n")
    );
}

#[test]
fn no_circle_of_imports_between_files() {
    let mut report = Vec::new();
    for (dir, root) in TREES {
        for cycle in cycles(&format!("{dir}/{root}"), &rust_files(dir)) {
            report.push(format!(
                "{}\n    {}",
                cycle.files.join(", "),
                cycle.edges.join("\n    ")
            ));
        }
    }
    assert!(
        report.is_empty(),
        "files that import from each other around a circle:\n{}",
        report.join("\n")
    );
}

#[test]
fn a_planted_cycle_is_found() {
    // lib.rs routes a.rs's and b.rs's items without using them: it is in no circle.
    let lib = "mod a;\nmod b;\n\npub use a::{a, A};\npub use b::B;\n\npub const LIMIT: u32 = 3;\n";
    // a.rs reaches b.rs through a module alias from a nested group.
    let a = "use crate::{b::{self as other}, LIMIT};\n\npub struct A;\n\n\
             pub fn a() -> u32 {\n    other::twice() + LIMIT\n}\n\n\
             #[cfg(test)]\nmod tests {\n    use super::*;\n}\n";
    let b_back = "pub struct B;\n\npub fn twice() -> u32 {\n    2 * super::a::a()\n}\n";
    let b_leaf = "pub struct B;\n\npub fn twice() -> u32 {\n    2\n}\n";
    let cycles_of = |lib: &str, b: &str| {
        let files = [("lib.rs", lib), ("a.rs", a), ("b.rs", b)]
            .map(|(path, text)| (path.to_string(), text.to_string()));
        cycles("lib.rs", &files)
    };
    // `found` is one circle, through `files` along `edges`.
    let one_cycle = |found: Vec<Cycle>, files: [&str; 2], edges: [&str; 2]| {
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].files, files);
        assert_eq!(found[0].edges, edges);
    };

    one_cycle(
        cycles_of(lib, b_back),
        ["a.rs", "b.rs"],
        [
            "a.rs:6 -> b.rs: other::twice() + LIMIT",
            "b.rs:4 -> a.rs: 2 * super::a::a()",
        ],
    );
    let found = cycles_of(lib, b_leaf);
    assert!(found.is_empty(), "{found:?}");
    // A re-export the file uses itself is an import like any other.
    one_cycle(
        cycles_of(&format!("{lib}pub fn make() -> A {{\n    A\n}}\n"), b_leaf),
        ["lib.rs", "a.rs"],
        [
            "lib.rs:4 -> a.rs: pub use a::{a, A};",
            "a.rs:1 -> lib.rs: use crate::{b::{self as other}, LIMIT};",
        ],
    );
}
