//! The layering of DESIGN §4, checked on the source text so that it needs no GPU and no
//! build of anything but this file: the layers point down (model < map < gpu < the binary),
//! and inside each layer no files import from each other around a circle. A circle of
//! imports is where a split into files stops meaning anything: none of its files can be
//! read, changed or tested without all the others.

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::fs;
use std::path::Path;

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

/// Every `.rs` file under `dir` (relative to the package root), by path, with its text.
fn rust_files(dir: &str) -> Vec<(String, String)> {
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

/// A token of Rust source, as far as paths and item names need it.
#[derive(Debug, PartialEq)]
enum Tok {
    Ident(String),
    /// `::`
    Sep,
    Punct(char),
}

struct Token {
    tok: Tok,
    line: usize,
}

/// Splits Rust source into identifiers, `::` and other punctuation. Comments, literals and
/// lifetimes are dropped, so that a name in a doc comment or in a message is not code.
fn lex(src: &str) -> Vec<Token> {
    let chars: Vec<char> = src.chars().collect();
    let word_char = |i: usize| {
        chars
            .get(i)
            .is_some_and(|c| c.is_alphanumeric() || *c == '_')
    };
    let mut out = Vec::new();
    let (mut i, mut line, mut counted) = (0, 1, 0);
    while i < chars.len() {
        let (start, c, next) = (i, chars[i], chars.get(i + 1).copied());
        i += 1;
        let tok = match c {
            '/' if next == Some('/') => {
                while i < chars.len() && chars[i] != '\n' {
                    i += 1;
                }
                None
            }
            '/' if next == Some('*') => {
                i = skip_block_comment(&chars, start);
                None
            }
            '"' => {
                i = skip_string(&chars, start);
                None
            }
            '\'' => {
                i = skip_quote(&chars, start);
                None
            }
            '0'..='9' => {
                let fraction = |i: usize| {
                    chars.get(i) == Some(&'.') && chars.get(i + 1).is_some_and(char::is_ascii_digit)
                };
                while word_char(i) || fraction(i) {
                    i += 1;
                }
                None
            }
            ':' if next == Some(':') => {
                i += 1;
                Some(Tok::Sep)
            }
            _ if c.is_alphabetic() || c == '_' => {
                while word_char(i) {
                    i += 1;
                }
                let word: String = chars[start..i].iter().collect();
                match (word.as_str(), chars.get(i)) {
                    ("b" | "c", Some('"')) => {
                        i = skip_string(&chars, i);
                        None
                    }
                    ("b", Some('\'')) => {
                        i = skip_quote(&chars, i);
                        None
                    }
                    ("r" | "br" | "cr", Some('"' | '#')) => match skip_raw_string(&chars, i) {
                        Some(end) => {
                            i = end;
                            None
                        }
                        None => {
                            // A raw identifier, `r#type`.
                            let from = i + 1;
                            i = from;
                            while word_char(i) {
                                i += 1;
                            }
                            Some(Tok::Ident(chars[from..i].iter().collect()))
                        }
                    },
                    _ => Some(Tok::Ident(word)),
                }
            }
            _ if c.is_whitespace() => None,
            _ => Some(Tok::Punct(c)),
        };
        if let Some(tok) = tok {
            line += chars[counted..start].iter().filter(|c| **c == '\n').count();
            counted = start;
            out.push(Token { tok, line });
        }
    }
    out
}

/// The index after the (nested) block comment that opens at `start`.
fn skip_block_comment(chars: &[char], start: usize) -> usize {
    let (mut i, mut depth) = (start, 0);
    while i < chars.len() {
        if chars[i..].starts_with(&['/', '*']) {
            depth += 1;
            i += 2;
        } else if chars[i..].starts_with(&['*', '/']) {
            depth -= 1;
            i += 2;
            if depth == 0 {
                return i;
            }
        } else {
            i += 1;
        }
    }
    i
}

/// The index after the raw string literal whose `#`s or quote start at `start`, right after
/// its `r`; `None` where that is no string but a raw identifier.
fn skip_raw_string(chars: &[char], start: usize) -> Option<usize> {
    let hashes = chars[start..].iter().take_while(|c| **c == '#').count();
    if chars.get(start + hashes) != Some(&'"') {
        return None;
    }
    let close: Vec<char> = std::iter::once('"').chain(vec!['#'; hashes]).collect();
    let end = (start + hashes + 1..chars.len()).find(|&k| chars[k..].starts_with(&close));
    Some(end.map_or(chars.len(), |k| k + close.len()))
}

/// The index after the string literal whose opening quote is at `start`.
fn skip_string(chars: &[char], start: usize) -> usize {
    let mut i = start + 1;
    while i < chars.len() {
        match chars[i] {
            '\\' => i += 2,
            '"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// The index after the char literal, lifetime or label whose quote is at `start`.
fn skip_quote(chars: &[char], start: usize) -> usize {
    match chars.get(start + 1) {
        Some('\\') => (start + 3..chars.len())
            .find(|&i| chars[i] == '\'')
            .map_or(chars.len(), |i| i + 1),
        Some(_) if chars.get(start + 2) == Some(&'\'') => start + 3,
        _ => {
            let mut i = start + 1;
            while chars
                .get(i)
                .is_some_and(|c| c.is_alphanumeric() || *c == '_')
            {
                i += 1;
            }
            i
        }
    }
}

/// The identifier at `toks[i]`, if it is one.
fn ident(toks: &[Token], i: usize) -> Option<&str> {
    match toks.get(i).map(|t| &t.tok) {
        Some(Tok::Ident(name)) => Some(name),
        _ => None,
    }
}

/// Whether `toks[i]` is the punctuation `c`.
fn punct(toks: &[Token], i: usize, c: char) -> bool {
    toks.get(i).is_some_and(|t| t.tok == Tok::Punct(c))
}

/// One module, with what paths into it need: the names defined in it and brought into it.
struct Module {
    /// The file that holds it (an inline module's is its parent's).
    file: usize,
    /// The items defined in it: `fn`, `struct`, `enum`, `trait`, `type`, `const`, `static`,
    /// `macro_rules!`.
    items: HashSet<String>,
    /// Its child modules, in files of their own or inline.
    children: HashSet<String>,
    /// Its `use` items: the name each brings in (none for a glob or `as _`) and its path.
    imports: Vec<(Option<String>, Vec<String>)>,
}

/// How a path was written.
#[derive(Clone, Copy, PartialEq)]
enum Via {
    Use,
    Glob,
    Inline,
}

/// A path written in a file, in the module it is written in.
struct Ref {
    file: usize,
    module: Vec<String>,
    path: Vec<String>,
    line: usize,
    via: Via,
}

/// What one file holds.
struct Parsed {
    modules: Vec<(Vec<String>, Module)>,
    refs: Vec<Ref>,
    /// Its `mod name;` declarations: the module and the two files it may live in.
    submodules: Vec<(Vec<String>, [String; 2])>,
}

/// Reads the file `path` (number `file`), which holds `module`. A `pub use` is a reference
/// only where the file itself uses the name too: otherwise it merely routes the name, and a
/// parent that routes its children's items would form a circle with every child using one of
/// the parent's own items.
fn parse(file: usize, path: &str, module: &[String], toks: &[Token]) -> Parsed {
    let (parent, name) = path.rsplit_once('/').unwrap_or(("", path));
    let dir = match name {
        "lib.rs" | "main.rs" | "mod.rs" => parent.to_string(),
        _ => path.trim_end_matches(".rs").to_string(),
    };
    let join = |dir: &str, name: &str| match dir {
        "" => name.to_string(),
        _ => format!("{dir}/{name}"),
    };
    let new_module = || Module {
        file,
        items: HashSet::new(),
        children: HashSet::new(),
        imports: Vec::new(),
    };
    let mut modules = HashMap::from([(module.to_vec(), new_module())]);
    // The modules open at this point (inline ones nest): path, brace depth inside, directory.
    let mut open = vec![(module.to_vec(), 0, dir)];
    let (mut refs, mut reexports, mut submodules) = (Vec::new(), Vec::new(), Vec::new());
    let mut used = HashSet::new();
    let (mut i, mut depth) = (0, 0);
    while let Some(token) = toks.get(i) {
        let (here, inside, dir) = open.last().expect("the file's own module stays open");
        let (here, inside, dir) = (here.clone(), *inside, dir.clone());
        let top = depth == inside;
        let this = modules.get_mut(&here).expect("every open module is known");
        let word = match &token.tok {
            Tok::Punct('{') => {
                depth += 1;
                None
            }
            Tok::Punct('}') => {
                depth -= 1;
                if depth < inside {
                    open.pop();
                }
                None
            }
            Tok::Ident(word) => Some(word.as_str()),
            _ => None,
        };
        i += 1;
        let Some(word) = word else { continue };
        if word == "use" {
            let public = is_public(toks, i - 1);
            let mut entries = Vec::new();
            use_tree(toks, &mut i, &[], &mut entries);
            for (alias, path, line, glob) in entries {
                if top {
                    this.imports.push((alias.clone(), path.clone()));
                }
                let via = if glob { Via::Glob } else { Via::Use };
                let module = here.clone();
                let r = Ref {
                    file,
                    module,
                    path,
                    line,
                    via,
                };
                if public {
                    reexports.push((alias, r));
                } else {
                    refs.push(r);
                }
            }
            continue;
        }
        // A module's own name in `mod name;` is no use of what `pub use name::name` routes.
        if i < 2 || ident(toks, i - 2) != Some("mod") {
            used.insert(word.to_string());
        }
        if top {
            let after = |k: usize| ident(toks, i + k);
            let defined = match word {
                "fn" | "struct" | "enum" | "trait" | "type" | "const" | "static" => {
                    match after(0) {
                        Some("mut") => after(1),
                        name => name,
                    }
                    .filter(|n| !matches!(*n, "fn" | "unsafe" | "async" | "extern" | "_"))
                }
                "macro_rules" if punct(toks, i, '!') => after(1),
                _ => None,
            };
            if let Some(name) = defined {
                this.items.insert(name.to_string());
            }
            if let ("mod", Some(name)) = (word, after(0)) {
                this.children.insert(name.to_string());
                let child = [here.as_slice(), &[name.to_string()]].concat();
                if punct(toks, i + 1, ';') {
                    let files = [format!("{name}.rs"), format!("{name}/mod.rs")];
                    submodules.push((child, files.map(|f| join(&dir, &f))));
                } else if punct(toks, i + 1, '{') {
                    open.push((child.clone(), depth + 1, join(&dir, name)));
                    modules.insert(child, new_module());
                }
            }
        }
        if toks.get(i).is_some_and(|t| t.tok == Tok::Sep) && (i < 2 || toks[i - 2].tok != Tok::Sep)
        {
            let mut path = vec![word.to_string()];
            let mut k = i;
            while let (Some(Tok::Sep), Some(next)) =
                (toks.get(k).map(|t| &t.tok), ident(toks, k + 1))
            {
                path.push(next.to_string());
                k += 2;
            }
            let (module, line) = (here, token.line);
            refs.push(Ref {
                file,
                module,
                path,
                line,
                via: Via::Inline,
            });
        }
    }
    refs.extend(
        reexports
            .into_iter()
            .filter(|(alias, _)| alias.as_ref().is_some_and(|a| used.contains(a)))
            .map(|(_, r)| r),
    );
    Parsed {
        modules: modules.into_iter().collect(),
        refs,
        submodules,
    }
}

/// What one path of a `use` item brings in: the name (none for a glob or `as _`), the path,
/// its line, and whether it is a glob.
type UseEntry = (Option<String>, Vec<String>, usize, bool);

/// Whether the `use` at `toks[at]` is `pub`, `pub(crate)` or the like: a re-export.
fn is_public(toks: &[Token], at: usize) -> bool {
    let Some(before) = at.checked_sub(1) else {
        return false;
    };
    ident(toks, before) == Some("pub")
        || (punct(toks, before, ')')
            && (0..before)
                .rev()
                .find(|&k| punct(toks, k, '('))
                .is_some_and(|k| k > 0 && ident(toks, k - 1) == Some("pub")))
}

/// Reads one use tree (`a::b::{c, d::*, e as f, self}`) from `toks[*i]` into `out`, leaving
/// `*i` after it.
fn use_tree(toks: &[Token], i: &mut usize, prefix: &[String], out: &mut Vec<UseEntry>) {
    let mut path = prefix.to_vec();
    let mut alias = None;
    let mut line = toks.get(*i).map_or(0, |t| t.line);
    while let Some(token) = toks.get(*i) {
        match &token.tok {
            Tok::Sep => {}
            Tok::Ident(word) if word == "as" => {
                alias = Some(ident(toks, *i + 1).unwrap_or("_").to_string());
                *i += 2;
                break;
            }
            Tok::Ident(word) => {
                path.push(word.clone());
                line = token.line;
            }
            Tok::Punct('*') => {
                *i += 1;
                out.push((None, path, token.line, true));
                return;
            }
            Tok::Punct('{') => {
                *i += 1;
                while toks.get(*i).is_some_and(|t| t.tok != Tok::Punct('}')) {
                    use_tree(toks, i, &path, out);
                    if punct(toks, *i, ',') {
                        *i += 1;
                    }
                }
                *i += 1;
                return;
            }
            _ => break,
        }
        *i += 1;
    }
    if path.last().is_some_and(|s| s == "self") {
        path.pop();
    }
    let alias = alias.or_else(|| path.last().cloned()).filter(|a| a != "_");
    if !path.is_empty() {
        out.push((alias, path, line, false));
    }
}

/// What a path names: an item (in the file that defines it) or a module.
enum Target {
    Item(usize),
    Module(Vec<String>),
}

/// How deep re-exports may chain before a path counts as unresolved (it guards against
/// imports that name each other).
const MAX_HOPS: usize = 16;

/// The modules of one crate by path (`[]` is its root).
struct Crate {
    modules: HashMap<Vec<String>, Module>,
}

impl Crate {
    /// What `path`, written in module `from`, names; `None` for a path out of the crate.
    fn resolve(&self, from: &[String], path: &[String], hops: usize) -> Option<Target> {
        let mut target = Target::Module(from.to_vec());
        for (k, segment) in path.iter().enumerate() {
            // Past an item, the rest of the path are its members (`Type::new`, a variant).
            let Target::Module(module) = &target else {
                break;
            };
            target = match segment.as_str() {
                "crate" if k == 0 => Target::Module(Vec::new()),
                "self" if k == 0 => continue,
                "super" => Target::Module(module.split_last()?.1.to_vec()),
                name => self.lookup(module, name, hops + 1)?,
            };
        }
        Some(target)
    }

    /// What `name` names in `module`: an item defined there, a child, or what it imports.
    fn lookup(&self, module: &[String], name: &str, hops: usize) -> Option<Target> {
        let found = self.modules.get(module).filter(|_| hops < MAX_HOPS)?;
        if found.items.contains(name) {
            return Some(Target::Item(found.file));
        }
        if found.children.contains(name) {
            return Some(Target::Module([module, &[name.to_string()]].concat()));
        }
        let imported = |(alias, path): &(Option<String>, Vec<String>)| {
            (alias.as_deref() == Some(name))
                .then(|| self.resolve(module, path, hops))
                .flatten()
        };
        let globbed = |(alias, path): &(Option<String>, Vec<String>)| match alias {
            None => match self.resolve(module, path, hops)? {
                Target::Module(inner) if inner != module => self.lookup(&inner, name, hops + 1),
                _ => None,
            },
            Some(_) => None,
        };
        (found.imports.iter().find_map(imported)).or_else(|| found.imports.iter().find_map(globbed))
    }

    /// The file a reference lands in, where it names something of this crate.
    fn file_of(&self, r: &Ref) -> Option<usize> {
        let first = r.path.first()?.as_str();
        // An inline path from a name in scope counts only where that name is a module of
        // the crate: any other is a type, a variant or another crate.
        if r.via == Via::Inline
            && !matches!(first, "crate" | "self" | "super")
            && !matches!(self.lookup(&r.module, first, 0), Some(Target::Module(_)))
        {
            return None;
        }
        match self.resolve(&r.module, &r.path, 0)? {
            Target::Item(file) => Some(file),
            // A glob brings in a module's own items, if it defines any.
            Target::Module(module) if r.via == Via::Glob => {
                let module = self.modules.get(&module)?;
                (!module.items.is_empty()).then_some(module.file)
            }
            Target::Module(_) => None,
        }
    }
}

/// Files that import from each other around a circle, and the lines that make its edges.
#[derive(Debug)]
struct Cycle {
    files: Vec<String>,
    edges: Vec<String>,
}

/// The circles of imports between the files of the crate whose root file is `root`. A file
/// imports from another when it names, through the crate's modules, an item defined there;
/// re-exports are followed to the file that defines the item, and a `mod` declaration is
/// not an import.
fn cycles(root: &str, files: &[(String, String)]) -> Vec<Cycle> {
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
