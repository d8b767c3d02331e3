# elbow-effort: multi-stage build with a dependency-caching stage (cargo-chef), a distroless
# runtime, a numeric non-root user and a shell-free HEALTHCHECK (the binary's own `healthcheck`).
#
#   docker build -t elbow-effort .
#   docker run --rm -p 8080:8080 -v elbow-effort-data:/data elbow-effort

ARG RUST_VERSION=1.95
FROM rust:${RUST_VERSION}-slim-bookworm AS chef
RUN cargo install cargo-chef --locked --version 0.1.78
WORKDIR /app

# Only the manifests decide the dependency layer, so editing src/ does not rebuild it.
FROM chef AS planner
COPY Cargo.toml Cargo.lock build.rs ./
COPY src ./src
COPY benches ./benches
RUN cargo chef prepare --recipe-path recipe.json

FROM chef AS builder
COPY --from=planner /app/recipe.json recipe.json
RUN cargo chef cook --release --locked --recipe-path recipe.json
COPY Cargo.toml Cargo.lock build.rs ./
COPY src ./src
COPY benches ./benches
COPY fixtures ./fixtures
COPY openapi.yaml ./
RUN cargo build --release --locked --bin elbow-effort \
    && mkdir -p /data-skeleton

FROM gcr.io/distroless/cc-debian12:nonroot
COPY --from=builder /app/target/release/elbow-effort /usr/local/bin/elbow-effort
COPY --from=builder /app/fixtures /opt/elbow-effort/fixtures
COPY --from=builder --chown=65532:65532 /data-skeleton /data
ENV ELBOW_EFFORT_BIND=0.0.0.0 \
    ELBOW_EFFORT_PORT=8080 \
    ELBOW_EFFORT_DATA_DIR=/data \
    ELBOW_EFFORT_LOG_FORMAT=json
VOLUME ["/data"]
USER 65532:65532
EXPOSE 8080
HEALTHCHECK --interval=15s --timeout=5s --start-period=60s --retries=3 \
    CMD ["/usr/local/bin/elbow-effort", "healthcheck"]
ENTRYPOINT ["/usr/local/bin/elbow-effort"]
CMD ["serve"]
