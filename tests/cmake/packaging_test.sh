#!/usr/bin/env bash
# cmake/packaging.cmake: cpack builds the .deb into a temporary directory; the
# package holds the binaries, the protos, the docs and the systemd unit, lists
# its Debian library dependencies and real metadata (a Maintainer with an
# address, no placeholder Homepage, a DEP-5 copyright file), its server runs
# from the unpacked tree, its unit starts /usr/bin/hevsize-server; and
# `cmake --install --prefix DIR` (the README's install, into a temporary
# prefix) installs a unit whose ExecStart is DIR/bin/hevsize-server, which
# (where systemd-analyze exists) verifies as installed. Installs nothing
# outside the temporary directory.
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
         ./usr/share/doc/hevsize/README.md ./usr/share/doc/hevsize/copyright ./usr/lib/systemd/system/hevsize.service \
         ./usr/share/doc/hevsize/deploy/Dockerfile ./usr/share/doc/hevsize/deploy/kubernetes/statefulset.yaml; do
  check "the package holds $f" grep -qx "$f" "$TMP/files"
done
DEPENDS="$(dpkg-deb -f "$DEB" Depends)"
for lib in libgrpc++1.51 libprotobuf32 libsqlite3-0 libssl3 libnlopt0 libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0; do
  check "Depends lists $lib ($DEPENDS)" grep -q "$lib" <<<"$DEPENDS"
done
check "Version is $VERSION" test "$(dpkg-deb -f "$DEB" Version)" = "$VERSION"
MAINTAINER="$(dpkg-deb -f "$DEB" Maintainer)"
check "Maintainer is 'Name <address>' ($MAINTAINER)" grep -Eq '^[^<>]+ <[^<>@ ]+@[^<>@ ]+>$' <<<"$MAINTAINER"
check "Maintainer is no placeholder ($MAINTAINER)" bash -c '! grep -q "@localhost" <<<"$1"' _ "$MAINTAINER"
HOMEPAGE="$(dpkg-deb -f "$DEB" Homepage)"
check "Homepage is unset or no placeholder ($HOMEPAGE)" bash -c '! grep -q "localhost" <<<"$1"' _ "$HOMEPAGE"
check "the long Description has more than one line" test "$(dpkg-deb -f "$DEB" Description | wc -l)" -gt 3
dpkg-deb -x "$DEB" "$TMP/root"
check "the copyright file is DEP-5" grep -q '^Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' \
  "$TMP/root/usr/share/doc/hevsize/copyright"
check "the packaged server prints its version" test "$("$TMP/root/usr/bin/hevsize-server" --version)" = "hevsize-server $VERSION"
check "the packaged unit starts /usr/bin/hevsize-server" \
  grep -q '^ExecStart=/usr/bin/hevsize-server ' "$TMP/root/usr/lib/systemd/system/hevsize.service"
check "the packaged unit has no unfilled @VARIABLE@" bash -c '! grep -q "@HEVSIZE_" "$1"' _ "$TMP/root/usr/lib/systemd/system/hevsize.service"

# The README's install command, into a prefix of its own.
cmake --install "$BUILD_DIR" --prefix "$TMP/prefix" >"$TMP/install.log" 2>&1
check "cmake --install --prefix succeeded" test $? -eq 0
UNIT="$TMP/prefix/lib/systemd/system/hevsize.service"
check "the installed unit starts $TMP/prefix/bin/hevsize-server" grep -q "^ExecStart=$TMP/prefix/bin/hevsize-server " "$UNIT"
check "the installed unit's server exists" test -x "$TMP/prefix/bin/hevsize-server"
if command -v systemd-analyze >/dev/null 2>&1; then
  check "systemd-analyze verify the installed unit (as installed, unedited)" systemd-analyze verify "$UNIT"
else
  echo "packaging_test: systemd-analyze is not installed (apt-get install systemd); the unit was not verified"
fi
echo "packaging_test: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
