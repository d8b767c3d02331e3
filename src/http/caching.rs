//! HTTP caching at the edge: `Cache-Control` by route, a strong `ETag` on every cacheable
//! answer, `If-None-Match` answered 304, and `Vary: Accept` where the route negotiates its
//! media type.
//!
//! What may be cached how follows from what can change under one URL:
//! - a dataset named by an id whose content is fixed — the paper's, and `sweep-…` (a finished
//!   job's sweep) — with its sweep table and coefficients: `public, max-age=31536000, immutable`;
//! - `fe`, the default model's sweep, which a new release of the engine recomputes:
//!   `public, no-cache` (store it, but ask first; the ETag makes asking a 304);
//! - a finished job's result and field: immutable too, but `private` — the job routes may sit
//!   behind API keys, and a shared cache must not hand one client's result to another;
//! - answers computed from a dataset (`/effort`, `/limits`, `/capacity`, the plots) and the
//!   catalogues (`/datasets`, `/muscles`, `/openapi.yaml`): a short `max-age` or `no-cache`;
//! - job states, health and metrics: `no-store` — they are the live state.
//!
//! The layer sits outside compression, so the ETag is the hash of the bytes sent: a gzip and an
//! identity answer get different tags, as a strong validator must (RFC 9110 §8.8.1). Only a
//! 200 to a GET is tagged; the body is read whole to hash it, which these routes' answers allow
//! (none streams: the streamed batch answer is a POST). Depends on: `super::error` (the 500
//! problem of a body that fails).

use axum::body::Body;
use axum::extract::Request;
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};
use utoipa::openapi::header::{Header, HeaderBuilder};
use utoipa::openapi::path::{Parameter, ParameterBuilder, ParameterIn};
use utoipa::openapi::response::ResponseBuilder;
use utoipa::openapi::{Object, OpenApi, RefOr, Required, Type};

/// How long a response may be reused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freshness {
    /// Never changes under this URL; any cache may keep it for a year.
    Immutable,
    /// Never changes under this URL, but only the client's own cache may keep it.
    PrivateImmutable,
    /// Reusable for this many seconds without asking.
    MaxAge(u32),
    /// May be stored, but is checked (cheaply, by ETag) before every reuse.
    Revalidate,
    /// Live state: never stored.
    NoStore,
}

impl Freshness {
    fn header(self) -> HeaderValue {
        match self {
            Self::Immutable => HeaderValue::from_static("public, max-age=31536000, immutable"),
            Self::PrivateImmutable => {
                HeaderValue::from_static("private, max-age=31536000, immutable")
            }
            Self::MaxAge(secs) => HeaderValue::from_str(&format!("public, max-age={secs}"))
                .expect("digits are a valid header value"),
            Self::Revalidate => HeaderValue::from_static("public, no-cache"),
            Self::NoStore => HeaderValue::from_static("no-store"),
        }
    }
}

/// The caching rules of one route.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RouteCaching {
    pub freshness: Option<Freshness>,
    /// The route picks its media type by `Accept` (`negotiate`): caches must key on it.
    pub vary_accept: bool,
}

impl RouteCaching {
    /// Whether a 200 to a GET gets an `ETag` and `If-None-Match` may turn it into a 304: every
    /// route with a freshness but live state, which is never stored and so never revalidated.
    pub fn is_tagged(&self) -> bool {
        self.freshness
            .is_some_and(|freshness| freshness != Freshness::NoStore)
    }
}

/// Seconds an answer computed from a dataset may be reused: the `fe` dataset under it changes
/// only with a release, so a minute of staleness after a deploy is the whole cost.
const COMPUTED_MAX_AGE: u32 = 60;

/// The dataset id that a new release may recompute (the default model's sweep).
const RECOMPUTED_DATASET: &str = "fe";

/// The rules for a request path (the raw path: this layer sits outside the router).
pub fn route_caching(path: &str) -> RouteCaching {
    let segments: Vec<&str> = path.trim_matches('/').split('/').collect();
    let (freshness, vary_accept) = match segments.as_slice() {
        ["datasets"] | ["muscles"] => (Some(Freshness::Revalidate), false),
        ["openapi.yaml"] => (Some(Freshness::Revalidate), true),
        ["datasets", id, rest @ ..] if rest.len() <= 1 => {
            let freshness = if *id == RECOMPUTED_DATASET {
                Freshness::Revalidate
            } else {
                Freshness::Immutable
            };
            (Some(freshness), rest == ["sweep"])
        }
        ["jobs", _, "result"] => (Some(Freshness::PrivateImmutable), false),
        ["jobs", _, "result.vtu"] => (Some(Freshness::PrivateImmutable), true),
        ["jobs"] | ["jobs", _] | ["healthz"] | ["readyz"] | ["metrics"] => {
            (Some(Freshness::NoStore), false)
        }
        ["effort"] | ["limits"] | ["capacity"] => {
            (Some(Freshness::MaxAge(COMPUTED_MAX_AGE)), false)
        }
        ["plots", _] => (Some(Freshness::MaxAge(COMPUTED_MAX_AGE)), true),
        ["effort", "batch"] => (None, true),
        _ => (None, false),
    };
    RouteCaching {
        freshness,
        vary_accept,
    }
}

/// The middleware: sets the route's headers and answers a matching `If-None-Match` with 304.
pub async fn cache_headers(request: Request, next: Next) -> Response {
    let rules = route_caching(request.uri().path());
    let is_get = request.method() == Method::GET;
    let if_none_match = request.headers().get(header::IF_NONE_MATCH).cloned();
    let mut response = next.run(request).await;
    if rules.vary_accept {
        response
            .headers_mut()
            .append(header::VARY, HeaderValue::from_static("accept"));
    }
    let Some(freshness) = rules.freshness else {
        return response;
    };
    if response.status() != StatusCode::OK {
        return response;
    }
    response
        .headers_mut()
        .insert(header::CACHE_CONTROL, freshness.header());
    if !is_get || !rules.is_tagged() {
        return response;
    }
    let (mut parts, body) = response.into_parts();
    let bytes = match axum::body::to_bytes(body, usize::MAX).await {
        Ok(bytes) => bytes,
        Err(err) => {
            // The handler's body failed while being sent: what the client would have seen is a
            // cut-off answer; a 500 problem says so instead.
            tracing::error!(%err, "a response body failed while being read for its ETag");
            return super::error::ApiError::internal(err).into_response();
        }
    };
    let tag = entity_tag(&bytes);
    parts.headers.insert(header::ETAG, tag.clone());
    if if_none_match.is_some_and(|v| matches_any(&v, &tag)) {
        return not_modified(&parts.headers);
    }
    Response::from_parts(parts, Body::from(bytes))
}

/// Declares in the OpenAPI document what [`cache_headers`] does, from the same
/// [`route_caching`] rules, so the two cannot drift: `Cache-Control` on the 200 of every route
/// that has a freshness; on the GETs that are tagged ([`RouteCaching::is_tagged`]) also `ETag`,
/// the `If-None-Match` parameter and the 304; `Vary` where the route negotiates.
pub fn document(openapi: &mut OpenApi) {
    for (path, item) in openapi.paths.paths.iter_mut() {
        let rules = route_caching(path);
        let Some(freshness) = rules.freshness else {
            continue;
        };
        // What a 200 carries, whatever the method (the layer does not look at it).
        let mut shared = vec![("Cache-Control", cache_control_header(path, freshness))];
        if rules.vary_accept {
            shared.push(("Vary", vary_header()));
        }
        let operations = [
            item.get.as_mut(),
            item.post.as_mut(),
            item.put.as_mut(),
            item.delete.as_mut(),
            item.patch.as_mut(),
        ];
        for operation in operations.into_iter().flatten() {
            if let Some(RefOr::T(ok)) = operation.responses.responses.get_mut("200") {
                for (name, header) in &shared {
                    ok.headers
                        .insert(name.to_string(), RefOr::T(header.clone()));
                }
            }
        }
        let Some(get) = item.get.as_mut().filter(|_| rules.is_tagged()) else {
            continue;
        };
        if let Some(RefOr::T(ok)) = get.responses.responses.get_mut("200") {
            ok.headers
                .insert("ETag".to_string(), RefOr::T(etag_header()));
        }
        let mut not_modified = ResponseBuilder::new()
            .description(
                "Not modified: the copy whose ETag the request sent in If-None-Match is \
                 current. No body; the headers a cache refreshes its copy with.",
            )
            .header("ETag", etag_header());
        for (name, header) in shared {
            not_modified = not_modified.header(name, header);
        }
        get.responses
            .responses
            .insert("304".to_string(), RefOr::T(not_modified.build()));
        get.parameters
            .get_or_insert_with(Vec::new)
            .push(RefOr::T(if_none_match_parameter()));
    }
}

fn etag_header() -> Header {
    HeaderBuilder::new()
        .schema(Some(Object::with_type(Type::String)))
        .description(Some(
            "A strong entity tag of the bytes sent (a compressed answer has its own): send it \
             back in If-None-Match to revalidate",
        ))
        .build()
}

/// The route's `Cache-Control` value; for a path naming a dataset, also the value of `fe`,
/// the one dataset a release may recompute.
fn cache_control_header(path: &str, freshness: Freshness) -> Header {
    let value = |f: Freshness| f.header().to_str().unwrap_or_default().to_string();
    let recomputed = path.replace("{id}", RECOMPUTED_DATASET);
    let description = match route_caching(&recomputed).freshness {
        Some(other) if path.starts_with("/datasets/") && other != freshness => format!(
            "`{}`; `{}` for the `{RECOMPUTED_DATASET}` dataset, which a new release recomputes",
            value(freshness),
            value(other)
        ),
        _ => format!("`{}`", value(freshness)),
    };
    HeaderBuilder::new()
        .schema(Some(Object::with_type(Type::String)))
        .description(Some(description))
        .build()
}

fn vary_header() -> Header {
    HeaderBuilder::new()
        .schema(Some(Object::with_type(Type::String)))
        .description(Some(
            "`accept`: the media type is chosen by the request's Accept header",
        ))
        .build()
}

fn if_none_match_parameter() -> Parameter {
    ParameterBuilder::new()
        .name("If-None-Match")
        .parameter_in(ParameterIn::Header)
        .required(Required::False)
        .description(Some(
            "ETags of copies the client holds (a comma-separated list, or `*`): if one matches \
             the answer's (weak comparison, RFC 9110 §13.1.2), the answer is a 304 without a \
             body",
        ))
        .schema(Some(Object::with_type(Type::String)))
        .build()
}

/// A strong entity tag: the first 128 bits of the SHA-256 of the bytes sent, which no two
/// different answers share in practice.
pub fn entity_tag(bytes: &[u8]) -> HeaderValue {
    let digest = Sha256::digest(bytes);
    let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    HeaderValue::from_str(&format!("\"{hex}\"")).expect("hex is a valid header value")
}

/// Whether an `If-None-Match` list names `tag` (or is `*`). The weak comparison of RFC 9110
/// §13.1.2: a `W/` prefix on the client's copy does not matter.
fn matches_any(if_none_match: &HeaderValue, tag: &HeaderValue) -> bool {
    let Ok(list) = if_none_match.to_str() else {
        return false;
    };
    let ours = tag.to_str().unwrap_or_default();
    list.split(',').map(str::trim).any(|candidate| {
        candidate == "*" || candidate.strip_prefix("W/").unwrap_or(candidate) == ours
    })
}

/// 304: no body, and of the 200's headers those a cache updates its copy with (RFC 9110
/// §15.4.5).
fn not_modified(headers: &HeaderMap) -> Response {
    let mut response = StatusCode::NOT_MODIFIED.into_response();
    for name in [
        header::ETAG,
        header::CACHE_CONTROL,
        header::VARY,
        header::CONTENT_LOCATION,
    ] {
        for value in headers.get_all(&name) {
            response.headers_mut().append(name.clone(), value.clone());
        }
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_fixed_under_its_id_is_immutable_and_live_state_never_stored() {
        let fresh = |p| route_caching(p).freshness;
        assert_eq!(
            fresh("/datasets/paper/coefficients"),
            Some(Freshness::Immutable)
        );
        assert_eq!(
            fresh("/datasets/sweep-1f2e/sweep"),
            Some(Freshness::Immutable)
        );
        assert_eq!(fresh("/datasets/fe/sweep"), Some(Freshness::Revalidate));
        assert_eq!(fresh("/jobs/abc/result"), Some(Freshness::PrivateImmutable));
        assert_eq!(fresh("/jobs/abc"), Some(Freshness::NoStore));
        assert_eq!(fresh("/readyz"), Some(Freshness::NoStore));
        assert_eq!(fresh("/"), None);
        assert!(route_caching("/datasets/paper/sweep").vary_accept);
        assert!(!route_caching("/datasets/paper").vary_accept);
    }

    #[test]
    fn if_none_match_compares_weakly_and_star_matches_anything() {
        let tag = entity_tag(b"body");
        let ours = tag.to_str().unwrap().to_string();
        let header = |s: &str| HeaderValue::from_str(s).unwrap();
        assert!(matches_any(&header(&ours), &tag));
        assert!(matches_any(&header(&format!("\"x\", W/{ours}")), &tag));
        assert!(matches_any(&header("*"), &tag));
        assert!(!matches_any(&header("\"x\""), &tag));
        assert_ne!(entity_tag(b"body"), entity_tag(b"body "));
    }
}
