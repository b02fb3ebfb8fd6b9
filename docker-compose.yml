# LaC on one host as it is deployed in the field: the cloud (zenoh router, reasoner, HTTP
# API) next to a fixture OpenAI-compatible VLM, the edge as the robot's onboard process,
# and the simulator as the robot. `docker-compose up` runs the dynamic door scenario end
# to end; tests/compose/run.sh injects faults into it.
#
#   deploy/build-images.sh     # binaries, a registry-free base image, the four images
#   docker-compose up          # then watch http://127.0.0.1:18088 (dashboard)
#
# Networks: `robot` joins the simulator and the edge (the robot's own network), `uplink`
# joins the edge and the cloud (the link that fails), `backend` joins the cloud and the
# VLM. Configuration: the files in deploy/compose/ mounted at /etc/lac, plus environment
# (RUST_LOG, OPENAI_BASE_URL, OPENAI_API_KEY, LAC_SIM_*). Ports are published on
# 127.0.0.1 only.
version: "2.4"

x-build-args: &build-args
  BASE_IMAGE: "${LAC_BASE_IMAGE:-debian:bookworm-slim}"
  BIN_DIR: "${LAC_BIN_DIR:-target/release}"

services:
  vlm:
    image: "lac-fixture-vlm:${LAC_IMAGE_TAG:-local}"
    build: { context: ., dockerfile: deploy/Dockerfile.fixture-vlm, args: *build-args }
    init: true
    environment:
      RUST_LOG: "${LAC_LOG:-info}"
      FIXTURE_VLM_LATENCY_MS: "${LAC_VLM_LATENCY_MS:-250}"
    volumes:
      - ./deploy/compose/vlm-replies.json:/etc/lac/vlm-replies.json:ro
    networks: [backend]
    healthcheck:
      test: ["CMD", "busybox", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1:8080/healthz"]
      interval: 2s
      timeout: 2s
      retries: 15

  cloud:
    image: "lac-cloud:${LAC_IMAGE_TAG:-local}"
    build: { context: ., dockerfile: deploy/Dockerfile.cloud, args: *build-args }
    init: true
    depends_on:
      vlm: { condition: service_healthy }
    environment:
      RUST_LOG: "${LAC_LOG:-info,zenoh=warn}"
      OPENAI_BASE_URL: "${OPENAI_BASE_URL:-http://vlm:8080/v1}"
      OPENAI_API_KEY: "${OPENAI_API_KEY:-}"
    volumes:
      - cloud-data:/var/lib/lac
      - ./deploy/compose/cloud.toml:/etc/lac/cloud.toml:ro
    networks: [backend, uplink]
    ports:
      - "127.0.0.1:${LAC_CLOUD_HTTP_PORT:-18088}:8088"
      - "127.0.0.1:${LAC_CLOUD_ZENOH_PORT:-17447}:7447"
    healthcheck:
      test: ["CMD", "busybox", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1:8088/healthz"]
      interval: 2s
      timeout: 2s
      retries: 15

  edge:
    image: "lac-edge:${LAC_IMAGE_TAG:-local}"
    build: { context: ., dockerfile: deploy/Dockerfile.edge, args: *build-args }
    init: true
    depends_on:
      cloud: { condition: service_healthy }
    environment:
      RUST_LOG: "${LAC_LOG:-info,zenoh=warn}"
    volumes:
      - edge-data:/var/lib/lac
      - ./deploy/compose/edge.toml:/etc/lac/edge.toml:ro
    networks: [uplink, robot]
    ports:
      - "127.0.0.1:${LAC_EDGE_HTTP_PORT:-19090}:9090"
      - "127.0.0.1:${LAC_EDGE_ZENOH_PORT:-17448}:7448"
    stop_grace_period: 20s
    healthcheck:
      test: ["CMD", "busybox", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1:9090/healthz"]
      interval: 2s
      timeout: 2s
      retries: 15

  sim:
    image: "lac-sim:${LAC_IMAGE_TAG:-local}"
    build: { context: ., dockerfile: deploy/Dockerfile.sim, args: *build-args }
    init: true
    depends_on:
      edge: { condition: service_healthy }
    environment:
      RUST_LOG: "${LAC_LOG:-info,zenoh=warn}"
      LAC_SIM_SCENARIO: "/usr/share/lac/scenarios/${LAC_SCENARIO:-dynamic_door}.toml"
      LAC_SIM_ROUTE: "${LAC_ROUTE:-0}"
      LAC_SIM_ZENOH_CONNECT: "tcp/edge:7448"
      LAC_SIM_HTTP: "0.0.0.0:8090"
      LAC_SIM_REALTIME_FACTOR: "${LAC_REALTIME_FACTOR:-1.0}"
    command: ["lac-sim", "serve"]
    networks: [robot]
    ports:
      - "127.0.0.1:${LAC_SIM_HTTP_PORT:-18090}:8090"
    healthcheck:
      test: ["CMD", "busybox", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1:8090/healthz"]
      interval: 2s
      timeout: 2s
      retries: 15

networks:
  robot: {}
  uplink: {}
  backend: {}

volumes:
  cloud-data: {}
  edge-data: {}
