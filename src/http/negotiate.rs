//! Content negotiation between a route's own media type and the one alternative it also serves
//! (the same bytes under a second name that client generators read, e.g. `text/xml` beside
//! `application/xml`): the alternative when the `Accept` header lists it and does not list the
//! default before it. No q-values: a client that wants the alternative says so plainly.
//! Depends on: nothing in the crate.

use axum::http::{header, HeaderMap, HeaderValue};
use axum::response::Response;

/// Whether `headers` ask for `alternative` rather than `default`.
pub fn prefers(headers: &HeaderMap, alternative: &str, default: &str) -> bool {
    let accept = headers
        .get(header::ACCEPT)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_ascii_lowercase();
    match (accept.find(alternative), accept.find(default)) {
        (Some(wanted), Some(own)) => wanted < own,
        (Some(_), None) => true,
        _ => false,
    }
}

/// Sets the response's `Content-Type` to `alternative` when the client prefers it, else to
/// `default`; a `text/` type says its charset (the documents served this way are UTF-8).
pub fn set_content_type(
    response: &mut Response,
    headers: &HeaderMap,
    default: &'static str,
    alternative: &'static str,
) {
    let chosen = if prefers(headers, alternative, default) {
        alternative
    } else {
        default
    };
    let value = if chosen.starts_with("text/") {
        HeaderValue::from_str(&format!("{chosen}; charset=utf-8"))
    } else {
        HeaderValue::from_str(chosen)
    };
    if let Ok(value) = value {
        response.headers_mut().insert(header::CONTENT_TYPE, value);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accept(value: &str) -> HeaderMap {
        let mut headers = HeaderMap::new();
        headers.insert(header::ACCEPT, HeaderValue::from_str(value).unwrap());
        headers
    }

    #[test]
    fn the_alternative_only_when_asked_for_first() {
        let (xml, text) = ("application/xml", "text/xml");
        assert!(!prefers(&HeaderMap::new(), text, xml));
        assert!(!prefers(&accept("*/*"), text, xml));
        assert!(prefers(&accept("text/xml"), text, xml));
        assert!(prefers(&accept("Text/XML, application/xml"), text, xml));
        assert!(!prefers(&accept("application/xml, text/xml"), text, xml));
    }
}
