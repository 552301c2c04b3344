# hevsize-server with Docker Compose (the image of deploy/Dockerfile).
#
#   bash deploy/make_credentials.sh deploy/secrets          # tokens (once; not committed)
#   docker compose -f deploy/docker-compose.yml up -d --build
#   docker compose -f deploy/docker-compose.yml ps          # health: healthy once SERVING
#   hevsize --server 127.0.0.1:50051 --token-file deploy/secrets/admin.token info
#   open http://127.0.0.1:8080/                             # the dashboard (sign in with admin.token)
#   curl -s 127.0.0.1:9464/metrics                          # Prometheus text
#
# Tokens are on: every call but the health check needs one (the coordinator
# and the evaluators share deploy/secrets/tokens; the coordinator calls the
# evaluators with evaluator.token). The ports are published on the host's
# loopback only; to expose them, add TLS (the commented secrets below) and
# change the host address. Route CSVs in deploy/cycles/ are served under their
# file names (--cycles-dir).
name: hevsize

services:
  hevsize:
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    image: hevsize:0.1.0
    restart: unless-stopped
    command:
      - --listen=0.0.0.0:50051
      - --db=/var/lib/hevsize/hevsize.db
      - --metrics-listen=0.0.0.0:9464
      - --http-listen=0.0.0.0:8080
      - --cycles-dir=/etc/hevsize/cycles
      - --log-format=json
      - --tokens=/run/secrets/tokens
      # Scale-out (docs/design/scale-out.md): the cache misses go to the two
      # evaluators below (round_robin over every address of their shared
      # network alias, health-checked; computed here when neither answers).
      - --evaluators=dns:///evaluators:50052
      - --evaluator-concurrency=4
      - --evaluator-token-file=/run/secrets/evaluator.token
      # TLS (optional; uncomment with the secrets below):
      # - --tls-cert=/run/secrets/tls.crt
      # - --tls-key=/run/secrets/tls.key
      # - --tls-client-ca=/run/secrets/ca.crt
    ports:
      - "127.0.0.1:50051:50051"
      - "127.0.0.1:9464:9464"
      - "127.0.0.1:8080:8080"
    volumes:
      - hevsize-data:/var/lib/hevsize
      - ./cycles:/etc/hevsize/cycles:ro
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    stop_signal: SIGTERM
    stop_grace_period: 30s
    healthcheck:
      test: ["CMD", "hevsize-server", "--probe", "127.0.0.1:50051"]
      interval: 15s
      timeout: 5s
      retries: 3
      start_period: 30s
    depends_on:
      - evaluator-1
      - evaluator-2
    secrets:
      - tokens
      - evaluator.token
      # - tls.crt
      # - tls.key
      # - ca.crt

  # Stateless DP evaluators (hevsize-server --role evaluator): no database,
  # no published port (only the coordinator reaches them, on the compose
  # network). Both answer the DNS name `evaluators` (Docker's DNS returns
  # every container with the alias); add more with the same alias, or
  # `docker compose up --scale evaluator-1=3`.
  evaluator-1: &evaluator
    image: hevsize:0.1.0
    restart: unless-stopped
    command:
      - --role=evaluator
      - --listen=0.0.0.0:50052
      - --workers=2
      - --max-connection-age-s=60
      - --log-format=json
      - --tokens=/run/secrets/tokens
    secrets:
      - tokens
    read_only: true
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    stop_signal: SIGTERM
    stop_grace_period: 10s
    healthcheck:
      test: ["CMD", "hevsize-server", "--probe", "127.0.0.1:50052"]
      interval: 15s
      timeout: 5s
      retries: 3
      start_period: 10s
    networks:
      default:
        aliases:
          - evaluators
  evaluator-2: *evaluator

volumes:
  hevsize-data:

secrets:
  tokens:
    file: ./secrets/tokens
  evaluator.token:
    file: ./secrets/evaluator.token
#  tls.crt:
#    file: ./secrets/tls.crt
#  tls.key:
#    file: ./secrets/tls.key
#  ca.crt:
#    file: ./secrets/ca.crt
