# hevsize-server with Docker Compose (the image of deploy/Dockerfile).
#
#   docker compose -f deploy/docker-compose.yml up -d --build
#   docker compose -f deploy/docker-compose.yml ps          # health: healthy once SERVING
#   hevsize --server 127.0.0.1:50051 info                   # the client on the host
#   curl -s 127.0.0.1:9464/metrics                          # Prometheus text
#
# Both ports are published on the host's loopback only. To expose them, turn
# on TLS and tokens first (the secrets below) and change the host address.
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
      - --log-format=json
      # TLS and tokens (optional; uncomment with the secrets below):
      # - --tls-cert=/run/secrets/tls.crt
      # - --tls-key=/run/secrets/tls.key
      # - --tls-client-ca=/run/secrets/ca.crt
      # - --tokens=/run/secrets/tokens
    ports:
      - "127.0.0.1:50051:50051"
      - "127.0.0.1:9464:9464"
    volumes:
      - hevsize-data:/var/lib/hevsize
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
    # secrets:
    #   - tls.crt
    #   - tls.key
    #   - ca.crt
    #   - tokens

volumes:
  hevsize-data:

# secrets:
#   tls.crt:
#     file: ./secrets/tls.crt
#   tls.key:
#     file: ./secrets/tls.key
#   ca.crt:
#     file: ./secrets/ca.crt
#   tokens:
#     file: ./secrets/tokens
