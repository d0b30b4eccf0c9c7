#!/usr/bin/env bash
# Entry point of the Dockerfile's `postgres` stage: Debian's PostgreSQL 15 as the job store of an
# Easel fleet (docs/fleet.md). On the first start (no cluster in $PGDATA) it makes one:
#   a role $EASEL_DB_USER (default easel) with the password $EASEL_DB_PASSWORD (required), owning
#   the database $EASEL_DB_NAME (default easel), so that the nodes may create their tables in its
#   public schema (PostgreSQL 15 no longer lets every role do that);
#   scram-sha-256 for every TCP connection: from the networks this container is on (`samenet`: the
#   compose network) and from loopback; peer authentication on the Unix socket, for the postgres
#   user inside the container only;
#   listening on every address of the container (the network decides who reaches it).
# Later starts use the cluster as it is: the variables are read only by the first.
# The cluster is made in a folder beside $PGDATA and renamed into place when complete, so a first
# start cut short leaves nothing that a second one would take for a finished cluster.
set -euo pipefail
: "${PGDATA:?the image sets PGDATA}"
log() { echo "easel-postgres: $*" >&2; }

if [ ! -s "$PGDATA/PG_VERSION" ]; then
  if [ -z "${EASEL_DB_PASSWORD:-}" ]; then
    log "EASEL_DB_PASSWORD is empty: set the password of the database's role (compose: EASEL_DB_PASSWORD)"
    exit 2
  fi
  user="${EASEL_DB_USER:-easel}"
  db="${EASEL_DB_NAME:-easel}"
  fresh="$PGDATA.init"
  rm -rf "$fresh"
  log "first start: initdb in $PGDATA, role '$user', database '$db'"
  initdb --pgdata="$fresh" --username=postgres --encoding=UTF8 --locale=C.UTF-8 \
    --auth-local=peer --auth-host=scram-sha-256 --no-instructions >&2
  echo "host all all samenet scram-sha-256" >>"$fresh/pg_hba.conf"
  cat >>"$fresh/postgresql.conf" <<'CONF'
# easel-postgres
listen_addresses = '*'
unix_socket_directories = '/run/postgresql'
CONF
  # A server on the socket alone while the role is made: the health check (TCP) does not pass
  # before the role and database exist.
  pg_ctl --pgdata="$fresh" --wait --silent -o "-c listen_addresses=''" start >&2
  # The password goes through psql's \getenv, not a command line or a file.
  psql --no-psqlrc --quiet --set=ON_ERROR_STOP=1 --host=/run/postgresql --username=postgres \
    --dbname=postgres --set=user="$user" --set=db="$db" <<'SQL'
\getenv password EASEL_DB_PASSWORD
CREATE ROLE :"user" LOGIN PASSWORD :'password';
CREATE DATABASE :"db" OWNER :"user";
SQL
  pg_ctl --pgdata="$fresh" --wait --silent --mode=fast stop >&2
  mv "$fresh" "$PGDATA"
  log "cluster ready"
fi
exec postgres -D "$PGDATA" "$@"
