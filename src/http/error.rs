//! The service's error type and its RFC 9457 `application/problem+json` rendering.
//!
//! Every failure a handler can meet becomes one [`ApiError`] variant whose doc names its status;
//! `status()` is the one match from variant to status code. 5xx details are logged, never
//! returned. The application's [`AppError`] converts with `From` so `?` works, keeping its
//! kind, parameter, valid values and message — and, for a failure, its source.

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use crate::app::error::BoxError;
use crate::app::AppError;
use crate::jobs::JobError;

/// Media type of every error body.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// An RFC 9457 problem details object, with the offending parameter and valid values when known.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Problem {
    /// A URI naming the kind of problem (stable; clients may switch on it).
    #[schema(example = "urn:elbow-effort:problem:out-of-range")]
    #[serde(rename = "type")]
    pub kind: String,
    /// Short, human summary of the kind of problem.
    pub title: String,
    /// The HTTP status code (always an error status).
    #[schema(minimum = 400, maximum = 599)]
    pub status: u16,
    /// What exactly went wrong, for a human.
    pub detail: String,
    /// The query parameter, path segment or body field the problem is about.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parameter: Option<String>,
    /// The values that would have been accepted, when they are a short list.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub valid: Option<Vec<String>>,
}

/// Everything that can go wrong in a request.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// 400: a parameter is missing, duplicated, unknown or not of its type.
    #[error("{detail}")]
    BadRequest {
        parameter: Option<String>,
        detail: String,
        valid: Option<Vec<String>>,
    },
    /// 404: an unknown muscle, dataset or route.
    #[error("{detail}")]
    NotFound {
        parameter: Option<String>,
        detail: String,
        valid: Option<Vec<String>>,
    },
    /// 401: a protected route without a valid API key (`WWW-Authenticate` says how).
    #[error("{0}")]
    Unauthorized(String),
    /// 405: the route exists but not with this method.
    #[error("method not allowed on this route")]
    MethodNotAllowed,
    /// 406: the client accepts no representation the route can give.
    #[error("{0}")]
    NotAcceptable(String),
    /// 422: well-formed but outside what the model can answer.
    #[error("{detail}")]
    Unprocessable { parameter: String, detail: String },
    /// 409: the resource is not in a state that allows this (a result of an unfinished job).
    #[error("{0}")]
    Conflict(String),
    /// 413: a request body, or a batch, larger than its limit; the detail states the limit.
    #[error("{0}")]
    PayloadTooLarge(String),
    /// 415: a request body that is not JSON.
    #[error("{0}")]
    UnsupportedMediaType(String),
    /// 503 with Retry-After: the job queue is full.
    #[error("{detail}")]
    QueueFull {
        detail: String,
        retry_after_secs: u64,
    },
    /// 503 with Retry-After: what the answer needs (an FE model's condensed segments) is being
    /// computed.
    #[error("{detail}")]
    Warming {
        detail: String,
        retry_after_secs: u64,
    },
    /// 503 with Retry-After: the job store's database cannot be reached; effort routes still
    /// answer, job routes wait for it.
    #[error("{detail}")]
    StoreUnavailable {
        detail: String,
        retry_after_secs: u64,
    },
    /// 503: the service is starting and has no dataset yet.
    #[error("{0}")]
    NotReady(String),
    /// 503: too many requests in flight; retry after a moment.
    #[error("the service is at its concurrency limit: {0}")]
    Overloaded(String),
    /// 500: a bug or a failure of the service; the source is logged, the client sees a
    /// generic message.
    #[error("internal error: {0}")]
    Internal(#[source] BoxError),
}

impl ApiError {
    pub fn bad_request(parameter: impl Into<String>, detail: impl Into<String>) -> Self {
        Self::BadRequest {
            parameter: Some(parameter.into()),
            detail: detail.into(),
            valid: None,
        }
    }

    pub fn unprocessable(parameter: impl Into<String>, detail: impl Into<String>) -> Self {
        Self::Unprocessable {
            parameter: parameter.into(),
            detail: detail.into(),
        }
    }

    pub fn not_found(parameter: &str, detail: impl Into<String>, valid: Vec<String>) -> Self {
        Self::NotFound {
            parameter: Some(parameter.to_string()),
            detail: detail.into(),
            valid: Some(valid),
        }
    }

    pub fn internal(source: impl Into<BoxError>) -> Self {
        Self::Internal(source.into())
    }

    pub fn status(&self) -> StatusCode {
        match self {
            Self::BadRequest { .. } => StatusCode::BAD_REQUEST,
            Self::NotFound { .. } => StatusCode::NOT_FOUND,
            Self::Unauthorized(_) => StatusCode::UNAUTHORIZED,
            Self::MethodNotAllowed => StatusCode::METHOD_NOT_ALLOWED,
            Self::NotAcceptable(_) => StatusCode::NOT_ACCEPTABLE,
            Self::Unprocessable { .. } => StatusCode::UNPROCESSABLE_ENTITY,
            Self::Conflict(_) => StatusCode::CONFLICT,
            Self::PayloadTooLarge(_) => StatusCode::PAYLOAD_TOO_LARGE,
            Self::UnsupportedMediaType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Self::NotReady(_)
            | Self::Overloaded(_)
            | Self::QueueFull { .. }
            | Self::StoreUnavailable { .. }
            | Self::Warming { .. } => StatusCode::SERVICE_UNAVAILABLE,
            Self::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            Self::BadRequest { .. } => "urn:elbow-effort:problem:bad-request",
            Self::NotFound { .. } => "urn:elbow-effort:problem:not-found",
            Self::Unauthorized(_) => "urn:elbow-effort:problem:unauthorized",
            Self::MethodNotAllowed => "urn:elbow-effort:problem:method-not-allowed",
            Self::NotAcceptable(_) => "urn:elbow-effort:problem:not-acceptable",
            Self::Unprocessable { .. } => "urn:elbow-effort:problem:out-of-range",
            Self::NotReady(_) => "urn:elbow-effort:problem:not-ready",
            Self::Overloaded(_) => "urn:elbow-effort:problem:overloaded",
            Self::Conflict(_) => "urn:elbow-effort:problem:conflict",
            Self::PayloadTooLarge(_) => "urn:elbow-effort:problem:too-large",
            Self::UnsupportedMediaType(_) => "urn:elbow-effort:problem:unsupported-media-type",
            Self::QueueFull { .. } => "urn:elbow-effort:problem:queue-full",
            Self::Warming { .. } => "urn:elbow-effort:problem:warming",
            Self::StoreUnavailable { .. } => "urn:elbow-effort:problem:store-unavailable",
            Self::Internal(_) => "urn:elbow-effort:problem:internal",
        }
    }

    pub fn to_problem(&self) -> Problem {
        let status = self.status();
        let (parameter, valid) = match self {
            Self::BadRequest {
                parameter, valid, ..
            }
            | Self::NotFound {
                parameter, valid, ..
            } => (parameter.clone(), valid.clone()),
            Self::Unprocessable { parameter, .. } => (Some(parameter.clone()), None),
            _ => (None, None),
        };
        let detail = match self {
            Self::Internal(_) => {
                "the server met an unexpected condition; it has been logged".to_string()
            }
            other => other.to_string(),
        };
        Problem {
            kind: self.kind().to_string(),
            title: status.canonical_reason().unwrap_or("Error").to_string(),
            status: status.as_u16(),
            detail,
            parameter,
            valid,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        if let Self::Internal(source) = &self {
            // The crate's errors write their cause into their message, so that is the whole story.
            tracing::error!(detail = %source, "internal error");
        }
        let mut response = problem_response(self.status(), &self.to_problem());
        if let Self::QueueFull {
            retry_after_secs, ..
        }
        | Self::Warming {
            retry_after_secs, ..
        }
        | Self::StoreUnavailable {
            retry_after_secs, ..
        } = &self
        {
            if let Ok(v) = HeaderValue::from_str(&retry_after_secs.to_string()) {
                response.headers_mut().insert(header::RETRY_AFTER, v);
            }
        }
        response
    }
}

/// Renders a problem with the right status and media type.
pub fn problem_response(status: StatusCode, problem: &Problem) -> Response {
    let body = serde_json::to_vec(problem).unwrap_or_else(|_| b"{}".to_vec());
    let mut response = (status, body).into_response();
    response
        .headers_mut()
        .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
    response
}

impl From<AppError> for ApiError {
    fn from(err: AppError) -> Self {
        match err {
            AppError::NotFound {
                parameter,
                detail,
                valid,
            } => ApiError::NotFound {
                parameter: Some(parameter),
                detail,
                valid,
            },
            AppError::Malformed {
                parameter,
                detail,
                valid,
            } => ApiError::BadRequest {
                parameter: Some(parameter),
                detail,
                valid,
            },
            AppError::OutOfRange { parameter, detail } => {
                ApiError::Unprocessable { parameter, detail }
            }
            AppError::Conflict(detail) => ApiError::Conflict(detail),
            AppError::TooLarge(detail) => ApiError::PayloadTooLarge(detail),
            AppError::NotReady(detail) => ApiError::NotReady(detail),
            AppError::QueueFull {
                detail,
                retry_after_secs,
            } => ApiError::QueueFull {
                detail,
                retry_after_secs,
            },
            AppError::Warming {
                detail,
                retry_after_secs,
            } => ApiError::Warming {
                detail,
                retry_after_secs,
            },
            AppError::StoreUnavailable {
                detail,
                retry_after_secs,
            } => ApiError::StoreUnavailable {
                detail,
                retry_after_secs,
            },
            AppError::Internal { source } => ApiError::Internal(source),
        }
    }
}

impl From<super::negotiate::NotAcceptable> for ApiError {
    fn from(err: super::negotiate::NotAcceptable) -> Self {
        ApiError::NotAcceptable(err.to_string())
    }
}

impl From<JobError> for ApiError {
    fn from(err: JobError) -> Self {
        AppError::from(err).into()
    }
}
