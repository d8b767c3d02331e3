//! Caching headers: strong ETags that are the hash of the bytes sent, `If-None-Match` → 304,
//! `Cache-Control` by what can change under a URL, `Vary: Accept` where the route negotiates,
//! and `Accept` q-values deciding the media type.

use axum::body::Body;
use axum::http::Request;
use axum::Router;
use sha2::{Digest, Sha256};

use crate::common::{app, send, Reply};

use serde_json::Value;

async fn get_with(app: &Router, uri: &str, headers: &[(&str, &str)]) -> Reply {
    let mut request = Request::get(uri);
    for (name, value) in headers {
        request = request.header(*name, *value);
    }
    send(app, request.body(Body::empty()).unwrap()).await
}

fn header<'a>(answer: &'a Reply, name: &str) -> &'a str {
    answer
        .headers
        .get(name)
        .map(|v| v.to_str().unwrap())
        .unwrap_or_else(|| panic!("no {name} header"))
}

/// The tag the service should give these bytes, computed here on its own.
fn expected_tag(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!("\"{hex}\"")
}

#[tokio::test]
async fn an_immutable_dataset_answer_has_a_strong_tag_of_its_bytes_and_revalidates_to_304() {
    let app = app();
    let uri = "/datasets/paper/coefficients";
    let first = get_with(&app, uri, &[]).await;
    assert_eq!(first.status, 200);
    assert_eq!(
        header(&first, "cache-control"),
        "public, max-age=31536000, immutable"
    );
    let tag = header(&first, "etag").to_string();
    assert_eq!(tag, expected_tag(&first.body));

    let again = get_with(&app, uri, &[("if-none-match", &tag)]).await;
    assert_eq!(again.status, 304);
    assert!(again.body.is_empty());
    assert_eq!(header(&again, "etag"), tag);
    assert_eq!(
        header(&again, "cache-control"),
        header(&first, "cache-control")
    );

    // A list, with a weak prefix on our tag: still a match (If-None-Match compares weakly).
    let listed = format!("\"other\", W/{tag}");
    assert_eq!(
        get_with(&app, uri, &[("if-none-match", &listed)])
            .await
            .status,
        304
    );
    // Another tag: the full answer.
    let stale = get_with(&app, uri, &[("if-none-match", "\"other\"")]).await;
    assert_eq!(stale.status, 200);
    assert_eq!(stale.body, first.body);
}

#[tokio::test]
async fn a_compressed_answer_is_another_representation_with_its_own_tag() {
    let app = app();
    let uri = "/datasets/paper/sweep";
    let plain = get_with(&app, uri, &[]).await;
    let gzip = get_with(&app, uri, &[("accept-encoding", "gzip")]).await;
    assert_eq!(header(&gzip, "content-encoding"), "gzip");
    assert_eq!(header(&gzip, "etag"), expected_tag(&gzip.body));
    assert_ne!(header(&gzip, "etag"), header(&plain, "etag"));
    let gzip_tag = header(&gzip, "etag").to_string();
    let revalidated = get_with(
        &app,
        uri,
        &[("accept-encoding", "gzip"), ("if-none-match", &gzip_tag)],
    )
    .await;
    assert_eq!(revalidated.status, 304);
}

#[tokio::test]
async fn a_negotiated_route_varies_on_accept_and_honours_q_values() {
    let app = app();
    let uri = "/datasets/paper/sweep";
    let vary = |a: &Reply| {
        a.headers
            .get_all("vary")
            .iter()
            .map(|v| v.to_str().unwrap().to_ascii_lowercase())
            .collect::<Vec<_>>()
            .join(",")
    };
    let json = get_with(&app, uri, &[]).await;
    assert!(vary(&json).contains("accept"), "{}", vary(&json));
    assert!(header(&json, "content-type").starts_with("application/json"));

    let csv = get_with(&app, uri, &[("accept", "application/json;q=0.5, text/csv")]).await;
    assert!(header(&csv, "content-type").starts_with("text/csv"));
    assert_ne!(header(&csv, "etag"), header(&json, "etag"));

    let still_json = get_with(
        &app,
        uri,
        &[("accept", "text/csv;q=0.2, application/json;q=0.9")],
    )
    .await;
    assert!(header(&still_json, "content-type").starts_with("application/json"));

    // q=0 excludes even when a wildcard would admit it.
    let excluded = get_with(&app, uri, &[("accept", "*/*, application/json;q=0")]).await;
    assert!(header(&excluded, "content-type").starts_with("text/csv"));

    let refused = get_with(&app, uri, &[("accept", "image/png, application/json;q=0")]).await;
    assert_eq!(refused.status, 406);
    assert_eq!(header(&refused, "content-type"), "application/problem+json");
    let problem: serde_json::Value = serde_json::from_slice(&refused.body).unwrap();
    assert_eq!(problem["status"], 406);
    assert!(problem["detail"].as_str().unwrap().contains("text/csv"));

    // The plots: SVG unless text/xml weighs more.
    let svg = "/plots/curves.svg?muscle=flexors&load=50&dataset=paper";
    let xml = get_with(&app, svg, &[("accept", "image/svg+xml;q=0.1, text/xml")]).await;
    assert_eq!(xml.status, 200);
    assert!(header(&xml, "content-type").starts_with("text/xml"));
    assert!(vary(&xml).contains("accept"));
}

#[tokio::test]
async fn live_state_is_never_stored_and_the_recomputed_dataset_is_revalidated() {
    let app = app();
    for uri in ["/readyz", "/healthz", "/metrics", "/jobs"] {
        let answer = get_with(&app, uri, &[]).await;
        assert_eq!(answer.status, 200, "{uri}");
        assert_eq!(header(&answer, "cache-control"), "no-store", "{uri}");
        assert!(answer.headers.get("etag").is_none(), "{uri}");
    }
    let fe = get_with(&app, "/datasets/fe", &[]).await;
    assert_eq!(
        fe.status, 200,
        "the offline registry has the shipped fe sweep"
    );
    assert_eq!(header(&fe, "cache-control"), "public, no-cache");
    assert_eq!(header(&fe, "etag"), expected_tag(&fe.body));
    let effort = get_with(&app, "/effort?muscle=all&angle=90&load=50", &[]).await;
    assert_eq!(header(&effort, "cache-control"), "public, max-age=60");
    // An error is not cached as if it were the resource.
    let unknown = get_with(&app, "/datasets/nope/coefficients", &[]).await;
    assert_eq!(unknown.status, 404);
    assert!(unknown.headers.get("cache-control").is_none());
    assert!(unknown.headers.get("etag").is_none());
}

/// A request for every documented GET but the job results (the service tested here runs no
/// jobs: `tests/end_to_end/jobs.rs` revalidates those on a real server).
fn concrete_get(path: &str) -> Option<String> {
    let uri = match path {
        "/effort" => "/effort?muscle=all&angle=90&load=10".to_string(),
        "/limits" => "/limits?muscle=all&load=10&max_utilization=0.5".to_string(),
        "/capacity" => "/capacity?muscle=all&angle=90".to_string(),
        "/plots/curves.svg" => "/plots/curves.svg?load=10".to_string(),
        "/plots/surface.svg" => "/plots/surface.svg?muscle=BRD".to_string(),
        "/jobs/{id}" => "/jobs/00000000-0000-4000-8000-000000000000".to_string(),
        "/jobs/{id}/result" | "/jobs/{id}/result.vtu" => return None,
        _ => path.replace("{id}", "paper"),
    };
    Some(uri)
}

/// The document's revalidation contract is the service's: on every GET the service answers
/// `If-None-Match` with a bodiless 304 carrying the 200's ETag exactly where the document
/// declares the 304, the If-None-Match parameter and an ETag on the 200, and sends
/// Cache-Control and Vary exactly where the document declares them.
#[tokio::test]
async fn the_document_declares_etags_and_304_exactly_where_the_service_sends_them() {
    let app = app();
    let spec = serde_json::to_value(elbow_effort::http::openapi()).unwrap();
    let mut revalidated = 0;
    for (path, item) in spec["paths"].as_object().unwrap() {
        let Some(get) = item.get("get") else {
            continue;
        };
        let Some(uri) = concrete_get(path) else {
            continue;
        };
        let first = get_with(&app, &uri, &[]).await;
        if first.status != 200 {
            // An unknown job: the 200's headers cannot be seen here.
            assert!(path.starts_with("/jobs/"), "{uri}: {}", first.status);
            continue;
        }
        let declared = |name: &str| !get["responses"]["200"]["headers"][name].is_null();
        let sent = |name: &str| first.headers.get(name).is_some();
        for name in ["ETag", "Cache-Control"] {
            assert_eq!(declared(name), sent(name), "{name} on {uri}");
        }
        let varies = first
            .headers
            .get_all("vary")
            .iter()
            .flat_map(|v| v.to_str().unwrap().split(','))
            .any(|token| token.trim().eq_ignore_ascii_case("accept"));
        assert_eq!(declared("Vary"), varies, "Vary on {uri}");
        let documents_304 = !get["responses"]["304"].is_null();
        let parameters = get["parameters"].as_array().cloned().unwrap_or_default();
        let takes_if_none_match = parameters
            .iter()
            .any(|p: &Value| p["name"] == "If-None-Match" && p["in"] == "header");
        assert_eq!(documents_304, takes_if_none_match, "{uri}");

        // Send back the tag, or any tag when there is none: only a tagged answer may be a 304.
        let tag = first
            .headers
            .get("etag")
            .map(|t| t.to_str().unwrap().to_string());
        let offered = tag.clone().unwrap_or_else(|| "\"any\"".to_string());
        let again = get_with(&app, &uri, &[("if-none-match", &offered)]).await;
        assert_eq!(
            again.status == 304,
            documents_304,
            "{uri}: {}",
            again.status
        );
        if documents_304 {
            assert!(again.body.is_empty(), "{uri}");
            assert_eq!(header(&again, "etag"), tag.unwrap(), "{uri}");
            assert_eq!(
                header(&again, "cache-control"),
                header(&first, "cache-control"),
                "{uri}"
            );
            revalidated += 1;
        } else {
            assert!(tag.is_none(), "{uri}");
        }
    }
    // The catalogues, the datasets and their parts, the computed answers and the document.
    assert!(revalidated >= 11, "{revalidated} routes revalidated");
}
