# The robosync image: robosync's runtime Debian package (robosync, robosync-agent and
# robosync-coordinator with their runtime libraries only: no compilers, no -dev packages), run as
# a user without privileges, with a health check. docker/build-images.sh assembles the build
# context from a host build's package; on a
# machine without a registry, docker/build-base-image.sh makes the base image first (the same tag
# a registry would give). docs/docker.md.
FROM debian:bookworm-slim

# debs/: robosync's runtime package (scripts/package.sh), and, only where containers cannot reach a
# Debian mirror, a local apt repository of its dependencies (docker/fetch-runtime-debs.sh, with a
# Packages index). Either way apt resolves the dependencies from the package's Depends.
COPY debs/ /tmp/robosync/debs/
RUN set -eu; \
    if [ -f /tmp/robosync/debs/Packages ]; then \
      mkdir /tmp/robosync/apt; mv /etc/apt/sources.list* /tmp/robosync/apt/ 2>/dev/null || true; \
      echo "deb [trusted=yes] file:/tmp/robosync/debs ./" > /etc/apt/sources.list; \
    fi; \
    apt-get update -q; \
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends /tmp/robosync/debs/robosync_*_amd64.deb; \
    if [ -d /tmp/robosync/apt ]; then rm -f /etc/apt/sources.list; mv /tmp/robosync/apt/* /etc/apt/; fi; \
    rm -rf /tmp/robosync /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log; \
    groupadd --system --gid 10001 robosync; \
    useradd --system --uid 10001 --gid 10001 --create-home --shell /usr/sbin/nologin robosync

COPY robosync-health /usr/local/bin/robosync-health

USER robosync
WORKDIR /home/robosync
# robosync-agent and robosync-coordinator touch this file from their loops (swarm/include/robosync/swarm/health_file.hpp).
ENV ROBOSYNC_HEALTH_FILE=/tmp/robosync.health
HEALTHCHECK --interval=2s --timeout=2s --start-period=10s --retries=3 CMD ["/usr/local/bin/robosync-health"]
CMD ["robosync", "--help"]
