# The robosync image: robosync, robosync-agent and robosync-coordinator with their runtime
# libraries only (no compilers, no -dev packages), run as a user without privileges, with a
# health check. docker/build-images.sh assembles the build context from a host build; on a
# machine without a registry, docker/build-base-image.sh makes the base image first (the same tag
# a registry would give). docs/docker.md.
FROM debian:bookworm-slim

# runtime-packages.txt: the Debian packages that own the binaries' shared libraries (found by
# build-images.sh with ldd and dpkg). debs/: the same packages and their dependencies as .deb
# files, filled only where containers cannot reach a Debian mirror; empty otherwise.
COPY runtime-packages.txt /tmp/robosync/
COPY debs/ /tmp/robosync/debs/
RUN set -eu; \
    if ls /tmp/robosync/debs/*.deb >/dev/null 2>&1; then \
      dpkg -i /tmp/robosync/debs/*.deb; \
    else \
      apt-get update -q; \
      DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(cat /tmp/robosync/runtime-packages.txt); \
      rm -rf /var/lib/apt/lists/*; \
    fi; \
    rm -rf /tmp/robosync /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log; \
    groupadd --system --gid 10001 robosync; \
    useradd --system --uid 10001 --gid 10001 --create-home --shell /usr/sbin/nologin robosync

COPY bin/ /usr/local/bin/
COPY robosync-health /usr/local/bin/robosync-health

USER robosync
WORKDIR /home/robosync
# robosync-agent and robosync-coordinator touch this file from their loops (swarm/include/robosync/swarm/health_file.hpp).
ENV ROBOSYNC_HEALTH_FILE=/tmp/robosync.health
HEALTHCHECK --interval=2s --timeout=2s --start-period=10s --retries=3 CMD ["/usr/local/bin/robosync-health"]
CMD ["robosync", "--help"]
