//! The HTTP service: the only module that imports axum.
//!
//! [`router`] builds the whole `Router` (no listener), so tests drive it with `oneshot`;
//! [`serve::serve`] runs it with its job workers for `main`. Routes and the OpenAPI document come
//! from one table ([`api_router`]), so the spec cannot drift from what is served; the only
//! routes outside it are the pages for people (`routes::page`: `/`, `/explorer`, their assets),
//! which are not API operations. [`plot`] draws the plots as SVG. Handlers read
//! HTTP into the application's inputs and render its answers and errors: the use cases are
//! `app`'s. Depends on: `app`, `jobs` (the queue it serves), `dataset`, `model` and `muscles`
//! (the types it shows and documents), `sweep` (the engine hash of the metrics); never runs FE work on the async runtime.

pub mod auth;
pub mod caching;
pub mod error;
pub mod json;
pub mod middleware;
pub mod negotiate;
pub mod params;
pub mod plot;
pub mod routes;
pub mod serve;
pub mod signals;
pub mod state;
pub mod telemetry;
pub mod timeout;

use std::sync::Arc;

use axum::extract::Request;
use axum::http::StatusCode;
use axum::response::Response;
use axum::Router;
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

pub use error::{ApiError, Problem};
pub use middleware::HttpPolicy;
pub use state::AppState;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "elbow-effort",
        description = "How much force each elbow muscle must develop to hold a load at the wrist at a \
given elbow angle (isometric), from finite-element sweeps and the paper's fits (Eq. 4, Eq. 12).\n\n\
Conventions: angles are apertures in degrees (180 = fully extended, 44 = strongly flexed); `load` is \
the external vertical wrist load in N, downward for flexors and upward for extensors; the forearm's \
own weight is added by the model unless `include_forearm=false`. Errors are RFC 9457 \
`application/problem+json`.",
        license(name = "MIT OR Apache-2.0"),
    ),
    tags(
        (name = "effort", description = "Muscle efforts"),
        (name = "muscles", description = "The muscle catalogue"),
        (name = "datasets", description = "Sweeps and their fits"),
        (name = "plots", description = "The page's plots as SVG"),
        (name = "jobs", description = "Background FE re-solves"),
        (name = "operations", description = "Health and documents"),
    ),
    modifiers(&ApiKeySecurity),
    components(schemas(
        Problem,
        routes::effort::MuscleName,
        routes::plots::SingleMuscleName,
        crate::dataset::Method
    ))
)]
struct ApiDoc;

/// Declares the API-key scheme the job routes name (`security`): a bearer token, or the same
/// key as `X-Api-Key`. Declared as required, which a deployment with keys enforces; a service
/// started without keys (a laptop, the tests) leaves the routes open.
struct ApiKeySecurity;

impl utoipa::Modify for ApiKeySecurity {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "api_key",
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(
                        "An API key from --api-keys-file or ELBOW_EFFORT_API_KEYS, as \
                         `Authorization: Bearer <key>` (or `X-Api-Key: <key>`)",
                    ))
                    .build(),
            ),
        );
    }
}

/// Every documented route, with its handler and its OpenAPI entry.
fn api_router() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(ApiDoc::openapi())
        .routes(routes!(routes::effort::get_effort))
        .routes(routes!(routes::batch::post_effort_batch))
        .routes(routes!(routes::limits::get_limits))
        .routes(routes!(routes::capacity::get_capacity))
        .routes(routes!(routes::plots::get_curves))
        .routes(routes!(routes::plots::get_surface))
        .routes(routes!(routes::muscles::list_muscles))
        .routes(routes!(routes::datasets::list_datasets))
        .routes(routes!(routes::datasets::get_dataset))
        .routes(routes!(routes::datasets::get_sweep))
        .routes(routes!(routes::datasets::get_coefficients))
        .routes(routes!(routes::health::healthz))
        .routes(routes!(routes::health::readyz))
        .routes(routes!(routes::health::openapi_yaml))
        .routes(routes!(routes::health::metrics))
        .routes(routes!(routes::jobs::post_solve))
        .routes(routes!(routes::jobs::post_sweeps))
        .routes(routes!(routes::jobs::list_jobs))
        .routes(routes!(routes::jobs::get_job, routes::jobs::cancel_job))
        .routes(routes!(routes::jobs::get_result))
        .routes(routes!(routes::jobs::get_vtu))
}

/// The routes and the OpenAPI document of the service, the caching layer's headers declared
/// in it ([`caching::document`]).
fn router_and_document() -> (Router<AppState>, utoipa::openapi::OpenApi) {
    let (router, mut api) = api_router().split_for_parts();
    caching::document(&mut api);
    (router, api)
}

/// The OpenAPI document of the service, as `openapi.yaml` holds it.
pub fn openapi() -> utoipa::openapi::OpenApi {
    router_and_document().1
}

/// The OpenAPI document rendered as YAML.
pub fn openapi_yaml() -> String {
    openapi()
        .to_yaml()
        .expect("the OpenAPI document serialises to YAML")
}

/// The complete service with the default edge policy.
pub fn router(state: AppState) -> Router {
    router_with(state, &HttpPolicy::default())
}

/// The complete service: routes, per-route metrics, and the middleware stack of `policy`.
pub fn router_with(mut state: AppState, policy: &HttpPolicy) -> Router {
    let (router, api) = router_and_document();
    state.openapi_yaml = api
        .to_yaml()
        .expect("the OpenAPI document serialises to YAML")
        .into();
    state.openapi_json =
        Arc::new(serde_json::to_value(&api).expect("the OpenAPI document serialises to JSON"));
    telemetry::handle();
    let routed = router
        .merge(routes::page::router())
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .with_state(state)
        .layer(axum::middleware::from_fn(telemetry::track_requests));
    middleware::wrap(routed, policy)
}

/// The HTTP face of a worker process (`serve --role worker`): the probes and the metrics, each
/// as in the full service; anything else a 404 problem saying where it is served.
pub fn worker_router(state: AppState, policy: &HttpPolicy) -> Router {
    telemetry::handle();
    let routed = Router::new()
        .route("/healthz", axum::routing::get(routes::health::healthz))
        .route("/readyz", axum::routing::get(routes::health::readyz))
        .route("/metrics", axum::routing::get(routes::health::metrics))
        .fallback(not_on_a_worker)
        .with_state(state)
        .layer(axum::middleware::from_fn(telemetry::track_requests));
    middleware::wrap(routed, policy)
}

async fn not_on_a_worker(request: Request) -> Response {
    let detail = format!(
        "{} {} is not served here: this process is a job worker (--role worker), which serves \
         only /healthz, /readyz and /metrics; the API is on the api replicas",
        request.method(),
        request.uri().path()
    );
    let problem = ApiError::NotFound {
        parameter: None,
        detail,
        valid: None,
    };
    error::problem_response(StatusCode::NOT_FOUND, &problem.to_problem())
}

async fn not_found(request: Request) -> Response {
    let detail = format!("no route {} {}", request.method(), request.uri().path());
    let problem = ApiError::NotFound {
        parameter: None,
        detail,
        valid: None,
    };
    error::problem_response(StatusCode::NOT_FOUND, &problem.to_problem())
}

async fn method_not_allowed() -> Response {
    let problem = ApiError::MethodNotAllowed.to_problem();
    error::problem_response(StatusCode::METHOD_NOT_ALLOWED, &problem)
}
