#!/bin/sh
# deps.sh [run|all|screenshots] - make sure the Debian packages w3d needs
# are installed.
#
#   run          what `make` (the engine, w3d-server, w3d-render) and
#                `make run` need: a C compiler, libev and libssh, nothing
#                else
#   all          that plus everything the tests, fuzzers and benchmarks use
#                (make check, make test, make bench, .ci/run); the default
#   screenshots  what `make` needs plus what `make screenshots` runs: an X
#                server without a screen (Xvfb), xterm, telnet, a monospace
#                font with the half blocks, ImageMagick's import
#
# As root it installs what is missing with apt-get; otherwise it prints the
# exact command to run and fails.  The lists below are the one place that
# names the project's packages.
set -eu
RUN="build-essential libev-dev libssh-dev"
TEST="pkg-config libcriterion-dev libvterm-dev libgmp-dev inetutils-telnet tmux
gnuplot-nox clang libclang-rt-14-dev valgrind libncurses-dev ncurses-term
openssh-client haproxy"
SHOTS="xvfb xterm inetutils-telnet fonts-dejavu-core imagemagick xdotool"

case "${1:-all}" in
run) want="$RUN" ;;
all) want="$RUN $TEST" ;;
screenshots) want="$RUN $SHOTS" ;;
*) echo "usage: deps.sh [run|all|screenshots]" >&2; exit 2 ;;
esac

missing=""
for p in $want; do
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
