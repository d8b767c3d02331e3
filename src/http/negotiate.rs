//! Content negotiation: the media type a route answers in, chosen from the few it offers by the
//! request's `Accept` header with its q-values (RFC 9110 §12.5.1). Each offered type takes the q
//! of the most specific range that matches it (`text/csv` before `text/*` before `*/*`); `q=0`
//! excludes; the highest q wins; of equal weights the one the client listed first (as the
//! routes answered before q-values were read), then the route's own order (its default first),
//! which settles `*/*`; no `Accept` at all means the default. Nothing acceptable is [`NotAcceptable`], a 406.
//! Depends on: nothing in the crate.

use axum::http::{header, HeaderMap, HeaderValue};

/// The `Accept` header allows none of what the route offers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("this route answers {}; the Accept header allows none of them: {accept}", offered.join(" or "))]
pub struct NotAcceptable {
    pub offered: Vec<String>,
    pub accept: String,
}

/// One media range of an `Accept` header: `type/subtype` (either may be `*`) and its weight.
#[derive(Debug, Clone, PartialEq)]
struct MediaRange {
    kind: String,
    subtype: String,
    q: f64,
}

impl MediaRange {
    /// How specifically the range names `media` (`2` exact, `1` `type/*`, `0` `*/*`), or
    /// `None` when it does not match it.
    fn specificity(&self, kind: &str, subtype: &str) -> Option<u8> {
        match (self.kind.as_str(), self.subtype.as_str()) {
            ("*", "*") => Some(0),
            (k, "*") if k == kind => Some(1),
            (k, s) if k == kind && s == subtype => Some(2),
            _ => None,
        }
    }
}

/// The ranges of every `Accept` header of the request, in order; a range that does not parse
/// (no `/`, a q outside [0, 1]) is skipped, as if the client had not sent it.
fn media_ranges(headers: &HeaderMap) -> Vec<MediaRange> {
    headers
        .get_all(header::ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .filter_map(parse_range)
        .collect()
}

fn parse_range(text: &str) -> Option<MediaRange> {
    let mut parts = text.split(';');
    let media = parts.next()?.trim().to_ascii_lowercase();
    let (kind, subtype) = media.split_once('/')?;
    if kind.is_empty() || subtype.is_empty() {
        return None;
    }
    let mut q = 1.0;
    for parameter in parts {
        if let Some((name, value)) = parameter.split_once('=') {
            if name.trim().eq_ignore_ascii_case("q") {
                q = value
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|q| (0.0..=1.0).contains(q))?;
            }
        }
    }
    Some(MediaRange {
        kind: kind.trim().to_string(),
        subtype: subtype.trim().to_string(),
        q,
    })
}

/// The weight the ranges give `media` — the q of its most specific match, 0 when none matches
/// — and where that range stands in the header (the earlier, the more the client meant it).
fn weight(ranges: &[MediaRange], media: &str) -> (f64, usize) {
    let (kind, subtype) = media.split_once('/').unwrap_or((media, ""));
    ranges
        .iter()
        .enumerate()
        .filter_map(|(at, r)| r.specificity(kind, subtype).map(|s| (s, r.q, at)))
        // The most specific range decides; of equally specific ones the first sent.
        .fold(None::<(u8, f64, usize)>, |best, found| match best {
            Some(b) if b.0 >= found.0 => best,
            _ => Some(found),
        })
        .map_or((0.0, usize::MAX), |(_, q, at)| (q, at))
}

/// Which of `offered` (the route's default first) to answer in.
pub fn choose<'a>(headers: &HeaderMap, offered: &[&'a str]) -> Result<&'a str, NotAcceptable> {
    let ranges = media_ranges(headers);
    if ranges.is_empty() {
        // No Accept (or none that parses): anything is acceptable.
        return Ok(offered[0]);
    }
    let mut best: Option<(&str, f64, usize)> = None;
    for media in offered {
        let (q, at) = weight(&ranges, media);
        let better = match best {
            None => true,
            Some((_, bq, bat)) => q > bq || (q == bq && at < bat),
        };
        if q > 0.0 && better {
            best = Some((media, q, at));
        }
    }
    best.map(|(media, _, _)| media)
        .ok_or_else(|| NotAcceptable {
            offered: offered.iter().map(|m| m.to_string()).collect(),
            accept: headers
                .get_all(header::ACCEPT)
                .iter()
                .filter_map(|v| v.to_str().ok())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// The `Content-Type` of a chosen media type: a `text/` type says its charset (the documents
/// served this way are UTF-8).
pub fn content_type(media: &str) -> HeaderValue {
    let value = if media.starts_with("text/") {
        HeaderValue::from_str(&format!("{media}; charset=utf-8"))
    } else {
        HeaderValue::from_str(media)
    };
    value.unwrap_or(HeaderValue::from_static("application/octet-stream"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accept(value: &str) -> HeaderMap {
        let mut headers = HeaderMap::new();
        headers.insert(header::ACCEPT, HeaderValue::from_str(value).unwrap());
        headers
    }

    const XML: [&str; 2] = ["application/xml", "text/xml"];

    #[test]
    fn without_accept_or_with_a_wildcard_the_default() {
        assert_eq!(choose(&HeaderMap::new(), &XML), Ok("application/xml"));
        assert_eq!(choose(&accept("*/*"), &XML), Ok("application/xml"));
        assert_eq!(choose(&accept("text/xml"), &XML), Ok("text/xml"));
        // Equal weights: the client's order, then (one wildcard for both) the route's.
        assert_eq!(
            choose(&accept("Text/XML, application/xml"), &XML),
            Ok("text/xml")
        );
        assert_eq!(
            choose(&accept("application/xml, text/xml"), &XML),
            Ok("application/xml")
        );
        assert_eq!(choose(&accept("text/*, */*"), &XML), Ok("text/xml"));
    }

    #[test]
    fn the_highest_q_wins_and_q_zero_excludes() {
        assert_eq!(
            choose(&accept("application/xml;q=0.5, text/xml"), &XML),
            Ok("text/xml")
        );
        assert_eq!(
            choose(&accept("text/xml;q=0.2, */*;q=0.1"), &XML),
            Ok("text/xml")
        );
        assert_eq!(
            choose(&accept("*/*, application/xml;q=0"), &XML),
            Ok("text/xml")
        );
        // The more specific range decides, whatever the order: text/* does not re-admit it.
        assert_eq!(
            choose(&accept("text/xml;q=0, text/*"), &XML),
            Err(NotAcceptable {
                offered: vec!["application/xml".into(), "text/xml".into()],
                accept: "text/xml;q=0, text/*".into(),
            })
        );
    }

    #[test]
    fn nothing_acceptable_is_an_error_naming_what_is_offered() {
        let err = choose(&accept("image/png"), &XML).unwrap_err();
        assert_eq!(
            err.to_string(),
            "this route answers application/xml or text/xml; the Accept header allows none of them: image/png"
        );
        assert!(choose(&accept("*/*;q=0"), &XML).is_err());
    }

    #[test]
    fn a_range_that_does_not_parse_is_ignored() {
        assert_eq!(
            choose(&accept("text/xml;q=2, text/xml;q=abc"), &XML),
            Ok("application/xml")
        );
        assert_eq!(choose(&accept("nonsense, text/xml"), &XML), Ok("text/xml"));
    }
}
