//! Strict query-string parsing that names the offending parameter in every error.
//!
//! axum's `Query<T>` reports a bad float without saying which parameter held it, so handlers
//! parse through [`QueryParams`] instead: unknown or repeated parameters, empty values and
//! malformed numbers or booleans are all 400s that say which parameter and why.

use std::borrow::Cow;

use super::error::ApiError;

/// A parsed query string, restricted to the parameters a route accepts. Names and values borrow
/// from the query string unless percent-decoding changed them (no copy on the hot path).
#[derive(Debug, Clone, Default)]
pub struct QueryParams<'a> {
    pairs: Vec<(Cow<'a, str>, Cow<'a, str>)>,
}

impl<'a> QueryParams<'a> {
    /// Parses `raw`, refusing any parameter not in `allowed` and any repeated parameter.
    pub fn parse(raw: Option<&'a str>, allowed: &[&str]) -> Result<Self, ApiError> {
        let mut pairs: Vec<(Cow<'a, str>, Cow<'a, str>)> = Vec::with_capacity(allowed.len());
        for (name, value) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
            if !allowed.contains(&name.as_ref()) {
                return Err(ApiError::BadRequest {
                    parameter: Some(name.to_string()),
                    detail: format!("unknown query parameter '{name}'"),
                    valid: Some(allowed.iter().map(|s| s.to_string()).collect()),
                });
            }
            if pairs.iter().any(|(n, _)| *n == name) {
                return Err(ApiError::bad_request(
                    name.as_ref(),
                    format!("query parameter '{name}' is given more than once"),
                ));
            }
            pairs.push((name, value));
        }
        Ok(Self { pairs })
    }

    /// The raw value, if present; an empty value is an error (it is never what a client means).
    /// Only the empty string is "empty": the OpenAPI document says `minLength: 1`, and a value of
    /// blanks is judged like any other (an unknown dataset, a malformed number).
    pub fn text(&self, name: &str) -> Result<Option<&str>, ApiError> {
        match self.pairs.iter().find(|(n, _)| n == name) {
            None => Ok(None),
            Some((_, v)) if v.is_empty() => Err(ApiError::bad_request(
                name,
                format!("query parameter '{name}' is empty"),
            )),
            Some((_, v)) => Ok(Some(v.as_ref())),
        }
    }

    /// A comma-separated list, which may be empty (`without=` names no muscle): unlike
    /// [`Self::text`], an empty value is the empty list, not a mistake.
    pub fn list(&self, name: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_ref())
    }

    pub fn required_text(&self, name: &str) -> Result<&str, ApiError> {
        self.text(name)?.ok_or_else(|| {
            ApiError::bad_request(name, format!("query parameter '{name}' is required"))
        })
    }

    /// A number; NaN and infinities parse (they are range errors, judged by the caller).
    pub fn number(&self, name: &str) -> Result<Option<f64>, ApiError> {
        self.text(name)?
            .map(|v| {
                v.trim().parse::<f64>().map_err(|_| {
                    ApiError::bad_request(
                        name,
                        format!("query parameter '{name}' must be a number, got '{v}'"),
                    )
                })
            })
            .transpose()
    }

    pub fn required_number(&self, name: &str) -> Result<f64, ApiError> {
        self.number(name)?.ok_or_else(|| {
            ApiError::bad_request(name, format!("query parameter '{name}' is required"))
        })
    }

    /// `true` or `false` (case-insensitive).
    pub fn boolean(&self, name: &str) -> Result<Option<bool>, ApiError> {
        self.text(name)?
            .map(|v| match v.trim().to_ascii_lowercase().as_str() {
                "true" => Ok(true),
                "false" => Ok(false),
                _ => Err(ApiError::BadRequest {
                    parameter: Some(name.to_string()),
                    detail: format!("query parameter '{name}' must be true or false, got '{v}'"),
                    valid: Some(vec!["true".into(), "false".into()]),
                }),
            })
            .transpose()
    }

    /// One of `choices`.
    pub fn choice<'c>(&self, name: &str, choices: &[&'c str]) -> Result<Option<&'c str>, ApiError> {
        self.text(name)?
            .map(|v| {
                choices
                    .iter()
                    .copied()
                    .find(|c| *c == v)
                    .ok_or_else(|| ApiError::BadRequest {
                        parameter: Some(name.to_string()),
                        detail: format!(
                            "query parameter '{name}' must be one of {}, got '{v}'",
                            choices.join(", ")
                        ),
                        valid: Some(choices.iter().map(|s| s.to_string()).collect()),
                    })
            })
            .transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_and_repeated_parameters_are_refused() {
        let err = QueryParams::parse(Some("angel=90"), &["angle"]).unwrap_err();
        assert!(err.to_string().contains("angel"));
        let err = QueryParams::parse(Some("angle=90&angle=91"), &["angle"]).unwrap_err();
        assert!(err.to_string().contains("more than once"));
    }

    #[test]
    fn values_are_percent_decoded_and_typed() {
        let q = QueryParams::parse(
            Some("angle=1.5e2&flag=TRUE&m=long%5Fbiceps"),
            &["angle", "flag", "m"],
        )
        .unwrap();
        assert_eq!(q.number("angle").unwrap(), Some(150.0));
        assert_eq!(q.boolean("flag").unwrap(), Some(true));
        assert_eq!(q.text("m").unwrap(), Some("long_biceps"));
        assert!(q.number("m").is_err());
    }
}
