//! The Dockerfile cannot be built here (no Docker engine), so its inputs are checked instead:
//! every path a `COPY` takes from the build context exists, nothing it copies is ignored by
//! `.dockerignore`, and the runtime stage keeps the promises the README makes.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn dockerfile() -> String {
    std::fs::read_to_string(root().join("Dockerfile")).unwrap()
}

/// Sources of every `COPY` that reads the build context (not `--from=` another stage).
fn context_sources() -> Vec<String> {
    dockerfile()
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("COPY ") && !l.contains("--from="))
        .flat_map(|l| {
            let args: Vec<&str> = l
                .split_whitespace()
                .skip(1)
                .filter(|a| !a.starts_with("--"))
                .collect();
            args[..args.len() - 1]
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn every_path_the_dockerfile_copies_exists() {
    let sources = context_sources();
    assert!(
        sources.iter().any(|s| s == "src"),
        "the sources are copied: {sources:?}"
    );
    for source in &sources {
        assert!(
            root().join(source).exists(),
            "Dockerfile copies '{source}', which does not exist"
        );
    }
}

#[test]
fn nothing_copied_is_excluded_by_dockerignore() {
    let ignored: Vec<String> = std::fs::read_to_string(root().join(".dockerignore"))
        .unwrap()
        .lines()
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    for source in context_sources() {
        assert!(
            !ignored.contains(&source),
            "'{source}' is copied but .dockerignore excludes it"
        );
    }
}

#[test]
fn every_manifest_target_path_is_copied() {
    // Cargo refuses a manifest whose declared bench/example files are missing.
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let copied = context_sources();
    for line in manifest
        .lines()
        .filter(|l| l.trim_start().starts_with("path"))
    {
        let path = line.split('"').nth(1).unwrap();
        let top = path.split('/').next().unwrap();
        assert!(
            copied.iter().any(|c| c == top),
            "Cargo.toml names {path}, but the Dockerfile does not copy {top}/"
        );
    }
}

#[test]
fn the_runtime_stage_is_non_root_exec_form_and_checks_health_without_a_shell() {
    let text = dockerfile();
    let runtime = text.rsplit("\nFROM ").next().unwrap();
    assert!(
        runtime.contains("USER 65532:65532"),
        "numeric non-root user"
    );
    assert!(
        runtime.contains("ENTRYPOINT [\"/usr/local/bin/elbow-effort\"]"),
        "exec-form entrypoint"
    );
    assert!(
        runtime.contains("CMD [\"/usr/local/bin/elbow-effort\", \"healthcheck\"]"),
        "shell-free healthcheck"
    );
    assert!(
        runtime.contains("ELBOW_EFFORT_BIND=0.0.0.0"),
        "listens on all interfaces inside the container"
    );
    assert!(runtime.contains("EXPOSE 8080") && runtime.contains("VOLUME [\"/data\"]"));
    assert!(
        text.contains("--locked"),
        "reproducible dependency versions"
    );
}
