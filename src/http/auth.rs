//! API keys: who may use the job routes (and, with `--protect-all`, every API route but the
//! probes).
//!
//! Keys come from a file (`--api-keys-file`, one per line, `#` comments and blank lines
//! allowed) or from `ELBOW_EFFORT_API_KEYS` (comma- or newline-separated). A request presents
//! one as `Authorization: Bearer <key>` or `X-Api-Key: <key>`; without a valid one it is
//! answered 401 problem+json with `WWW-Authenticate: Bearer`.
//!
//! Only the SHA-256 of each key is kept, and a presented key is compared by its digest, with
//! `subtle`'s constant-time equality, against every configured digest without stopping at a
//! match: the time taken says neither which key nor how much of one was right. Without keys the
//! layer is not installed at all (the routes are open, as before). Depends on: `super::error`
//! (the 401 problem).

use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderName, HeaderValue, Method};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;

use super::error::ApiError;

/// The alternative header some API gateways and clients use instead of `Authorization`.
pub const X_API_KEY: HeaderName = HeaderName::from_static("x-api-key");

/// Why a set of keys could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ApiKeysError {
    #[error("cannot read the API keys file {}: {source}", path.display())]
    Read {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A configured source with no key in it would open what the operator meant to close.
    #[error("{origin} holds no API key (blank lines and # comments only)")]
    Empty { origin: String },
    #[error("{origin}, line {line}: an API key may not contain whitespace")]
    Whitespace { origin: String, line: usize },
}

/// The configured keys, as digests.
#[derive(Clone)]
pub struct ApiKeys {
    digests: Arc<[[u8; 32]]>,
}

impl std::fmt::Debug for ApiKeys {
    // Never the digests: a log line is no place even for those.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ApiKeys({} keys)", self.digests.len())
    }
}

impl ApiKeys {
    /// Keys from text: one per line (or comma-separated), `#` starting a comment.
    pub fn parse(text: &str, origin: &str) -> Result<Self, ApiKeysError> {
        let mut digests = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let content = line.split('#').next().unwrap_or("");
            for key in content.split(',').map(str::trim).filter(|k| !k.is_empty()) {
                if key.chars().any(char::is_whitespace) {
                    return Err(ApiKeysError::Whitespace {
                        origin: origin.to_string(),
                        line: n + 1,
                    });
                }
                digests.push(digest(key.as_bytes()));
            }
        }
        if digests.is_empty() {
            return Err(ApiKeysError::Empty {
                origin: origin.to_string(),
            });
        }
        Ok(Self {
            digests: digests.into(),
        })
    }

    /// Keys from a file.
    pub fn read(path: &std::path::Path) -> Result<Self, ApiKeysError> {
        let text = std::fs::read_to_string(path).map_err(|source| ApiKeysError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// These keys and `more`'s.
    pub fn and(self, more: ApiKeys) -> ApiKeys {
        let digests: Vec<[u8; 32]> = self
            .digests
            .iter()
            .chain(more.digests.iter())
            .copied()
            .collect();
        Self {
            digests: digests.into(),
        }
    }

    pub fn len(&self) -> usize {
        self.digests.len()
    }

    pub fn is_empty(&self) -> bool {
        self.digests.is_empty()
    }

    /// Whether `presented` is one of the keys, in time independent of which and of how close.
    pub fn accepts(&self, presented: &[u8]) -> bool {
        let wanted = digest(presented);
        let mut found = subtle::Choice::from(0);
        for known in self.digests.iter() {
            found |= known.ct_eq(&wanted);
        }
        found.into()
    }
}

fn digest(bytes: &[u8]) -> [u8; 32] {
    Sha256::digest(bytes).into()
}

/// Which routes need a key.
#[derive(Debug, Clone)]
pub struct AuthPolicy {
    pub keys: ApiKeys,
    /// Every API route, not only the job routes; the probes and `/metrics` stay open.
    pub protect_all: bool,
}

/// Whether a request to `path` needs a key under `protect_all`.
pub fn is_protected(method: &Method, path: &str, protect_all: bool) -> bool {
    // CORS preflights carry no credentials by design; the CORS layer answers them.
    if method == Method::OPTIONS {
        return false;
    }
    let is_job_route = matches!(path, "/solve" | "/sweeps" | "/jobs") || path.starts_with("/jobs/");
    let always_open = matches!(path, "/healthz" | "/readyz" | "/metrics");
    is_job_route || (protect_all && !always_open)
}

/// The key a request presents: `Authorization: Bearer …` first, else `X-Api-Key`.
fn presented_key(headers: &HeaderMap) -> Option<&[u8]> {
    if let Some(value) = headers.get(header::AUTHORIZATION) {
        let bytes = value.as_bytes();
        let scheme = b"bearer ";
        if bytes.len() > scheme.len() && bytes[..scheme.len()].eq_ignore_ascii_case(scheme) {
            return Some(bytes[scheme.len()..].trim_ascii());
        }
        return None;
    }
    headers.get(X_API_KEY).map(|v| v.as_bytes().trim_ascii())
}

/// The middleware: a protected route without a valid key is answered 401.
pub async fn require_key(
    State(policy): State<Arc<AuthPolicy>>,
    request: Request,
    next: Next,
) -> Response {
    if !is_protected(request.method(), request.uri().path(), policy.protect_all) {
        return next.run(request).await;
    }
    let (detail, challenge) = match presented_key(request.headers()) {
        Some(key) if policy.keys.accepts(key) => return next.run(request).await,
        Some(_) => (
            "the API key presented is not valid",
            r#"Bearer realm="elbow-effort", error="invalid_token""#,
        ),
        None => (
            "this route needs an API key: Authorization: Bearer <key> (or X-Api-Key: <key>)",
            r#"Bearer realm="elbow-effort""#,
        ),
    };
    let mut response = ApiError::Unauthorized(detail.to_string()).into_response();
    response.headers_mut().insert(
        header::WWW_AUTHENTICATE,
        HeaderValue::from_static(challenge),
    );
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_keys_file_allows_comments_blank_lines_and_commas() {
        let keys = ApiKeys::parse("# ops team\nalpha\n\n  beta  # ci\ngamma,delta\n", "f").unwrap();
        assert_eq!(keys.len(), 4);
        for key in ["alpha", "beta", "gamma", "delta"] {
            assert!(keys.accepts(key.as_bytes()), "{key}");
        }
        assert!(!keys.accepts(b"alph"));
        assert!(!keys.accepts(b"alphaa"));
        assert!(!keys.accepts(b""));
    }

    #[test]
    fn a_source_without_keys_or_with_a_spaced_key_is_refused() {
        assert!(matches!(
            ApiKeys::parse("# none\n\n", "f"),
            Err(ApiKeysError::Empty { .. })
        ));
        assert!(matches!(
            ApiKeys::parse("ok\nnot ok\n", "f"),
            Err(ApiKeysError::Whitespace { line: 2, .. })
        ));
    }

    #[test]
    fn the_job_routes_always_and_the_rest_only_when_all_are_protected() {
        let get = Method::GET;
        assert!(is_protected(&Method::POST, "/solve", false));
        assert!(is_protected(&get, "/jobs/abc/result", false));
        assert!(!is_protected(&get, "/effort", false));
        assert!(is_protected(&get, "/effort", true));
        assert!(!is_protected(&get, "/readyz", true));
        assert!(!is_protected(&Method::OPTIONS, "/solve", true));
    }

    #[test]
    fn the_bearer_scheme_is_case_insensitive_and_x_api_key_is_the_fallback() {
        let mut headers = HeaderMap::new();
        headers.insert(
            header::AUTHORIZATION,
            HeaderValue::from_static("bEaReR  k1 "),
        );
        assert_eq!(presented_key(&headers), Some(&b"k1"[..]));
        headers.insert(
            header::AUTHORIZATION,
            HeaderValue::from_static("Basic azE6"),
        );
        headers.insert(X_API_KEY, HeaderValue::from_static("k2"));
        assert_eq!(
            presented_key(&headers),
            None,
            "a wrong scheme is not rescued by X-Api-Key"
        );
        headers.remove(header::AUTHORIZATION);
        assert_eq!(presented_key(&headers), Some(&b"k2"[..]));
    }
}
