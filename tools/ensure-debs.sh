#!/bin/sh
# ensure-debs.sh PKG... - make sure Debian packages are installed.
# As root: installs what is missing (apt-get update once, then install).
# Otherwise: prints the exact apt-get line and fails, so nothing is faked.
set -eu
missing=""
for p in "$@"; do
    st=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    case "$st" in
        *" installed") ;;
        *) missing="$missing $p" ;;
    esac
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
    echo "ensure-debs: installing:$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    # shellcheck disable=SC2086
    apt-get install -y -q --no-install-recommends $missing
else
    echo "ensure-debs: missing Debian packages. Run as root:" >&2
    echo "  apt-get install --no-install-recommends$missing" >&2
    exit 1
fi
