#!/usr/bin/env bash
# Makes the bearer tokens the deployment files need (docker-compose.yml and
# kubernetes/ ship with tokens on): DIR (mode 0700) gets
#   tokens           the servers' --tokens file: `NAME ROLE SHA256HEX` lines
#                    for an admin (you, the CLI and the dashboard) and for
#                    the coordinator (a submitter: it calls the evaluators)
#   admin.token      the admin token itself (hevsize --token-file, the
#                    dashboard's sign-in)
#   evaluator.token  the coordinator's token itself (--evaluator-token-file)
# Each token is 32 random bytes in hex (openssl rand); only its SHA-256 is in
# `tokens`. An existing DIR/tokens is kept (exit 1): remove the directory to
# make new ones.
#
#   bash deploy/make_credentials.sh deploy/secrets        # for docker compose
#   kubectl create secret generic hevsize-credentials \
#     --from-file=tokens=deploy/secrets/tokens \
#     --from-file=evaluator.token=deploy/secrets/evaluator.token   # for kubernetes/
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: make_credentials.sh DIR" >&2
  exit 2
fi
DIR="$1"
if [ -e "$DIR/tokens" ]; then
  echo "make_credentials.sh: $DIR/tokens exists; remove $DIR to make new tokens" >&2
  exit 1
fi
command -v openssl >/dev/null || { echo "make_credentials.sh: openssl is not installed (apt-get install openssl)" >&2; exit 1; }
# The directory is the lock (0700: no other user of this host reaches the
# files); the files are 0644 because docker compose bind-mounts file secrets
# as they are and the containers run as uid 10001, not as you.
mkdir -p "$DIR"
chmod 0700 "$DIR"
umask 022
admin="$(openssl rand -hex 32)"
coordinator="$(openssl rand -hex 32)"
printf '%s\n' "$admin" >"$DIR/admin.token"
printf '%s\n' "$coordinator" >"$DIR/evaluator.token"
{
  echo "# NAME ROLE SHA256HEX (deploy/make_credentials.sh, $(date -u +%Y-%m-%dT%H:%M:%SZ))"
  echo "admin admin $(printf %s "$admin" | sha256sum | cut -d' ' -f1)"
  echo "coordinator submitter $(printf %s "$coordinator" | sha256sum | cut -d' ' -f1)"
} >"$DIR/tokens"
echo "make_credentials.sh: wrote $DIR/tokens, $DIR/admin.token and $DIR/evaluator.token"
