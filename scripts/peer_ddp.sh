#!/usr/bin/env bash
# Runs Crocoddyl's SolverBoxFDDP and mim-solvers' SolverCSQP from C++
# (scripts/peer_ddp/cartpole.cpp; pinned in scripts/peer_ddp.requirements.txt)
# on rhcd's cart-pole swing-up OCP, from x0 = [0, pi, 0, 0] and from the 8
# cases of tests/data/peer_nmpc_cartpole.json, in a venv made on first use;
# writes iterations, costs against the stored best costs, u0 and solve times,
# and a warm closed loop, as JSON.
#
#   scripts/peer_ddp.sh OUT.json
#   RHCD_PEER_DDP_VENV  the venv (default target/peer-ddp-venv)
#   CXX                 the C++ compiler (default g++)
#
# Needs python3 (with venv), g++ and PyPI. The libraries and their C++
# dependencies (pinocchio, coal, boost, ...) are cmeel wheels: their headers
# and shared libraries land in site-packages/cmeel.prefix, which the compile
# line points at. libcrocoddyl.so carries no RUNPATH (Python finds its
# dependencies through the modules loaded before it), so the program gets an
# old-style DT_RPATH (--disable-new-dtags), which the loader also uses for
# the libraries' own dependencies. Built with -O3 -DNDEBUG (CMake's Release
# flags), no -march: portable.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/peer_ddp.sh OUT.json}
venv="${RHCD_PEER_DDP_VENV:-target/peer-ddp-venv}"
req=scripts/peer_ddp.requirements.txt
src=scripts/peer_ddp/cartpole.cpp
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet -r "$req"
prefix=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"] + "/cmeel.prefix")')

bin="$venv/peer-ddp-cartpole"
compile=("${CXX:-g++}" -std=c++17 -O3 -DNDEBUG
         -I"$prefix/include" -I"$prefix/include/eigen3"
         "$src" -o "$bin"
         -L"$prefix/lib" -Wl,--disable-new-dtags,-rpath,"$prefix/lib:$prefix/lib64"
         -lmim_solvers -lcrocoddyl)
if [ ! -x "$bin" ] || [ "$src" -nt "$bin" ] || [ "$req" -nt "$bin" ]; then
    echo "${compile[*]}" >&2
    "${compile[@]}"
fi

# The cases: name, initial state, the reference (best) cost. x0 = [0, pi, 0, 0]'s
# reference is the open-loop optimum of tests/data/peer_cartpole.json
# (acados SQP and IPOPT).
cases=$("$venv/bin/python" - <<'PY'
import json, math
ref = json.load(open("tests/data/peer_cartpole.json"))["open_loop"]["best_cost"]
print("swingup", 0.0, math.pi, 0.0, 0.0, ref)
for c in json.load(open("tests/data/peer_nmpc_cartpole.json"))["cases"]:
    print(c["name"], *c["initial_state"], c["best_cost"])
PY
)
tmp="$out.tmp"
"$bin" "${compile[*]}" <<< "$cases" > "$tmp"
"$venv/bin/python" -m json.tool --indent 1 "$tmp" "$out"
rm -f "$tmp"
