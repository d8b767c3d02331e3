//! The crate as its source declares it: the module tree (from `src/lib.rs` and `src/main.rs`
//! through every `mod`), what each module defines and imports, and every reference one file
//! makes to the crate's modules, resolved to the file that defines what it names.
//!
//! A reference is a `use` entry (grouped `use crate::{a, b::c}` and multi-line groups
//! included, `pub use` too) or a path in code (`crate::fem::Model::new`, `super::bones::x`,
//! `self::y`, or a path that starts with a submodule's or an imported module's name). Paths are
//! resolved the way rustc resolves them, as far as the checks need: through submodules, the
//! items a module defines, its imports (so `crate::fem::Model` lands in `fem/mesh.rs`, where
//! `fem/mod.rs` re-exports it from) and its glob imports. A name that is none of these (an enum
//! variant, a macro) stops the walk at the module reached so far.
//!
//! What this reading cannot see: a method called on a value whose type has an `impl` block in
//! another file (`elbow.full_model()` reaches `model/fe/full.rs` without naming it), what a
//! macro expands to, and a trait a `pub use` both re-exports and calls methods of.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::source::{opening_doc, tokenize, Tok, Token};

/// The binary and the library are two crates: `crate::` means the one a file belongs to, and
/// the binary reaches the library as `elbow_effort::`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Krate {
    Lib,
    Bin,
}

pub struct Module {
    /// From the crate root: `["fem", "mesh"]`; the library's root is `[]`, the binary's
    /// `["main"]`.
    pub path: Vec<String>,
    pub krate: Krate,
    /// The file it is written in (an inline `mod tests { … }` shares its parent's).
    pub file: usize,
    pub parent: Option<usize>,
    pub children: BTreeMap<String, usize>,
    /// Names of the items it defines: functions, types, traits, constants, statics, macros.
    pub items: BTreeSet<String>,
    /// Names its `use` declarations bind, each to the path it names (as written there).
    pub imports: BTreeMap<String, Vec<String>>,
    /// Paths of its glob imports (`use x::*`).
    pub globs: Vec<Vec<String>>,
}

pub struct SourceFile {
    /// Relative to the package: `src/fem/mesh.rs`.
    pub path: PathBuf,
    /// The module this file is (not its inline children).
    pub module: usize,
    pub doc: Vec<(usize, String)>,
    pub tokens: Vec<Token>,
    /// The innermost module of each token.
    scope: Vec<usize>,
    /// Token ranges of its `use` declarations (from `use` to `;`).
    uses: Vec<UseDecl>,
    /// Identifiers of its code outside `use` declarations.
    words: BTreeSet<String>,
}

struct UseDecl {
    module: usize,
    public: bool,
    range: std::ops::Range<usize>,
    entries: Vec<UseEntry>,
}

struct UseEntry {
    path: Vec<String>,
    /// The name it binds (`None` for a glob or `as _`).
    name: Option<String>,
    glob: bool,
    line: usize,
}

/// One reference from a file to a module of the crate.
pub struct Reference {
    pub file: usize,
    pub line: usize,
    /// The path as written.
    pub text: String,
    /// The module whose file defines what the path names.
    pub target: usize,
    /// A `pub use` that only passes a name on (the file's own code never says it): the facade
    /// of a `mod.rs`. It is a dependency of the module, but not a use of the file.
    pub reexport_only: bool,
}

pub struct Crate {
    pub root: PathBuf,
    pub modules: Vec<Module>,
    pub files: Vec<SourceFile>,
    pub lib_root: usize,
    pub bin_root: usize,
    pub references: Vec<Reference>,
}

const KEYWORDS: &[&str] = &[
    "as", "async", "await", "const", "crate", "dyn", "enum", "extern", "fn", "for", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self", "static",
    "struct", "super", "trait", "type", "unsafe", "use", "where", "while", "union",
];

impl Crate {
    /// Reads `src/lib.rs`, `src/main.rs` and every file their `mod` declarations reach.
    pub fn read(root: &Path) -> Crate {
        let mut c = Crate {
            root: root.to_path_buf(),
            modules: Vec::new(),
            files: Vec::new(),
            lib_root: 0,
            bin_root: 0,
            references: Vec::new(),
        };
        c.lib_root = c.add_file(Path::new("src/lib.rs"), Vec::new(), Krate::Lib, None);
        c.bin_root = c.add_file(
            Path::new("src/main.rs"),
            vec!["main".to_string()],
            Krate::Bin,
            None,
        );
        c.references = (0..c.files.len())
            .flat_map(|f| c.references_of(f))
            .collect();
        c
    }

    /// Parses one file as module `path`; declares its submodules and parses their files.
    fn add_file(
        &mut self,
        rel: &Path,
        path: Vec<String>,
        krate: Krate,
        parent: Option<usize>,
    ) -> usize {
        let text = std::fs::read_to_string(self.root.join(rel))
            .unwrap_or_else(|e| panic!("{}: {e}", rel.display()));
        let file = self.files.len();
        let module = self.modules.len();
        self.modules.push(Module {
            path,
            krate,
            file,
            parent,
            children: BTreeMap::new(),
            items: BTreeSet::new(),
            imports: BTreeMap::new(),
            globs: Vec::new(),
        });
        let tokens = tokenize(&text);
        self.files.push(SourceFile {
            path: rel.to_path_buf(),
            module,
            doc: opening_doc(&text),
            tokens: Vec::new(),
            scope: Vec::new(),
            uses: Vec::new(),
            words: BTreeSet::new(),
        });

        // Submodule files live beside a `mod.rs`, `lib.rs` or `main.rs`, and in a folder named
        // after any other file.
        let stem = rel.file_stem().unwrap().to_str().unwrap();
        let base_dir = if matches!(stem, "mod" | "lib" | "main") {
            rel.parent().unwrap().to_path_buf()
        } else {
            rel.with_extension("")
        };

        let mut scope = vec![(module, 0usize, base_dir)];
        let mut depth = 0usize;
        let mut token_scope = Vec::with_capacity(tokens.len());
        let mut uses = Vec::new();
        let mut file_mods = Vec::new();
        let mut i = 0;
        while i < tokens.len() {
            let (current, scope_depth, dir) = scope.last().cloned().unwrap();
            token_scope.push(current);
            let t = &tokens[i];
            let next = |k: usize| tokens.get(i + k);
            let at_module_level = depth == scope_depth;
            if t.is_punct("{") {
                depth += 1;
            } else if t.is_punct("}") {
                depth -= 1;
                if scope.len() > 1 && depth < scope_depth {
                    scope.pop();
                }
            } else if t.is_punct("#")
                && next(1).is_some_and(|n| n.is_punct("["))
                && next(2).is_some_and(|n| n.is_ident("path"))
            {
                panic!(
                    "{}:{}: #[path] is not supported by these checks",
                    rel.display(),
                    t.line
                );
            } else if t.is_ident("use") {
                let end = (i..tokens.len())
                    .find(|&k| tokens[k].is_punct(";"))
                    .expect("a use declaration ends");
                let mut entries = Vec::new();
                let mut k = i + 1;
                if tokens[k].is_punct("::") {
                    k += 1;
                }
                use_tree(&tokens, &mut k, Vec::new(), &mut entries);
                let m = &mut self.modules[current];
                for e in &entries {
                    if e.glob {
                        m.globs.push(e.path.clone());
                    } else if let Some(name) = &e.name {
                        m.imports.insert(name.clone(), e.path.clone());
                    }
                }
                uses.push(UseDecl {
                    module: current,
                    public: is_public(&tokens, i),
                    range: i..end + 1,
                    entries,
                });
                for _ in i + 1..=end {
                    token_scope.push(current);
                }
                i = end + 1;
                continue;
            } else if at_module_level && t.is_ident("mod") {
                if let (Some(name), Some(after)) = (next(1).and_then(Token::ident), next(2)) {
                    let mut child_path = self.modules[current].path.clone();
                    child_path.push(name.to_string());
                    if after.is_punct(";") {
                        file_mods.push((current, name.to_string(), child_path, dir.join(name)));
                    } else if after.is_punct("{") {
                        let child = self.modules.len();
                        self.modules.push(Module {
                            path: child_path,
                            krate,
                            file,
                            parent: Some(current),
                            children: BTreeMap::new(),
                            items: BTreeSet::new(),
                            imports: BTreeMap::new(),
                            globs: Vec::new(),
                        });
                        self.modules[current]
                            .children
                            .insert(name.to_string(), child);
                        token_scope.push(current);
                        token_scope.push(current);
                        depth += 1;
                        scope.push((child, depth, dir.join(name)));
                        i += 3;
                        continue;
                    }
                }
            } else if at_module_level {
                if let Some(name) = item_name(&tokens, i) {
                    self.modules[current].items.insert(name);
                }
            }
            i += 1;
        }

        let in_uses: BTreeSet<usize> = uses.iter().flat_map(|u| u.range.clone()).collect();
        let words = tokens
            .iter()
            .enumerate()
            .filter(|(k, _)| !in_uses.contains(k))
            .filter_map(|(_, t)| t.ident().map(str::to_string))
            .collect();
        let f = &mut self.files[file];
        f.tokens = tokens;
        f.scope = token_scope;
        f.uses = uses;
        f.words = words;

        for (owner, name, child_path, stem_path) in file_mods {
            let as_file = stem_path.with_extension("rs");
            let as_dir = stem_path.join("mod.rs");
            let child_rel = match (
                self.root.join(&as_file).exists(),
                self.root.join(&as_dir).exists(),
            ) {
                (true, false) => as_file,
                (false, true) => as_dir,
                _ => panic!(
                    "{}: `mod {name};` needs exactly one of {} and {}",
                    rel.display(),
                    as_file.display(),
                    as_dir.display()
                ),
            };
            let child = self.add_file(&child_rel, child_path, krate, Some(owner));
            self.modules[owner].children.insert(name, child);
        }
        module
    }

    /// Where a path's first segment takes it, seen from module `from`: the module it starts in
    /// and the rest of the path; `None` for a path outside the crate (std, a dependency, a
    /// local type).
    fn start(&self, from: usize, path: &[String], depth: usize) -> Option<(usize, Vec<String>)> {
        let first = path.first()?;
        let m = &self.modules[from];
        let rest = path[1..].to_vec();
        if depth > 16 {
            return None;
        }
        match first.as_str() {
            "crate" => Some((self.crate_root(from), rest)),
            "self" => Some((from, rest)),
            "super" => {
                let mut module = m.parent?;
                let mut rest = rest;
                while rest.first().is_some_and(|s| s == "super") {
                    module = self.modules[module].parent?;
                    rest.remove(0);
                }
                Some((module, rest))
            }
            "elbow_effort" if m.krate == Krate::Bin => Some((self.lib_root, rest)),
            name => {
                if let Some(&child) = m.children.get(name) {
                    return Some((child, rest));
                }
                if let Some(target) = m.imports.get(name) {
                    // `use serde;` names the dependency itself.
                    if target.len() == 1 && target[0] == *name {
                        return None;
                    }
                    let (module, mut inner) = self.start(from, target, depth + 1)?;
                    inner.extend(rest);
                    return Some((module, inner));
                }
                for glob in &m.globs {
                    let Some((gm, gpath)) = self.start(from, glob, depth + 1) else {
                        continue;
                    };
                    let g = self.walk(gm, &gpath, depth + 1);
                    let gmod = &self.modules[g];
                    if gmod.children.contains_key(name)
                        || gmod.items.contains(name)
                        || gmod.imports.contains_key(name)
                    {
                        return Some((g, path.to_vec()));
                    }
                }
                None
            }
        }
    }

    fn crate_root(&self, mut module: usize) -> usize {
        while let Some(p) = self.modules[module].parent {
            module = p;
        }
        module
    }

    /// The module whose file defines what `path` names, walking from `module`.
    fn walk(&self, mut module: usize, path: &[String], depth: usize) -> usize {
        for (k, segment) in path.iter().enumerate() {
            let m = &self.modules[module];
            if let Some(&child) = m.children.get(segment) {
                module = child;
                continue;
            }
            if m.items.contains(segment) || depth > 16 {
                return module;
            }
            let onward = |start: Option<(usize, Vec<String>)>| {
                start.map(|(from, mut p)| {
                    p.extend(path[k + 1..].iter().cloned());
                    self.walk(from, &p, depth + 1)
                })
            };
            if let Some(target) = m.imports.get(segment) {
                return onward(self.start(module, target, depth + 1)).unwrap_or(module);
            }
            for glob in &m.globs {
                let Some((gm, gpath)) = self.start(module, glob, depth + 1) else {
                    continue;
                };
                let g = self.walk(gm, &gpath, depth + 1);
                let gmod = &self.modules[g];
                if gmod.children.contains_key(segment)
                    || gmod.items.contains(segment)
                    || gmod.imports.contains_key(segment)
                {
                    return self.walk(g, &path[k..], depth + 1);
                }
            }
            return module;
        }
        module
    }

    fn resolve(&self, from: usize, path: &[String]) -> Option<usize> {
        let (module, rest) = self.start(from, path, 0)?;
        Some(self.walk(module, &rest, 0))
    }

    /// Every reference file `f` makes to a module of the crate (its own included).
    fn references_of(&self, f: usize) -> Vec<Reference> {
        let file = &self.files[f];
        let mut out = Vec::new();
        for decl in &file.uses {
            for e in &decl.entries {
                let Some(target) = self.resolve(decl.module, &e.path) else {
                    continue;
                };
                let passed_on = match &e.name {
                    Some(name) => !file.words.contains(name),
                    None => true,
                };
                out.push(Reference {
                    file: f,
                    line: e.line,
                    text: e.path.join("::"),
                    target,
                    reexport_only: decl.public && passed_on,
                });
            }
        }
        let in_uses: BTreeSet<usize> = file.uses.iter().flat_map(|u| u.range.clone()).collect();
        let t = &file.tokens;
        let mut i = 0;
        while i + 2 < t.len() {
            let starts_path = !in_uses.contains(&i)
                && t[i].ident().is_some()
                && t[i + 1].is_punct("::")
                && t[i + 2].ident().is_some()
                && !(i > 0 && t[i - 1].is_punct("::"));
            if !starts_path {
                i += 1;
                continue;
            }
            let mut path = vec![t[i].ident().unwrap().to_string()];
            let mut k = i + 1;
            while k + 1 < t.len() && t[k].is_punct("::") {
                match t[k + 1].ident() {
                    Some(s) => path.push(s.to_string()),
                    None => break,
                }
                k += 2;
            }
            if let Some(target) = self.resolve(file.scope[i], &path) {
                out.push(Reference {
                    file: f,
                    line: t[i].line,
                    text: path.join("::"),
                    target,
                    reexport_only: false,
                });
            }
            i = k;
        }
        out
    }

    pub fn module_name(&self, module: usize) -> String {
        let path = &self.modules[module].path;
        if path.is_empty() {
            "crate".to_string()
        } else {
            path.join("::")
        }
    }

    /// The top-level module a module belongs to (`main` for the binary); `None` for the
    /// library's root.
    pub fn top(&self, module: usize) -> Option<&str> {
        self.modules[module].path.first().map(String::as_str)
    }

    /// The module at `path` (as `fem::mesh`), if there is one.
    pub fn module_at(&self, path: &str) -> Option<usize> {
        let segments: Vec<&str> = path.split("::").collect();
        (0..self.modules.len()).find(|&m| {
            (self.modules[m].krate == Krate::Lib && self.modules[m].path == segments)
                || (path == "main" && m == self.bin_root)
        })
    }

    /// Whether `module` is `ancestor` or inside it.
    pub fn within(&self, module: usize, ancestor: usize) -> bool {
        let mut m = Some(module);
        while let Some(k) = m {
            if k == ancestor {
                return true;
            }
            m = self.modules[k].parent;
        }
        false
    }

    pub fn file_of(&self, module: usize) -> usize {
        self.modules[module].file
    }

    pub fn display(&self, r: &Reference) -> String {
        format!(
            "{}:{}: `{}`",
            self.files[r.file].path.display(),
            r.line,
            r.text
        )
    }
}

/// Whether the declaration starting at `i` is `pub` (in any of its forms).
fn is_public(tokens: &[Token], i: usize) -> bool {
    if i == 0 {
        return false;
    }
    let prev = &tokens[i - 1];
    if prev.is_ident("pub") {
        return true;
    }
    if prev.is_punct(")") {
        if let Some(open) = (0..i - 1).rev().find(|&k| tokens[k].is_punct("(")) {
            return open > 0 && tokens[open - 1].is_ident("pub");
        }
    }
    false
}

/// The name the item starting with the keyword at `i` defines, if it is one.
fn item_name(tokens: &[Token], i: usize) -> Option<String> {
    let t = &tokens[i];
    let kind = t.ident()?;
    let mut k = i + 1;
    match kind {
        "fn" | "struct" | "enum" | "union" | "trait" | "type" | "const" | "static" => {
            if kind == "static" && tokens.get(k)?.is_ident("mut") {
                k += 1;
            }
            // `union` is a keyword only before a name and a body.
            let body = tokens
                .get(k + 1)
                .is_some_and(|n| n.is_punct("{") || n.is_punct("<"));
            if kind == "union" && !body {
                return None;
            }
        }
        "macro_rules" => {
            if !tokens.get(k)?.is_punct("!") {
                return None;
            }
            k += 1;
        }
        _ => return None,
    }
    let name = tokens.get(k)?.ident()?;
    (!KEYWORDS.contains(&name)).then(|| name.to_string())
}

/// Flattens the use tree at `k` into its entries, each with the full path it names.
fn use_tree(tokens: &[Token], k: &mut usize, mut prefix: Vec<String>, out: &mut Vec<UseEntry>) {
    loop {
        let t = &tokens[*k];
        match &t.tok {
            Tok::Ident(name) if tokens[*k + 1].is_punct("::") => {
                prefix.push(name.clone());
                *k += 2;
            }
            Tok::Ident(name) => {
                *k += 1;
                let mut bound = if name == "self" {
                    prefix.last().cloned()
                } else {
                    Some(name.clone())
                };
                if tokens[*k].is_ident("as") {
                    bound = tokens[*k + 1].ident().map(str::to_string);
                    *k += 2;
                }
                let mut path = prefix.clone();
                if name != "self" {
                    path.push(name.clone());
                }
                let name = bound.filter(|b| b != "_");
                out.push(UseEntry {
                    path,
                    name,
                    glob: false,
                    line: t.line,
                });
                return;
            }
            Tok::Punct("*") => {
                *k += 1;
                out.push(UseEntry {
                    path: prefix,
                    name: None,
                    glob: true,
                    line: t.line,
                });
                return;
            }
            Tok::Punct("{") => {
                *k += 1;
                loop {
                    if tokens[*k].is_punct("}") {
                        *k += 1;
                        return;
                    }
                    use_tree(tokens, k, prefix.clone(), out);
                    if tokens[*k].is_punct(",") {
                        *k += 1;
                    }
                }
            }
            _ => panic!(
                "line {}: unexpected {:?} in a use declaration",
                t.line, t.tok
            ),
        }
    }
}
