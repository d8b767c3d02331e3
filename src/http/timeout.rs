//! A request timeout that costs nothing for requests answered without waiting.
//!
//! tower-http's `TimeoutLayer` creates and polls its timer before the request's own future, so
//! every request registers a timer in the runtime's timer wheel and removes it again — about a
//! tenth of the service's CPU time for a microsecond effort query. Here the request is polled
//! first; only when it is not ready at once is the timer armed, with the deadline taken when
//! the request arrived, so the limit is the same.

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::http::{Request, Response, StatusCode};
use pin_project_lite::pin_project;
use tokio::time::{Instant, Sleep};
use tower::{Layer, Service};

/// Answers `status` with an empty body (turned into a problem further out) when the inner
/// service has not answered within `timeout` of the request's arrival.
#[derive(Debug, Clone, Copy)]
pub struct RequestTimeoutLayer {
    timeout: Duration,
    status: StatusCode,
}

impl RequestTimeoutLayer {
    pub fn new(status: StatusCode, timeout: Duration) -> Self {
        Self { timeout, status }
    }
}

impl<S> Layer<S> for RequestTimeoutLayer {
    type Service = RequestTimeout<S>;

    fn layer(&self, inner: S) -> Self::Service {
        RequestTimeout {
            inner,
            timeout: self.timeout,
            status: self.status,
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub struct RequestTimeout<S> {
    inner: S,
    timeout: Duration,
    status: StatusCode,
}

impl<S, ReqBody, ResBody> Service<Request<ReqBody>> for RequestTimeout<S>
where
    S: Service<Request<ReqBody>, Response = Response<ResBody>>,
    ResBody: Default,
{
    type Response = S::Response;
    type Error = S::Error;
    type Future = ResponseFuture<S::Future>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, request: Request<ReqBody>) -> Self::Future {
        ResponseFuture {
            inner: self.inner.call(request),
            sleep: None,
            deadline: Instant::now() + self.timeout,
            status: self.status,
        }
    }
}

pin_project! {
    pub struct ResponseFuture<F> {
        #[pin]
        inner: F,
        #[pin]
        sleep: Option<Sleep>,
        deadline: Instant,
        status: StatusCode,
    }
}

impl<F, ResBody, E> Future for ResponseFuture<F>
where
    F: Future<Output = Result<Response<ResBody>, E>>,
    ResBody: Default,
{
    type Output = Result<Response<ResBody>, E>;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let mut this = self.project();
        if let Poll::Ready(output) = this.inner.poll(cx) {
            return Poll::Ready(output);
        }
        if this.sleep.is_none() {
            this.sleep
                .set(Some(tokio::time::sleep_until(*this.deadline)));
        }
        let sleep = this.sleep.as_pin_mut().expect("armed just above");
        if sleep.poll(cx).is_ready() {
            // The route's own metrics middleware was dropped with the request: count it here.
            super::telemetry::count_refused("timeout");
            let mut response = Response::new(ResBody::default());
            *response.status_mut() = *this.status;
            return Poll::Ready(Ok(response));
        }
        Poll::Pending
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;
    use tower::ServiceExt;

    async fn slow(delay: Duration) -> Result<Response<String>, Infallible> {
        tokio::time::sleep(delay).await;
        Ok(Response::new("done".to_string()))
    }

    #[tokio::test]
    async fn a_request_that_answers_in_time_is_untouched() {
        let layer =
            RequestTimeoutLayer::new(StatusCode::SERVICE_UNAVAILABLE, Duration::from_secs(5));
        let reply = layer
            .layer(tower::service_fn(|_: Request<()>| {
                slow(Duration::from_millis(20))
            }))
            .oneshot(Request::new(()))
            .await
            .unwrap();
        assert_eq!(reply.status(), StatusCode::OK);
        assert_eq!(reply.body(), "done");
    }

    #[tokio::test]
    async fn the_deadline_counts_from_arrival_not_from_the_first_wait() {
        let layer =
            RequestTimeoutLayer::new(StatusCode::SERVICE_UNAVAILABLE, Duration::from_millis(300));
        let mut service = layer.layer(tower::service_fn(|_: Request<()>| {
            slow(Duration::from_secs(10))
        }));
        let arrived = std::time::Instant::now();
        let future = service.ready().await.unwrap().call(Request::new(()));
        // The request sits unpolled for most of its budget (a busy runtime): the timer armed at
        // its first wait must keep the deadline of its arrival, not start a fresh 300 ms.
        std::thread::sleep(Duration::from_millis(250));
        let reply = future.await.unwrap();
        let took = arrived.elapsed();
        assert_eq!(reply.status(), StatusCode::SERVICE_UNAVAILABLE);
        assert!(reply.body().is_empty());
        assert!(
            took >= Duration::from_millis(300) && took < Duration::from_millis(450),
            "answered after {took:?}"
        );
    }
}
