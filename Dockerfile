# syntax=docker/dockerfile:1

# Build: the same `cargo build --release --locked` as anywhere else.
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked

# Run: a slim Debian of the same release as the build image (same glibc).
FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin satrack
COPY --from=build /src/target/release/satrack /usr/local/bin/satrack
USER 10001
ENV SATRACK_BIND=0.0.0.0:8080
# Probes and the Prometheus scrape: outside the public port's connection limit.
ENV SATRACK_ADMIN_BIND=0.0.0.0:8081
EXPOSE 8080 8081
HEALTHCHECK --interval=15s --timeout=5s --start-period=5s --retries=3 CMD ["/usr/local/bin/satrack", "healthcheck"]
ENTRYPOINT ["/usr/local/bin/satrack"]
