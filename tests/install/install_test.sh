#!/usr/bin/env bash
# rolypoly installs like a tool (README "Installing"): `cmake --install` into a temporary
# prefix, the prefix moved elsewhere, and the installed binary run with the source tree out of
# reach (an empty tmpfs mounted over it in a private mount namespace): it designs
# examples/spot.stl with its installed, measured profiles, and finds them through
# $XDG_DATA_DIRS when the binary is copied away from its share folder; the installed
# rolypoly.ini names the installed binary; `cpack -G DEB` makes a package holding the binary,
# the profiles and both slicer plugins, whose binary runs the same way.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "install_test: FAIL: $*" >&2; exit 1; }

cp "$source/examples/spot.stl" "$work/spot.stl"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
grep -qx "post_process = $work/prefix/bin/rolypoly postprocess" \
  "$work/prefix/share/rolypoly/slicer_plugin/prusaslicer/rolypoly.ini" ||
  fail "installed rolypoly.ini does not name $work/prefix/bin/rolypoly"
mv "$work/prefix" "$work/moved"

# Runs a command with the source tree hidden, in a mount namespace of its own.
hidden() {
  unshare --mount -- sh -c 'mount -t tmpfs none "$0" && shift 0 && exec "$@"' "$source" "$@"
}
hidden test ! -e "$source/profiles" || fail "the source tree is not hidden"

design() {  # BINARY OUT [ENV...]
  local bin=$1 out=$2
  shift 2
  hidden env -u ROLYPOLY_PROFILES "$@" "$bin" design "$work/spot.stl" --up +y --height 40 \
    -o "$out" -q --min-success 0 >"$out.log" 2>&1 || { cat "$out.log" >&2; fail "$bin design"; }
  grep -q '"id": "prusaslicer_gyroid_0.4n_0.2l"' "$out/design.json" ||
    fail "$bin did not use the installed measured profile"
}
design "$work/moved/bin/rolypoly" "$work/toy_moved"

# Away from its share folder, the binary finds the profiles through XDG_DATA_DIRS.
mkdir -p "$work/elsewhere"
cp "$work/moved/bin/rolypoly" "$work/elsewhere/rolypoly"
design "$work/elsewhere/rolypoly" "$work/toy_xdg" XDG_DATA_DIRS="$work/moved/share"

# With no profiles anywhere, the error says where it looked and names --profiles.
if hidden env -u ROLYPOLY_PROFILES XDG_DATA_DIRS="$work/none" "$work/elsewhere/rolypoly" design \
  "$work/spot.stl" -o "$work/none_toy" >"$work/none.log" 2>&1; then
  fail "a binary without profiles designed a toy"
fi
grep -q -- "--profiles" "$work/none.log" || { cat "$work/none.log" >&2; fail "no --profiles hint"; }

# The Debian package.
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/pkg" >"$work/cpack.log") ||
  { cat "$work/cpack.log" >&2; fail "cpack -G DEB"; }
deb=$(ls "$work"/pkg/rolypoly_*.deb)
dpkg-deb -c "$deb" >"$work/contents"
for f in ./usr/bin/rolypoly ./usr/share/rolypoly/profiles/materials/pla.json \
  ./usr/share/rolypoly/profiles/density/prusaslicer_gyroid_0.4n_0.2l.json \
  ./usr/share/rolypoly/slicer_plugin/cura/RolyPoly.py \
  ./usr/share/rolypoly/slicer_plugin/prusaslicer/rolypoly.ini; do
  grep -q " $f\$" "$work/contents" || fail "the package lacks $f"
done
dpkg-deb -f "$deb" Depends | grep -q "lib" || fail "the package names no library dependencies"
dpkg-deb -x "$deb" "$work/deb"
grep -qx "post_process = /usr/bin/rolypoly postprocess" \
  "$work/deb/usr/share/rolypoly/slicer_plugin/prusaslicer/rolypoly.ini" ||
  fail "the package's rolypoly.ini does not name /usr/bin/rolypoly"
design "$work/deb/usr/bin/rolypoly" "$work/toy_deb"
echo "install_test: ok ($(wc -l <"$work/contents") entries in $(basename "$deb"))"
