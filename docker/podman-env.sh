# shellcheck shell=bash
# Sourced, not run: podman set up for hosts like the project's CI machines, without touching the
# system's /etc/containers:
#   source docker/podman-env.sh
# It writes a containers.conf and a storage.conf into the container cache,
#   $EASEL_CONTAINER_CACHE (default ${XDG_CACHE_HOME:-~/.cache}/easel/containers)
# and exports CONTAINERS_CONF and CONTAINERS_STORAGE_CONF, so every later podman and podman-compose
# command of this shell uses them:
#   runtime runc, cgroup_manager cgroupfs  crun refuses these hosts' hybrid cgroup v1 hierarchy, and
#                                           there is no systemd (PID 1 is not systemd) for the
#                                           systemd cgroup manager
#   default_ulimits = []                   the default nofile/nproc limits are refused by setrlimit
#   netavark, its own network_config_dir   the compose network (and its DNS name `server`) lives in
#                                           the cache, not in /etc/containers/networks; subnets
#                                           away from podman's defaults (10.88/10.89), so a
#                                           system podman's networks do not collide
#   storage in the cache                   images, layers (the build cache) and volumes persist
#                                           across clones of the repository, apart from the
#                                           system's /var/lib/containers
# Without systemd podman cannot schedule health checks (it logs "unable to get systemd
# connection to add healthchecks"); `podman healthcheck run <container>` runs one on demand.
easel_container_cache="${EASEL_CONTAINER_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/easel/containers}"
mkdir -p "$easel_container_cache"/{storage,run,networks,work}
cat >"$easel_container_cache/containers.conf" <<EOF
# Written by docker/podman-env.sh; rewritten each time it is sourced.
[containers]
default_ulimits = []

[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"
events_logger = "file"

[network]
network_backend = "netavark"
network_config_dir = "$easel_container_cache/networks"
default_subnet = "10.212.0.0/24"
default_subnet_pools = [{"base" = "10.213.0.0/16", "size" = 24}]
EOF
cat >"$easel_container_cache/storage.conf" <<EOF
# Written by docker/podman-env.sh; rewritten each time it is sourced.
[storage]
driver = "overlay"
graphroot = "$easel_container_cache/storage"
runroot = "$easel_container_cache/run"
EOF
export EASEL_CONTAINER_CACHE="$easel_container_cache"
export CONTAINERS_CONF="$easel_container_cache/containers.conf"
export CONTAINERS_STORAGE_CONF="$easel_container_cache/storage.conf"
unset easel_container_cache
