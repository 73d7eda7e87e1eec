# Stride: multi-stage build on Debian 12.
#   build stage:   installs the toolchain, runs the whole test suite, trains the default model
#   runtime stage: slim image with the shared libraries, the binary, the viewer and the model
# Build from the repository root:  docker build -f docker/Dockerfile -t stride .

FROM debian:bookworm AS build
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update && apt-get install -y --no-install-recommends \
        build-essential cmake pkg-config git ca-certificates sudo \
        libwebsockets-dev libjansson-dev liblapacke-dev libopenblas-dev \
        nodejs npm clang-format \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# The same command as CI: installs what the tests need, builds with -Werror, runs everything.
RUN make test
RUN make build && build/release/stride train --out /out/models/default.gpdm \
    && cp build/release/stride /out/stride && cp -r web /out/web

FROM debian:bookworm-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive OPENBLAS_NUM_THREADS=1
RUN apt-get update && apt-get install -y --no-install-recommends \
        libwebsockets17 libjansson4 liblapacke libopenblas0-pthread \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home /opt/stride stride
COPY --from=build /out/ /opt/stride/
USER stride
WORKDIR /opt/stride
EXPOSE 8080
# Slim has no curl: ask /healthz over bash's /dev/tcp.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
    CMD bash -c 'exec 3<>/dev/tcp/127.0.0.1/8080 && printf "GET /healthz HTTP/1.0\r\n\r\n" >&3 && head -1 <&3 | grep -q " 200 "'
STOPSIGNAL SIGTERM
ENTRYPOINT ["/opt/stride/stride", "serve"]
CMD ["--host", "0.0.0.0", "--port", "8080", "--model", "/opt/stride/models/default.gpdm", "--web", "/opt/stride/web"]
