#!/bin/sh
# deps.sh - make sure the Debian packages w3d needs are installed.
#
# As root it installs what is missing with apt-get; otherwise it prints the
# exact command to run and fails.  The list below is the one place that names
# the project's packages (.ci/run and `make run` both come here).
set -eu
PACKAGES="build-essential pkg-config libev-dev libcriterion-dev libvterm-dev
libgmp-dev inetutils-telnet tmux gnuplot-nox clang libclang-rt-14-dev valgrind"

missing=""
for p in $PACKAGES; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' ||
        missing="$missing $p"
done
[ -z "$missing" ] && exit 0

if [ "$(id -u)" = 0 ]; then
    echo "deps: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    # shellcheck disable=SC2086
    apt-get install -y -q --no-install-recommends $missing
else
    echo "deps: missing Debian packages. Run as root:" >&2
    echo "    apt-get install -y$missing" >&2
    exit 1
fi
