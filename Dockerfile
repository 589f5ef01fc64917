# stirling-lab: multi-stage release build; the runtime image holds the binary, the page's static
# files and a data volume, and runs as a non-root user.
FROM rust:1-bookworm AS build
# The core's WebAssembly module, which build.rs builds and the binary embeds.
RUN rustup target add wasm32-unknown-unknown
WORKDIR /src
COPY Cargo.toml Cargo.lock build.rs rust-toolchain.toml ./
COPY core core
COPY wasm wasm
COPY src src
COPY templates templates
COPY static static
RUN cargo build --release --locked --bin stirling-lab

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home-dir /app --shell /usr/sbin/nologin stirling \
 && mkdir -p /app /data && chown stirling:stirling /data
WORKDIR /app
COPY --from=build /src/target/release/stirling-lab /usr/local/bin/stirling-lab
COPY static /app/static
ENV STIRLING_ADDR=0.0.0.0:3000 \
    STIRLING_STATIC_DIR=/app/static \
    STIRLING_DATA_DIR=/data
VOLUME /data
EXPOSE 3000
USER stirling
# Readiness (/api/ready: the store takes a write); `healthcheck --live` asks only /api/health.
HEALTHCHECK --interval=15s --timeout=5s --start-period=5s --retries=3 \
  CMD ["stirling-lab", "healthcheck", "--addr", "127.0.0.1:3000"]
CMD ["stirling-lab", "serve"]
