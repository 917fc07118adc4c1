//! The source scan behind tests/layers.rs: every `.rs` file of a tree, and the circles of
//! imports between them. The lexer is in `lex`, the reading of one file's modules, items
//! and paths in `imports`.

mod imports;
mod lex;

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::fs;
use std::path::Path;

use imports::{parse, Crate};
pub(crate) use lex::{lex, Tok};

/// Every `.rs` file under `dir` (relative to the package root), by path, with its text.
pub(crate) fn rust_files(dir: &str) -> Vec<(String, String)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<(String, String)>) {
        let entries = fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        for entry in entries {
            let path = entry.expect("a directory entry").path();
            if path.is_dir() {
                walk(root, &path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text =
                    fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                let name = path.strip_prefix(root).expect("a path under the root");
                out.push((name.to_string_lossy().replace('\\', "/"), text));
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    walk(root, &root.join(dir), &mut out);
    out.sort();
    out
}

/// Files that import from each other around a circle, and the lines that make its edges.
#[derive(Debug)]
pub(crate) struct Cycle {
    pub(crate) files: Vec<String>,
    pub(crate) edges: Vec<String>,
}

/// The circles of imports between the files of the crate whose root file is `root`. A file
/// imports from another when it names, through the crate's modules, an item defined there;
/// re-exports are followed to the file that defines the item, and a `mod` declaration is
/// not an import.
pub(crate) fn cycles(root: &str, files: &[(String, String)]) -> Vec<Cycle> {
    let index: HashMap<&str, usize> = (files.iter().enumerate())
        .map(|(n, (path, _))| (path.as_str(), n))
        .collect();
    let mut krate = Crate {
        modules: HashMap::new(),
    };
    let mut refs = Vec::new();
    let mut queue = vec![(root.to_string(), Vec::new())];
    while let Some((path, module)) = queue.pop() {
        let Some(&file) = index.get(path.as_str()) else {
            continue;
        };
        let parsed = parse(file, &path, &module, &lex(&files[file].1));
        krate.modules.extend(parsed.modules);
        refs.extend(parsed.refs);
        for (child, candidates) in parsed.submodules {
            if let Some(found) = candidates
                .into_iter()
                .find(|c| index.contains_key(c.as_str()))
            {
                queue.push((found, child));
            }
        }
    }

    // The lines behind each edge between two files.
    let mut edges: BTreeMap<(usize, usize), BTreeSet<usize>> = BTreeMap::new();
    for r in &refs {
        if let Some(to) = krate.file_of(r).filter(|&to| to != r.file) {
            edges.entry((r.file, to)).or_default().insert(r.line);
        }
    }
    let mut next = vec![Vec::new(); files.len()];
    for &(from, to) in edges.keys() {
        next[from].push(to);
    }
    let reach: Vec<HashSet<usize>> = (0..files.len())
        .map(|start| {
            let (mut seen, mut stack) = (HashSet::new(), next[start].clone());
            while let Some(at) = stack.pop() {
                if seen.insert(at) {
                    stack.extend(&next[at]);
                }
            }
            seen
        })
        .collect();

    // A file's strongly connected component: itself and the files it reaches that reach it.
    let mut placed = HashSet::new();
    let mut out = Vec::new();
    for start in 0..files.len() {
        let component: BTreeSet<usize> = (0..files.len())
            .filter(|&f| f == start || (reach[start].contains(&f) && reach[f].contains(&start)))
            .collect();
        if component.len() < 2 || placed.contains(&start) {
            continue;
        }
        placed.extend(component.iter().copied());
        let path = |f: usize| files[f].0.clone();
        let edges = (edges.iter())
            .filter(|((from, to), _)| component.contains(from) && component.contains(to))
            .flat_map(|(&(from, to), lines)| {
                lines.iter().map(move |&line| {
                    let text = files[from].1.lines().nth(line - 1).unwrap_or("").trim();
                    format!("{}:{line} -> {}: {text}", path(from), path(to))
                })
            })
            .collect();
        let files = component.into_iter().map(path).collect();
        out.push(Cycle { files, edges });
    }
    out
}
