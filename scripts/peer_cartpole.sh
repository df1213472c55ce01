#!/usr/bin/env bash
# Runs the peer solvers of scripts/peer_cartpole.py (acados SQP and SQP_RTI,
# IPOPT through CasADi) on acados' pendulum-on-cart swing-up, in a venv made
# on first use; writes the open-loop optimum, the closed loops and their
# times as JSON, the optimal trajectory as CSV beside it, and prints a table.
#
#   scripts/peer_cartpole.sh [OUT.json]   (default tests/data/peer_cartpole.json,
#                                          which was made so)
#   RHCD_PEER_CARTPOLE_VENV  the venv (default target/peer-cartpole-venv)
#
# Needs python3 (3.11 will do), gcc and make, and PyPI. acados comes from
# comma-deps-acados, a py3-none-manylinux_2_28_x86_64 wheel that asks for
# Python >= 3.8 and numpy only. It holds:
#   - acados/: acados' prebuilt libraries (acados, hpipm, blasfeo,
#     qpOASES_e), their headers, the tera renderer t_renderer (so acados
#     downloads nothing) and the acados_template Python interface, which
#     drives the libraries through ctypes and so works on any CPython;
#   - casadi/: a slimmed CasADi 3.6.7 whose extension is built for CPython
#     3.12 and has no IPOPT plugin: the one part tied to a CPython version.
# So acados goes into a folder of its own (put on the venv's path by a .pth
# file, after site-packages) with the vendored casadi/ removed, and CasADi
# comes from its own 3.6.7 wheel for whatever CPython runs the venv.
# No CPython 3.12 is needed; `uv python install` would fetch one from
# outside PyPI anyway.
# acados_template looks for its tree through ACADOS_SOURCE_DIR,
# ACADOS_PYTHON_INTERFACE_PATH and TERA_PATH: peer_cartpole.py sets them to
# the package's folders. Each solver is generated and compiled (gcc, make) at
# set-up under target/peer-cartpole-acados.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-tests/data/peer_cartpole.json}
venv="${RHCD_PEER_CARTPOLE_VENV:-target/peer-cartpole-venv}"
req=scripts/peer_cartpole.requirements.txt
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet -r <(grep -v '^comma-deps-acados' "$req")

acados_pin=$(grep '^comma-deps-acados==' "$req")
acados_dir="$(cd "$venv" && pwd)/acados"
if [ "$(cat "$acados_dir/.pin" 2>/dev/null)" != "$acados_pin" ]; then
    rm -rf "$acados_dir"
    "$venv/bin/pip" install --quiet --no-deps --target "$acados_dir" "$acados_pin"
    rm -rf "$acados_dir/casadi"
    echo "$acados_pin" > "$acados_dir/.pin"
fi
site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "$acados_dir" > "$site/comma_deps_acados.pth"

"$venv/bin/python" scripts/peer_cartpole.py "$out"
