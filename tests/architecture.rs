//! The dependency rule of the crate map (`src/lib.rs`), checked on the source: the numeric core (`fem`, `fit`) and
//! the domain layers never reach for the HTTP stack or the async runtime.

use std::path::Path;

fn sources_under(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources_under(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn offenders(modules: &[&str], forbidden: &[&str]) -> Vec<String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    for module in modules {
        let mut files = Vec::new();
        let dir = src.join(module);
        sources_under(&dir, &mut files);
        let single = src.join(format!("{module}.rs"));
        if single.exists() {
            files.push(single);
        }
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for word in forbidden {
                    if code.contains(word) {
                        found.push(format!("{}:{}: {}", file.display(), n + 1, line.trim()));
                    }
                }
            }
        }
    }
    found
}

#[test]
fn numeric_core_uses_no_http_async_or_service_layers() {
    let forbidden = [
        "axum",
        "tokio",
        "hyper",
        "tower",
        "reqwest",
        "crate::http",
        "crate::jobs",
        "crate::dataset",
        "crate::model",
        "crate::sweep",
    ];
    let found = offenders(&["fit"], &forbidden);
    assert!(
        found.is_empty(),
        "fit must stay plain numerics:\n{}",
        found.join("\n")
    );
    let fem_forbidden = [
        "axum",
        "tokio",
        "hyper",
        "tower",
        "reqwest",
        "crate::http",
        "crate::jobs",
        "crate::dataset",
        "crate::model",
        "crate::sweep",
        "crate::fit",
    ];
    let found = offenders(&["fem"], &fem_forbidden);
    assert!(
        found.is_empty(),
        "fem must stay plain numerics:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_domain_layers_point_down_only() {
    // model and sweep know nothing of datasets, jobs or HTTP; the job core knows no FE.
    let found = offenders(
        &["model", "sweep"],
        &[
            "crate::dataset",
            "crate::jobs",
            "crate::http",
            "crate::app",
            "tokio",
        ],
    );
    assert!(
        found.is_empty(),
        "model/sweep reach up:\n{}",
        found.join("\n")
    );
    let found = offenders(
        &["jobs"],
        &[
            "crate::fem",
            "crate::model",
            "crate::sweep",
            "crate::dataset",
            "crate::app",
            "crate::http",
            "tokio",
            "axum",
        ],
    );
    assert!(
        found.is_empty(),
        "the job core must stay FE- and HTTP-agnostic:\n{}",
        found.join("\n")
    );
    let found = offenders(
        &["app", "dataset"],
        &["crate::http", "crate::cli", "axum", "tokio", "clap"],
    );
    assert!(
        found.is_empty(),
        "no HTTP below http:\n{}",
        found.join("\n")
    );
}

#[test]
fn only_http_imports_axum() {
    let found = offenders(
        &[
            "app", "dataset", "fit", "fem", "model", "sweep", "jobs", "muscles",
        ],
        &["axum"],
    );
    assert!(
        found.is_empty(),
        "axum outside src/http:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_service_path_does_not_print() {
    let found = offenders(
        &["http", "app", "dataset", "jobs"],
        &["println!", "eprintln!", "dbg!"],
    );
    assert!(
        found.is_empty(),
        "use tracing, not prints:\n{}",
        found.join("\n")
    );
}
