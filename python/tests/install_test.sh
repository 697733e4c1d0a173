#!/usr/bin/env bash
# An installed tree is relocatable: `cmake --install BUILD --prefix P`, then P moved elsewhere; from
# the moved tree, with no REFSHAPE_DATA_DIR, a shipped scenario copied out of it runs with the CLI
# (reading the moved tree's robot, as the run folder's manifest shows) and the Python example runs
# against the moved package. A binary copied away from its data refuses to run (exit 2, one line).
#   install_test.sh BUILD_DIR CMAKE PYTHON3
set -euo pipefail
build=$1 cmake=$2 python=$3
tmp=$(mktemp -d /tmp/refshape-install-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
unset REFSHAPE_DATA_DIR
fail() { echo "install_test: FAIL: $*" >&2; exit 1; }

"$cmake" --install "$build" --prefix "$tmp/first" >/dev/null
mv "$tmp/first" "$tmp/moved"
p=$tmp/moved
for f in bin/refshape lib/refshape/librefshape_render_gl.so share/refshape/robots/lwr4plus_shadow_lite/profile.yaml \
         share/refshape/scenarios/wood_contact.yaml share/refshape/scripts/refshape_plot.py; do
  [[ -e $p/$f ]] || fail "the installed tree has no $f"
done
pkg=$(ls -d "$p"/lib/python3*/dist-packages/refshape) || fail "no Python package installed"
ls "$pkg"/_refshape*.so >/dev/null || fail "no module in $pkg"

# The CLI, on a shipped scenario copied out of the tree.
mkdir "$tmp/work"
cp "$p/share/refshape/scenarios/wood_contact.yaml" "$tmp/work/"
(cd "$tmp/work" && "$p/bin/refshape" run wood_contact.yaml --set duration=0.3 --set record.pose_rate=0 --out r 2>log) ||
  fail "refshape run from the moved tree: $(cat "$tmp/work/log")"
"$python" - "$tmp/work/r/manifest.json" "$p/share/refshape" <<'PY' || fail "the run read files outside the moved tree"
import json, sys
inputs = json.load(open(sys.argv[1]))["inputs"]
for role in ("robot_profile", "urdf"):
    path = inputs[role]["path"]
    assert path.startswith(sys.argv[2] + "/"), (role, path)
PY

# The Python package of the moved tree: its data folder, and the example (Python shaper = C++ shaper).
pypath=$(dirname "$pkg")
got=$(cd "$tmp/work" && PYTHONPATH=$pypath "$python" -c 'import refshape; print(refshape.__file__); print(refshape.data_dir())')
[[ $(sed -n 1p <<<"$got") == "$pkg/__init__.py" ]] || fail "imported $(sed -n 1p <<<"$got"), not the moved package"
[[ $(sed -n 2p <<<"$got") == "$p/share/refshape" ]] || fail "the module's data folder is $(sed -n 2p <<<"$got")"
(cd "$tmp/work" && PYTHONPATH=$pypath "$python" "$p/share/refshape/python/examples/shaper_in_python.py" \
   "$tmp/work/wood_contact.yaml" >ex.log 2>&1) || fail "the example from the moved tree: $(cat "$tmp/work/ex.log")"
grep -q "largest difference" "$tmp/work/ex.log" || fail "the example printed: $(cat "$tmp/work/ex.log")"

# A binary copied away from any data folder: a clear error, not another tree's files.
mkdir -p "$tmp/alone/bin"
cp "$p/bin/refshape" "$tmp/alone/bin/"
set +e
msg=$(cd "$tmp/work" && "$tmp/alone/bin/refshape" validate wood_contact.yaml 2>&1)
rc=$?
set -e
[[ $rc == 2 ]] || fail "a binary without data: exit $rc ($msg)"
grep -q "data folder" <<<"$msg" || fail "a binary without data said: $msg"
echo "install_test: ok ($(cat "$tmp/work/ex.log" | tail -1))"
