# One nonobtuse-server with the embedded in-process queue and the default limits,
# set here as environment variables (the names of the server's flags, see
# `nonobtuse-server --help`). No volume: results live in memory for their TTL.
#
#   docker compose -f docker/docker-compose.yml up --build
#   curl http://127.0.0.1:8080/readyz
#
# API keys (README, "API keys"): mount a key file read-only (a secret) and set
# NONOBTUSE_API_KEY_FILE to its path; `docker compose kill -s SIGHUP nonobtuse`
# re-reads it without a restart (it is also re-read when it changes). Set
# NONOBTUSE_METRICS_AUTH=true, or NONOBTUSE_METRICS_LISTEN to an internal
# address, to keep /metrics from the API's clients.
#
# Scaled profile (README, "Replicas sharing one Redis"): Redis (AOF on), three
# replicas sharing it and an nginx load balancer in front, on port 8090; the
# default service above is not part of it.
#
#   docker compose -f docker/docker-compose.yml --profile scaled up --build redis nonobtuse-replica lb
#   curl http://127.0.0.1:8090/readyz
name: nonobtuse
services:
  nonobtuse:
    image: nonobtuse-server:0.1.0
    build:
      context: ..
      dockerfile: Dockerfile
    ports:
      - "8080:8080"
    environment:
      NONOBTUSE_HOST: "0.0.0.0"
      NONOBTUSE_PORT: "8080"
      NONOBTUSE_WORKERS: "0"
      NONOBTUSE_QUEUE_SIZE: "64"
      NONOBTUSE_MAX_UPLOAD_BYTES: "268435456"
      NONOBTUSE_MAX_TRIANGLES: "10000000"
      NONOBTUSE_SYNC_MAX_TRIANGLES: "200000"
      NONOBTUSE_JOB_TIME_LIMIT_S: "600"
      NONOBTUSE_RESULT_TTL_S: "3600"
      NONOBTUSE_MAX_STORED_BYTES: "2147483648"
      NONOBTUSE_MAX_JOBS_PER_CLIENT: "0"
      NONOBTUSE_DRAIN_GRACE_S: "60"
      NONOBTUSE_CORS_ORIGINS: ""
      NONOBTUSE_WEBHOOK_ALLOW_HOSTS: ""
    # Longer than the drain grace, so running jobs can finish before a SIGKILL.
    stop_signal: SIGTERM
    stop_grace_period: 75s
    read_only: true
    restart: unless-stopped

  # ---- profile "scaled": replicas behind a load balancer, jobs in Redis.
  redis:
    profiles: [scaled]
    image: nonobtuse-redis:7
    build:
      context: .
      dockerfile: redis.Dockerfile
    # AOF: queued jobs survive a Redis restart. No RDB snapshots.
    command: ["redis-server", "--bind", "0.0.0.0", "--protected-mode", "no", "--dir", "/data",
              "--appendonly", "yes", "--save", "", "--maxmemory-policy", "noeviction"]
    volumes:
      - redis-data:/data
    restart: unless-stopped

  nonobtuse-replica:
    profiles: [scaled]
    image: nonobtuse-server:0.1.0
    build:
      context: ..
      dockerfile: Dockerfile
    depends_on: [redis]
    deploy:
      replicas: 3
    environment:
      NONOBTUSE_HOST: "0.0.0.0"
      NONOBTUSE_PORT: "8080"
      NONOBTUSE_QUEUE: "redis://redis:6379/0"
      NONOBTUSE_LEASE_S: "30"
      NONOBTUSE_MAX_ATTEMPTS: "3"
      NONOBTUSE_WORKERS: "0"
      NONOBTUSE_QUEUE_SIZE: "192"
      NONOBTUSE_MAX_UPLOAD_BYTES: "268435456"
      NONOBTUSE_MAX_TRIANGLES: "10000000"
      NONOBTUSE_SYNC_MAX_TRIANGLES: "200000"
      NONOBTUSE_JOB_TIME_LIMIT_S: "600"
      NONOBTUSE_RESULT_TTL_S: "3600"
      NONOBTUSE_DRAIN_GRACE_S: "60"
    stop_signal: SIGTERM
    stop_grace_period: 75s
    read_only: true
    restart: unless-stopped

  lb:
    profiles: [scaled]
    image: nonobtuse-lb:0.1.0
    build:
      context: .
      dockerfile: nginx.Dockerfile
    depends_on: [nonobtuse-replica]
    ports:
      - "8090:8090"
    restart: unless-stopped

volumes:
  redis-data:
