# Several stride replicas behind nginx (WebSocket-aware). From the repository root:
#   docker compose -f docker/compose.yaml up --build --scale stride=3
services:
  stride:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: stride:latest
    deploy:
      replicas: 3
      resources:
        limits:
          cpus: "1.0"
          memory: 512M
    # The daemon drains on SIGTERM (close frames to every client) well within this.
    stop_grace_period: 5s
    restart: unless-stopped
    expose:
      - "8080"

  nginx:
    image: nginx:1.22
    depends_on:
      - stride
    ports:
      - "8080:80"
    volumes:
      - ./nginx/nginx.conf:/etc/nginx/nginx.conf:ro
      - ./nginx/upstream.conf:/etc/nginx/upstream.conf:ro
      - ./nginx/listen.conf:/etc/nginx/listen.conf:ro
    tmpfs:
      - /etc/nginx/tmp
    restart: unless-stopped
