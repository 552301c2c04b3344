#!/usr/bin/env bash
# cmake/packaging.cmake: cpack builds the .deb into a temporary directory; the
# package holds the binaries, the protos, the docs and the systemd unit, lists
# its Debian library dependencies, its server runs from the unpacked tree, and
# (where systemd-analyze exists) the unit verifies. Installs nothing.
#   packaging_test.sh BUILD_DIR VERSION
set -uo pipefail
BUILD_DIR="$1"
VERSION="$2"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
passed=0
failed=0
check() {  # check DESCRIPTION COMMAND...
  local what="$1"; shift
  if "$@" >/dev/null 2>&1; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: $what"; fi
}

(cd "$BUILD_DIR" && cpack -G DEB -B "$TMP/out") >"$TMP/cpack.log" 2>&1 || { cat "$TMP/cpack.log"; echo "0 passed, 1 failed"; exit 1; }
DEB="$TMP/out/hevsize_${VERSION}_$(dpkg --print-architecture).deb"
check "cpack wrote $DEB" test -f "$DEB"
dpkg-deb -c "$DEB" | awk '{print $6}' >"$TMP/files"
for f in ./usr/bin/hevsize-server ./usr/bin/hevsize ./usr/bin/hevsize-engine \
         ./usr/share/hevsize/proto/hevsize/v1/sizing_service.proto ./usr/share/hevsize/proto/hevsize/v1/design.proto \
         ./usr/share/doc/hevsize/README.md ./usr/lib/systemd/system/hevsize.service \
         ./usr/share/doc/hevsize/deploy/Dockerfile ./usr/share/doc/hevsize/deploy/kubernetes/statefulset.yaml; do
  check "the package holds $f" grep -qx "$f" "$TMP/files"
done
DEPENDS="$(dpkg-deb -f "$DEB" Depends)"
for lib in libgrpc++1.51 libprotobuf32 libsqlite3-0 libssl3 libnlopt0 libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0; do
  check "Depends lists $lib ($DEPENDS)" grep -q "$lib" <<<"$DEPENDS"
done
check "Version is $VERSION" test "$(dpkg-deb -f "$DEB" Version)" = "$VERSION"
dpkg-deb -x "$DEB" "$TMP/root"
check "the packaged server prints its version" test "$("$TMP/root/usr/bin/hevsize-server" --version)" = "hevsize-server $VERSION"
if command -v systemd-analyze >/dev/null 2>&1; then
  # The unit as packaged, its ExecStart pointed at the unpacked binary.
  sed "s#/usr/bin/hevsize-server#$TMP/root/usr/bin/hevsize-server#" "$TMP/root/usr/lib/systemd/system/hevsize.service" \
    >"$TMP/hevsize.service"
  check "systemd-analyze verify hevsize.service" systemd-analyze verify "$TMP/hevsize.service"
fi
echo "packaging_test: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
