//! What the repository's files promise, checked without running anything: the crate map of
//! `src/lib.rs` held true on the source (here), and the Dockerfile's build context
//! ([`dockerfile`]).
//!
//! - The map's bullets are the layers, top down; a module may reach only modules of lower
//!   layers, and no file of `cli` reaches `http`.
//! - Every module's opening doc says what it depends on in one checked sentence,
//!   `Depends on: `a`, `b::c`.` (or `Depends on: nothing in the crate.`): exactly the modules
//!   outside itself that its files use. Every top-level module has one; a submodule may. An
//!   entry covers the module it names and everything inside it.
//! - No two files of `src/` import each other, directly or through others.
//! - The numeric core and the domain layers never reach for the HTTP stack or the async
//!   runtime; only `http` imports axum; only the binary prints.
//!
//! The source is read by [`tree::Crate`]: tokens without comments and literals, every `use`
//! (grouped, multi-line, `pub use`) and every path in code, resolved to the file that defines
//! what it names.

mod dockerfile;
mod source;
mod tree;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::LazyLock;

use tree::{Crate, Reference};

static CRATE: LazyLock<Crate> =
    LazyLock::new(|| Crate::read(Path::new(env!("CARGO_MANIFEST_DIR"))));

/// The sentence every module doc states its dependencies with.
const DEPENDS_ON: &str = "Depends on:";

/// The layers of the crate map, top down: one per bullet of the list that follows the
/// paragraph starting "Crate map" in `src/lib.rs`, each the modules named (in backticks)
/// before the bullet's dash.
fn layers(c: &Crate) -> Vec<Vec<String>> {
    let doc = &c.files[c.file_of(c.lib_root)].doc;
    let start = doc
        .iter()
        .position(|(_, l)| l.starts_with("Crate map"))
        .expect("src/lib.rs's doc has a paragraph starting \"Crate map\"");
    let mut layers = Vec::new();
    let mut in_list = false;
    for (n, line) in &doc[start..] {
        if let Some(bullet) = line.strip_prefix("- ") {
            in_list = true;
            let (head, _) = bullet.split_once(" — ").unwrap_or_else(|| {
                panic!("src/lib.rs:{n}: a layer's bullet names its modules before \" — \"")
            });
            layers.push(code_spans(head).map(str::to_string).collect());
        } else if in_list && !line.starts_with("  ") {
            break;
        }
    }
    layers
}

/// The texts between backticks.
fn code_spans(text: &str) -> impl Iterator<Item = &str> {
    text.split('`').skip(1).step_by(2)
}

/// How low a top-level module sits: its layer's index (0 at the top).
fn layer_of(layers: &[Vec<String>], top: &str) -> usize {
    layers
        .iter()
        .position(|l| l.iter().any(|m| m == top))
        .unwrap_or_else(|| panic!("`{top}` is not in the crate map of src/lib.rs"))
}

/// The top-level modules: `main` and every module `src/lib.rs` declares.
fn top_level(c: &Crate) -> Vec<usize> {
    let mut tops: Vec<usize> = c.modules[c.lib_root].children.values().copied().collect();
    tops.insert(0, c.bin_root);
    tops
}

/// A module's statement of what it depends on: the line it starts on and the modules it names
/// (empty for "nothing in the crate").
struct Statement {
    line: usize,
    entries: Vec<usize>,
}

/// The `Depends on:` sentence of the doc of `module`'s file, if it has one; an error if it has
/// one that does not parse or names something that is not a module outside it.
fn statement(c: &Crate, module: usize) -> Result<Option<Statement>, String> {
    let file = &c.files[c.file_of(module)];
    let place = |n: usize| format!("{}:{n}", file.path.display());
    let mut found = None;
    for (k, (n, line)) in file.doc.iter().enumerate() {
        // The sentence itself, not a mention of it in backticks.
        let Some(at) = line
            .match_indices(DEPENDS_ON)
            .map(|(at, _)| at)
            .find(|&at| !line[..at].ends_with('`'))
        else {
            continue;
        };
        if found.is_some() {
            return Err(format!("{}: a second `{DEPENDS_ON}`", place(*n)));
        }
        let mut text = line[at + DEPENDS_ON.len()..].to_string();
        for (_, more) in &file.doc[k + 1..] {
            text.push(' ');
            text.push_str(more);
        }
        let chars: Vec<char> = text.chars().collect();
        let end = (0..chars.len())
            .find(|&i| chars[i] == '.' && chars.get(i + 1).is_none_or(|c| *c == ' '))
            .ok_or_else(|| format!("{}: `{DEPENDS_ON}` ends with a full stop", place(*n)))?;
        let sentence: String = chars[..end].iter().collect();
        let mut entries = Vec::new();
        for span in code_spans(&sentence) {
            let name = span.strip_prefix("crate::").unwrap_or(span);
            let target = match name.strip_prefix("super::") {
                Some(rest) => c.modules[module]
                    .parent
                    .and_then(|p| c.module_at(&format!("{}::{rest}", c.module_name(p)))),
                None => c.module_at(name),
            };
            let target = target
                .ok_or_else(|| format!("{}: `{span}` is not a module of the crate", place(*n)))?;
            if c.within(target, module) {
                return Err(format!(
                    "{}: `{span}` is inside the module itself",
                    place(*n)
                ));
            }
            entries.push(target);
        }
        let nothing = sentence.trim_start().starts_with("nothing in the crate");
        if entries.is_empty() != nothing {
            return Err(format!(
                "{}: `{DEPENDS_ON}` names modules in backticks, or says \"nothing in the crate\" \
                 and names none",
                place(*n)
            ));
        }
        found = Some(Statement { line: *n, entries });
    }
    Ok(found)
}

/// The references from the files of `module` (inline submodules and submodule files included)
/// to modules outside it.
fn outgoing(c: &Crate, module: usize) -> impl Iterator<Item = &Reference> {
    c.references
        .iter()
        .filter(move |r| c.within(c.files[r.file].module, module) && !c.within(r.target, module))
}

/// The files of the top-level modules `tops` (`main` for the binary).
fn files_of<'c>(c: &'c Crate, tops: &'c [&str]) -> impl Iterator<Item = usize> + 'c {
    (0..c.files.len()).filter(move |&f| c.top(c.files[f].module).is_some_and(|t| tops.contains(&t)))
}

/// `file:line: word` for every token of `tops`' code that is one of `words`.
fn words_in(c: &Crate, tops: &[&str], words: &[&str]) -> Vec<String> {
    let mut found = Vec::new();
    for f in files_of(c, tops) {
        for t in &c.files[f].tokens {
            if let Some(w) = t.ident().filter(|w| words.contains(w)) {
                found.push(format!("{}:{}: `{w}`", c.files[f].path.display(), t.line));
            }
        }
    }
    found
}

/// `file:line: path` for every reference from `tops` into one of `modules`.
fn references_into(c: &Crate, tops: &[&str], modules: &[&str]) -> Vec<String> {
    let from: BTreeSet<usize> = files_of(c, tops).collect();
    c.references
        .iter()
        .filter(|r| from.contains(&r.file))
        .filter(|r| c.top(r.target).is_some_and(|t| modules.contains(&t)))
        .map(|r| c.display(r))
        .collect()
}

#[test]
fn the_crate_map_names_every_module_once() {
    let c = &*CRATE;
    let named: Vec<String> = layers(c).concat();
    let unique: BTreeSet<&String> = named.iter().collect();
    assert_eq!(unique.len(), named.len(), "a module named twice: {named:?}");
    let modules: BTreeSet<String> = top_level(c).iter().map(|&m| c.module_name(m)).collect();
    let named: BTreeSet<String> = named.into_iter().collect();
    assert_eq!(
        named, modules,
        "the crate map of src/lib.rs against its `mod`s"
    );
}

#[test]
fn every_top_level_module_states_what_it_depends_on_and_it_is_below_it() {
    let c = &*CRATE;
    let layers = layers(c);
    let mut problems = Vec::new();
    for m in top_level(c) {
        let name = c.module_name(m);
        let file = c.files[c.file_of(m)].path.display();
        match statement(c, m) {
            Err(e) => problems.push(e),
            Ok(None) => problems.push(format!("{file}: the doc of `{name}` has no `{DEPENDS_ON}`")),
            Ok(Some(s)) => {
                for &e in &s.entries {
                    let dep = c.top(e).unwrap();
                    if layer_of(&layers, dep) <= layer_of(&layers, &name) {
                        problems.push(format!(
                            "{file}:{}: `{name}` says it depends on `{}`, which is not below it \
                             in the crate map",
                            s.line,
                            c.module_name(e)
                        ));
                    }
                }
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

#[test]
fn no_module_reaches_a_module_that_is_not_below_it() {
    let c = &*CRATE;
    let layers = layers(c);
    let mut problems = Vec::new();
    for m in top_level(c) {
        let name = c.module_name(m);
        for r in outgoing(c, m) {
            let Some(dep) = c.top(r.target) else {
                problems.push(format!("{} reaches the crate root", c.display(r)));
                continue;
            };
            if layer_of(&layers, dep) <= layer_of(&layers, &name) {
                problems.push(format!(
                    "{} — `{name}` reaches `{}`, which is not below it in the crate map",
                    c.display(r),
                    c.module_name(r.target)
                ));
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

#[test]
fn cli_imports_nothing_from_http() {
    let found = references_into(&CRATE, &["cli"], &["http"]);
    assert!(found.is_empty(), "cli reaches http:\n{}", found.join("\n"));
}

#[test]
fn module_docs_name_exactly_the_modules_their_files_use() {
    let c = &*CRATE;
    let mut problems = Vec::new();
    for m in 0..c.modules.len() {
        if c.files[c.file_of(m)].module != m {
            continue; // an inline module: its file's doc speaks for it
        }
        let s = match statement(c, m) {
            Ok(Some(s)) => s,
            Ok(None) => continue,
            Err(e) => {
                problems.push(e);
                continue;
            }
        };
        let name = c.module_name(m);
        let file = c.files[c.file_of(m)].path.display();
        let mut used = BTreeSet::new();
        for r in outgoing(c, m) {
            // The most specific entry that covers the target.
            let covering = s
                .entries
                .iter()
                .filter(|&&e| c.within(r.target, e))
                .max_by_key(|&&e| c.modules[e].path.len());
            match covering {
                Some(e) => {
                    used.insert(*e);
                }
                None => problems.push(format!(
                    "{} — `{name}` uses `{}`, which its doc ({file}:{}) does not name",
                    c.display(r),
                    c.module_name(r.target),
                    s.line
                )),
            }
        }
        for e in &s.entries {
            if !used.contains(e) {
                problems.push(format!(
                    "{file}:{}: `{name}` names `{}`, which none of its files uses",
                    s.line,
                    c.module_name(*e)
                ));
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

#[test]
fn module_docs_state_dependencies_only_in_the_checked_form() {
    let c = &*CRATE;
    let mut problems = Vec::new();
    for f in &c.files {
        for (n, line) in &f.doc {
            let lower = line.to_lowercase();
            let checked = line.matches(DEPENDS_ON).count();
            let said = lower.matches("depends on").count() + lower.matches("depend on").count();
            if said > checked {
                problems.push(format!(
                    "{}:{n}: say it as `{DEPENDS_ON} …` (checked) or in other words: {line}",
                    f.path.display()
                ));
            }
        }
    }
    assert!(problems.is_empty(), "\n{}", problems.join("\n"));
}

#[test]
fn no_import_cycle_between_files() {
    let c = &*CRATE;
    // file → file it uses → the first reference that says so.
    let mut edges: BTreeMap<usize, BTreeMap<usize, &Reference>> = BTreeMap::new();
    for r in &c.references {
        let to = c.file_of(r.target);
        if !r.reexport_only && to != r.file {
            edges.entry(r.file).or_default().entry(to).or_insert(r);
        }
    }
    let graph: Vec<Vec<usize>> = (0..c.files.len())
        .map(|f| {
            edges
                .get(&f)
                .map(|e| e.keys().copied().collect())
                .unwrap_or_default()
        })
        .collect();
    let mut cycles = Vec::new();
    for component in strongly_connected(&graph) {
        if component.len() < 2 {
            continue;
        }
        let members: BTreeSet<usize> = component.iter().copied().collect();
        let start = *members.first().unwrap();
        let path = path_back(&graph, &members, start);
        let mut text = String::new();
        for pair in path.windows(2) {
            let r = edges[&pair[0]][&pair[1]];
            text.push_str(&format!(
                "\n  {} → {}",
                c.display(r),
                c.files[pair[1]].path.display()
            ));
        }
        cycles.push(format!(
            "a cycle through {} files ({}):{text}",
            members.len(),
            members
                .iter()
                .map(|&f| c.files[f].path.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    assert!(cycles.is_empty(), "\n{}", cycles.join("\n"));
}

/// Tarjan's strongly connected components.
fn strongly_connected(graph: &[Vec<usize>]) -> Vec<Vec<usize>> {
    struct State<'g> {
        graph: &'g [Vec<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(s: &mut State, v: usize) {
        s.index[v] = Some(s.next);
        s.low[v] = s.next;
        s.next += 1;
        s.stack.push(v);
        s.on_stack[v] = true;
        for &w in &s.graph[v] {
            match s.index[w] {
                None => {
                    visit(s, w);
                    s.low[v] = s.low[v].min(s.low[w]);
                }
                Some(iw) if s.on_stack[w] => s.low[v] = s.low[v].min(iw),
                Some(_) => {}
            }
        }
        if Some(s.low[v]) == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack[w] = false;
                component.push(w);
                if w == v {
                    break;
                }
            }
            s.out.push(component);
        }
    }
    let n = graph.len();
    let mut s = State {
        graph,
        index: vec![None; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if s.index[v].is_none() {
            visit(&mut s, v);
        }
    }
    s.out
}

/// A shortest way from `start` back to itself inside `members` (breadth first).
fn path_back(graph: &[Vec<usize>], members: &BTreeSet<usize>, start: usize) -> Vec<usize> {
    let mut came_from: BTreeMap<usize, usize> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(v) = queue.pop_front() {
        for &w in &graph[v] {
            if !members.contains(&w) {
                continue;
            }
            if w == start {
                let mut path = vec![v];
                let mut at = v;
                while at != start {
                    at = came_from[&at];
                    path.push(at);
                }
                path.reverse();
                path.push(start);
                return path;
            }
            if let std::collections::btree_map::Entry::Vacant(e) = came_from.entry(w) {
                e.insert(v);
                queue.push_back(w);
            }
        }
    }
    unreachable!("a strongly connected component leads back to each member")
}

#[test]
fn numeric_core_uses_no_http_async_or_service_layers() {
    let c = &*CRATE;
    let stack = ["axum", "tokio", "hyper", "tower", "tower_http", "reqwest"];
    let mut found = words_in(c, &["fit"], &stack);
    found.extend(references_into(
        c,
        &["fit"],
        &["http", "jobs", "dataset", "model", "sweep"],
    ));
    assert!(
        found.is_empty(),
        "fit must stay plain numerics:\n{}",
        found.join("\n")
    );
    let mut found = words_in(c, &["fem"], &stack);
    found.extend(references_into(
        c,
        &["fem"],
        &["http", "jobs", "dataset", "model", "sweep", "fit"],
    ));
    assert!(
        found.is_empty(),
        "fem must stay plain numerics:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_domain_layers_point_down_only() {
    let c = &*CRATE;
    // model and sweep know nothing of datasets, jobs or HTTP; the job core knows no FE.
    let mut found = references_into(c, &["model", "sweep"], &["dataset", "jobs", "http", "app"]);
    found.extend(words_in(c, &["model", "sweep"], &["tokio"]));
    assert!(
        found.is_empty(),
        "model/sweep reach up:\n{}",
        found.join("\n")
    );
    let mut found = references_into(
        c,
        &["jobs"],
        &["fem", "model", "sweep", "dataset", "app", "http"],
    );
    found.extend(words_in(c, &["jobs"], &["tokio", "axum"]));
    assert!(
        found.is_empty(),
        "the job core must stay FE- and HTTP-agnostic:\n{}",
        found.join("\n")
    );
    let mut found = references_into(c, &["app", "dataset"], &["http", "cli"]);
    found.extend(words_in(c, &["app", "dataset"], &["axum", "tokio", "clap"]));
    assert!(
        found.is_empty(),
        "no HTTP below http:\n{}",
        found.join("\n")
    );
}

#[test]
fn only_http_imports_axum_and_plotters() {
    let c = &*CRATE;
    let others: Vec<String> = top_level(c)
        .into_iter()
        .map(|m| c.module_name(m))
        .filter(|m| m != "http")
        .collect();
    let others: Vec<&str> = others.iter().map(String::as_str).collect();
    let found = words_in(c, &others, &["axum", "utoipa_axum"]);
    assert!(
        found.is_empty(),
        "axum outside src/http:\n{}",
        found.join("\n")
    );
    // Drawing is the edge's: the application hands it numbers (`app::plots`).
    let found = words_in(c, &others, &["plotters"]);
    assert!(
        found.is_empty(),
        "plotters outside src/http:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_service_path_does_not_print() {
    // Only the binary prints what a command answers; the library logs with tracing.
    let c = &*CRATE;
    let library: Vec<String> = top_level(c)
        .into_iter()
        .map(|m| c.module_name(m))
        .filter(|m| m != "main")
        .collect();
    let library: Vec<&str> = library.iter().map(String::as_str).collect();
    let mut found = Vec::new();
    for f in files_of(c, &library) {
        let t = &c.files[f].tokens;
        for k in 0..t.len().saturating_sub(1) {
            let print = t[k]
                .ident()
                .filter(|w| ["print", "println", "eprint", "eprintln", "dbg"].contains(w));
            if let (Some(w), true) = (print, t[k + 1].is_punct("!")) {
                found.push(format!(
                    "{}:{}: `{w}!`",
                    c.files[f].path.display(),
                    t[k].line
                ));
            }
        }
    }
    assert!(
        found.is_empty(),
        "use tracing, not prints:\n{}",
        found.join("\n")
    );
}
