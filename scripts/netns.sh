#!/bin/sh
# Runs a command inside a private network namespace with loopback multicast,
# so that test runs never collide and no traffic leaves the host:
#   netns.sh CMD [ARG...]
# Exits 77 (ctest: skipped) when namespaces are not available (not root).
if [ "${COV_IN_NETNS:-}" = 1 ]; then
  exec "$@"
fi
if ! unshare -n true 2>/dev/null; then
  echo "netns.sh: cannot create a network namespace (needs root): skipped" >&2
  exit 77
fi
exec unshare -n -- sh -c '
  ip link set lo up &&
  ip link set lo multicast on &&
  ip route add 224.0.0.0/4 dev lo || exit 77
  COV_IN_NETNS=1 exec "$@"' sh "$@"
