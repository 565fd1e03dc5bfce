# nonobtuse-server image: a Debian bookworm builder with the -dev packages, then
# a slim runtime with only the shared libraries the binary links, a non-root
# user and a health check. tests/server/docker.test.mjs checks both package
# lists against packages.txt.
#
#   docker build -t nonobtuse-server:0.1.0 .
#   docker run --rm -p 8080:8080 nonobtuse-server:0.1.0

FROM debian:bookworm AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      build-essential \
      cmake \
      pkg-config \
      libopenmesh-dev \
      libdraco-dev \
      libmeshoptimizer-dev \
      libtinygltf-dev \
      libstb-dev \
      nlohmann-json3-dev \
      libcpp-httplib-dev \
      libhiredis-dev \
      libeigen3-dev \
      nodejs \
      npm \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# The page at / is bundled from web/'s npm packages and compiled into the binary.
RUN scripts/install-npm web \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DNONOBTUSE_BUILD_TESTS=OFF -DNONOBTUSE_BUILD_BENCH=OFF \
 && cmake --build build -j"$(nproc)" --target nonobtuse-server nonobtuse \
 && strip build/bin/nonobtuse-server build/bin/nonobtuse

FROM debian:bookworm-slim AS runtime
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libopenmesh1 \
      libdraco7 \
      libmeshoptimizer2d \
      libcpp-httplib0.11 \
      libssl3 \
      libbrotli1 \
      zlib1g \
      libstdc++6 \
      libhiredis0.14 \
      ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin nonobtuse
COPY --from=build /src/build/bin/nonobtuse-server /src/build/bin/nonobtuse /usr/local/bin/
USER 10001:10001
ENV NONOBTUSE_HOST=0.0.0.0 \
    NONOBTUSE_PORT=8080
EXPOSE 8080
# The server probes itself (no curl in the image); it reads the same NONOBTUSE_* variables.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD ["nonobtuse-server", "--healthcheck"]
# SIGTERM drains: queued and running jobs finish within NONOBTUSE_DRAIN_GRACE_S.
STOPSIGNAL SIGTERM
ENTRYPOINT ["nonobtuse-server"]
