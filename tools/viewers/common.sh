# Shared set-up of the viewer tools (sourced by rerun-screenshot.sh, foxglove-screenshot.sh,
# screenshots.sh). Installs, once, what the real viewers need:
# - Debian packages xvfb, mesa-vulkan-drivers (Rerun's native viewer, software Vulkan) and
#   chromium (Foxglove Studio, software WebGL) -- with apt-get when run as root, else it says
#   which packages to install;
# - rerun-sdk 0.36.3 (the viewer of the `rerun` crate's version) in the tools venv of
#   tools/check_recordings (${UAVSIM_VENV:-<repo>/.venv-tools});
# - npm's @foxglove/studio-base 1.48.0 (Foxglove Studio's last open-source release, a prebuilt
#   web bundle), react and react-dom 17.0.2 and puppeteer-core 24, under
#   ${UAVSIM_VIEWER_CACHE:-<repo>/.viewer-cache}.
set -euo pipefail
viewers_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$viewers_dir/../.." && pwd)"
venv="${UAVSIM_VENV:-$repo/.venv-tools}"
cache="${UAVSIM_VIEWER_CACHE:-$repo/.viewer-cache}"
FOXGLOVE_STUDIO_VERSION=1.48.0
REACT_VERSION=17.0.2
PUPPETEER_VERSION=24

# apt_need COMMAND PACKAGE...: install PACKAGEs when COMMAND (or dpkg's record of the first
# package) is missing.
apt_need() {
    local cmd=$1; shift
    if command -v "$cmd" >/dev/null 2>&1 && dpkg -s "$@" >/dev/null 2>&1; then
        return 0
    fi
    if [[ $(id -u) -ne 0 ]] || ! command -v apt-get >/dev/null; then
        echo "viewer tools: install the Debian packages $* (apt-get install $*)" >&2
        return 1
    fi
    mkdir -p "$cache" && exec 8>"$cache/apt.lock" && flock 8
    if ! dpkg -s "$@" >/dev/null 2>&1; then
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
    fi
    flock -u 8
}

# The tools venv (rerun-sdk, numpy, pillow): made by tools/check_recordings/run.sh.
ensure_venv() {
    bash "$repo/tools/check_recordings/run.sh" --help >/dev/null
}

ensure_rerun_viewer() {
    apt_need Xvfb xvfb mesa-vulkan-drivers
    ensure_venv
}

ensure_foxglove() {
    apt_need chromium chromium
    mkdir -p "$cache" && exec 7>"$cache/foxglove.lock" && flock 7
    local web="$cache/foxglove-web" stamp="$cache/foxglove-web/.installed"
    local want="studio-base@$FOXGLOVE_STUDIO_VERSION react@$REACT_VERSION puppeteer-core@$PUPPETEER_VERSION"
    if [[ ! -f "$stamp" ]] || [[ "$(cat "$stamp")" != "$want" ]]; then
        rm -rf "$web" "$cache/pack" && mkdir -p "$web" "$cache/pack"
        (cd "$cache/pack" &&
            npm pack --silent "@foxglove/studio-base@$FOXGLOVE_STUDIO_VERSION" \
                "react@$REACT_VERSION" "react-dom@$REACT_VERSION" >/dev/null &&
            tar -xzf "foxglove-studio-base-$FOXGLOVE_STUDIO_VERSION.tgz" && cp -r package/assets "$web/" && rm -rf package &&
            tar -xzf "react-$REACT_VERSION.tgz" && cp package/umd/react.production.min.js "$web/" && rm -rf package &&
            tar -xzf "react-dom-$REACT_VERSION.tgz" && cp package/umd/react-dom.production.min.js "$web/" && rm -rf package)
        rm -rf "$cache/pack"
        (cd "$cache" && { [[ -f package.json ]] || echo '{"private":true}' >package.json; } &&
            npm install --silent --no-audit --no-fund "puppeteer-core@$PUPPETEER_VERSION" >/dev/null)
        printf '%s' "$want" >"$stamp"
    fi
    flock -u 7
}

# free_display: print a free X display number (no lock file, no socket).
free_display() {
    local n
    for n in $(seq 90 140 | shuf); do
        if [[ ! -e /tmp/.X$n-lock && ! -e /tmp/.X11-unix/X$n ]]; then
            echo "$n"
            return 0
        fi
    done
    echo "viewer tools: no free X display in :90..:140" >&2
    return 1
}

# free_port: print a free TCP port on 127.0.0.1.
free_port() {
    "$venv/bin/python" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
