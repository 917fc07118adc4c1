//! One file's modules, items and the paths written in it, and what those paths name in
//! the crate.

use std::collections::{HashMap, HashSet};

use super::lex::{ident, punct, Tok, Token};

/// One module, with what paths into it need: the names defined in it and brought into it.
pub(crate) struct Module {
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
pub(crate) struct Ref {
    pub(crate) file: usize,
    module: Vec<String>,
    path: Vec<String>,
    pub(crate) line: usize,
    via: Via,
}

/// What one file holds.
pub(crate) struct Parsed {
    pub(crate) modules: Vec<(Vec<String>, Module)>,
    pub(crate) refs: Vec<Ref>,
    /// Its `mod name;` declarations: the module and the two files it may live in.
    pub(crate) submodules: Vec<(Vec<String>, [String; 2])>,
}

/// Reads the file `path` (number `file`), which holds `module`. A `pub use` is a reference
/// only where the file itself uses the name too: otherwise it merely routes the name, and a
/// parent that routes its children's items would form a circle with every child using one of
/// the parent's own items.
pub(crate) fn parse(file: usize, path: &str, module: &[String], toks: &[Token]) -> Parsed {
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
pub(crate) struct Crate {
    pub(crate) modules: HashMap<Vec<String>, Module>,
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
    pub(crate) fn file_of(&self, r: &Ref) -> Option<usize> {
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
