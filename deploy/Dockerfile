# syntax=docker/dockerfile:1
# hevsize-server in a container: a build stage that compiles the project and
# packs the .deb (cmake/packaging.cmake), and a runtime stage that installs
# only that .deb (with its Debian 12 library dependencies) and runs the
# server as an unprivileged user.
#
#   docker build -f deploy/Dockerfile -t hevsize:0.1.0 .        # from the repository root
#   docker run -d --name hevsize -p 127.0.0.1:50051:50051 -p 127.0.0.1:9464:9464 \
#       -v hevsize-data:/var/lib/hevsize hevsize:0.1.0
#   docker inspect --format '{{.State.Health.Status}}' hevsize    # healthy once SERVING
#
# Or deploy/docker-compose.yml. The container listens on 0.0.0.0 inside its
# network namespace; publish the ports on 127.0.0.1 (as above) unless TLS and
# tokens are configured (see docs/operations/deploy.md).

# ---- build ----
FROM debian:12 AS build
WORKDIR /src
COPY deploy/install_deps.sh deploy/install_deps.sh
# dpkg-dev: dpkg-shlibdeps, so that the .deb lists its library dependencies.
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends dpkg-dev file \
 && HEVSIZE_SKIP_BROWSER_DEPS=1 bash deploy/install_deps.sh \
 && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DHEVSIZE_BUILD_TESTS=OFF -DHEVSIZE_BUILD_BENCHMARKS=OFF \
 && cmake --build /build -j"$(nproc)" \
 && cd /build && cpack -G DEB \
 && mkdir /out && cp /build/hevsize_*.deb /out/

# ---- runtime ----
FROM debian:12-slim AS runtime
COPY --from=build /out/ /tmp/deb/
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends /tmp/deb/hevsize_*.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/deb \
 && groupadd --system --gid 10001 hevsize \
 && useradd --system --uid 10001 --gid hevsize --home-dir /var/lib/hevsize --no-create-home \
            --shell /usr/sbin/nologin hevsize \
 && install -d -o hevsize -g hevsize -m 0750 /var/lib/hevsize
USER 10001:10001
WORKDIR /var/lib/hevsize
VOLUME ["/var/lib/hevsize"]
# 50051: gRPC (hevsize.v1.SizingService, grpc.health.v1); 9464: Prometheus /metrics;
# 8080: the dashboard (--http-listen).
EXPOSE 50051 9464 8080
# grpc.health.v1.Health/Check through the server's own probe (plaintext).
HEALTHCHECK --interval=15s --timeout=5s --start-period=30s --retries=3 \
  CMD ["hevsize-server", "--probe", "127.0.0.1:50051"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["hevsize-server"]
# Tokens are on: mount the directory deploy/make_credentials.sh makes at
# /run/secrets (read-only), e.g.
#   docker run -v "$PWD/deploy/secrets:/run/secrets:ro" -v hevsize-data:/var/lib/hevsize \
#     -v "$PWD/deploy/cycles:/etc/hevsize/cycles:ro" -p 127.0.0.1:50051:50051 -p 127.0.0.1:8080:8080 hevsize:0.1.0
# TLS (optional): add --tls-cert /run/secrets/tls.crt --tls-key /run/secrets/tls.key
# [--tls-client-ca /run/secrets/ca.crt]. Route CSVs in /etc/hevsize/cycles are
# served under their file names (--cycles-dir; an absent directory is logged).
CMD ["--listen", "0.0.0.0:50051", "--db", "/var/lib/hevsize/hevsize.db", \
     "--metrics-listen", "0.0.0.0:9464", "--http-listen", "0.0.0.0:8080", \
     "--cycles-dir", "/etc/hevsize/cycles", "--tokens", "/run/secrets/tokens", "--log-format", "json"]
