#!/usr/bin/env bash
# Installs what odec needs, idempotently and cheaply when already done:
#   - LIGGGHTS 3.8 from Debian (apt-get install -y liggghts) when /usr/bin/liggghts is missing;
#   - a virtual environment .venv with odec (editable) and its Python dependencies.
#   --test: also what the test suite needs beyond odec itself: Debian's chromium (the shape-library site is
#           opened in a headless browser) and a single-node SLURM with accounting (slurm-wlm, munge, slurmdbd,
#           MariaDB; scripts/slurm-local.sh, which the campaign tests use to start it).
# Run from anywhere; it works on the repository it lives in. Needs root (or sudo) only for apt-get.
set -euo pipefail
for_tests=""
for arg in "$@"; do
    case "$arg" in
        --test) for_tests=1 ;;
        *) echo "install.sh: unknown option $arg (known: --test)" >&2; exit 2 ;;
    esac
done
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }
apt_updated=""
apt_install() {
    if [ -z "$apt_updated" ]; then as_root apt-get update -qq; apt_updated=1; fi
    DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq "$@" >/dev/null
}

if [ ! -x /usr/bin/liggghts ] && ! command -v liggghts >/dev/null 2>&1; then
    echo "install.sh: installing LIGGGHTS (apt-get install -y liggghts)" >&2
    apt_install liggghts
fi

if [ -n "$for_tests" ] && ! command -v chromium >/dev/null 2>&1; then
    echo "install.sh: installing chromium for the site test (apt-get install -y chromium)" >&2
    apt_install chromium
fi
if [ -n "$for_tests" ]; then
    as_root bash scripts/slurm-local.sh install
fi

python=""
for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null 2>&1 &&
       "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
        python="$candidate"; break
    fi
done
[ -n "$python" ] || { echo "install.sh: odec needs Python 3.11 or newer" >&2; exit 1; }

if [ ! -x .venv/bin/python ]; then
    echo "install.sh: creating .venv with $python" >&2
    if ! "$python" -m venv .venv 2>/dev/null; then
        rm -rf .venv
        apt_install python3-venv
        "$python" -m venv .venv
    fi
fi

# Reinstall only when the package definition changed since the last successful install.
stamp=.venv/.odec-install-stamp
want="$(sha256sum pyproject.toml | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] || ! .venv/bin/python -c 'import odec' 2>/dev/null; then
    echo "install.sh: installing odec and its dependencies into .venv" >&2
    .venv/bin/python -m pip install -q --upgrade pip >/dev/null
    .venv/bin/python -m pip install -q -e '.[test]'
    echo "$want" > "$stamp"
fi
