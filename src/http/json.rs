//! JSON response bodies serialized into a buffer allocated once at about the right size.
//!
//! axum's `Json` starts from 128 bytes and grows by doubling, which for a muscle group's answer
//! (≈ 2.5 kB) means five reallocations and copies per request on the hottest route.

use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use super::error::ApiError;

/// `value` as an `application/json` response, serialized into `capacity` bytes reserved up front.
pub fn response<T: Serialize>(value: &T, capacity: usize) -> Response {
    let mut body = Vec::with_capacity(capacity);
    match serde_json::to_writer(&mut body, value) {
        Ok(()) => (
            // What axum's `Json` sets, so clients see no difference.
            [(
                header::CONTENT_TYPE,
                HeaderValue::from_static("application/json"),
            )],
            body,
        )
            .into_response(),
        Err(err) => {
            ApiError::Internal(format!("cannot serialize the response: {err}")).into_response()
        }
    }
}
