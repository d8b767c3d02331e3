//! The pieces every page shares: the document head (style from `/assets/page.css`), the HTML
//! response, escaping and `<option>` lists.

use std::fmt::Write as _;

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};

pub use crate::http::plot::escape_xml as escape;

/// The opening of a page titled `title`, up to and including `<body>`.
pub fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" \
content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<link rel=\"stylesheet\" \
href=\"/assets/page.css\">\n</head>\n<body>\n",
        escape(title)
    )
}

/// `<option>`s of `choices` (value, label), `selected` marked.
pub fn options(choices: &[(String, String)], selected: &str) -> String {
    let mut out = String::new();
    for (value, label) in choices {
        let mark = if value == selected { " selected" } else { "" };
        let _ = write!(
            out,
            "<option value=\"{}\"{mark}>{}</option>",
            escape(value),
            escape(label)
        );
    }
    out
}

pub fn html_response(status: StatusCode, html: String) -> Response {
    let mut response = (status, html).into_response();
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/html; charset=utf-8"),
    );
    response
}
