#!/usr/bin/env bash
# Install test for clinical sites: build the .deb, make a clean Debian 12 root with debootstrap,
# install the package there with apt (only Debian's packages resolve its dependencies), run it, then
# remove and purge it and check that the site's calibration files survive.
#   packaging/install-test.sh [BUILD_DIR]      (as root; needs debootstrap and the Debian mirror)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}
ROOT=${HDRVR_INSTALL_ROOT:-/var/tmp/hdrvr-install-root}
# The mirror this machine's apt uses (deb822 or one-line sources), else Debian's own.
MIRROR=$(grep -hoE '^URIs: *http[^ ]*/debian$' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -1 | sed 's/^URIs: *//')
[ -n "$MIRROR" ] || MIRROR=$(grep -hoE '^deb +http[^ ]*/debian ' /etc/apt/sources.list 2>/dev/null | head -1 | awk '{print $2}')
[ -n "$MIRROR" ] || MIRROR=http://deb.debian.org/debian

step() { echo "install-test: $*"; }
fail() { echo "install-test: FAILED: $*" >&2; exit 1; }

step "building the package in $BUILD_DIR"
(cd "$BUILD_DIR" && cpack -G DEB >/dev/null)
deb=$(ls -t "$BUILD_DIR"/hdrvr_*_amd64.deb | head -1)
[ -f "$deb" ] || fail "no hdrvr_*_amd64.deb in $BUILD_DIR"
step "package $(basename "$deb"): $(dpkg-deb -f "$deb" Depends | tr '\n' ' ' | cut -c1-200)…"

cleanup() {
  for m in proc sys dev/pts dev; do mountpoint -q "$ROOT/$m" && umount -l "$ROOT/$m" || true; done
}
trap cleanup EXIT

# A clean root each run (a cached base system is reused only if it is a complete, pristine one).
BASE=${ROOT}.base
if [ ! -f "$BASE/.hdrvr-base-complete" ]; then
  step "debootstrap bookworm from $MIRROR (a few minutes)"
  rm -rf "$BASE"
  debootstrap --variant=minbase bookworm "$BASE" "$MIRROR" >/tmp/hdrvr-debootstrap.log 2>&1 || { tail -20 /tmp/hdrvr-debootstrap.log; fail "debootstrap"; }
  touch "$BASE/.hdrvr-base-complete"
fi
rm -rf "$ROOT"
cp -a "$BASE" "$ROOT"
mount -t proc proc "$ROOT/proc"; mount --bind /sys "$ROOT/sys"; mount --bind /dev "$ROOT/dev"; mount --bind /dev/pts "$ROOT/dev/pts"
cp "$deb" "$ROOT/tmp/hdrvr.deb"
in_root() { chroot "$ROOT" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 "$@"; }

step "apt-get install ./hdrvr.deb (+ xvfb for the viewer's start-up)"
in_root apt-get update -qq
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends /tmp/hdrvr.deb xvfb xauth >/tmp/hdrvr-install.log 2>&1 \
  || { tail -30 /tmp/hdrvr-install.log; fail "apt could not install the package"; }

step "hdrvr --version"
in_root hdrvr --version || fail "hdrvr --version"
# A site's calibrated profile: written by the site, found by name, kept through remove and purge.
in_root sh -c 'sed "s/\"name\": \"lcd-medical-800\"/\"name\": \"site-reading-room-1\"/" /usr/share/hdrvr/displays/lcd-medical-800.json > /etc/hdrvr/displays/site-reading-room-1.json'
in_root hdrvr display show site-reading-room-1 --json >/dev/null || fail "the site profile in /etc/hdrvr/displays is not found"
sum_before=$(md5sum "$ROOT/etc/hdrvr/displays/site-reading-room-1.json" | cut -d' ' -f1)

if in_root hdrvr render --help 2>/dev/null | grep -q -- '--operator'; then
  step "hdrvr render (the built-in phantom)"
  in_root hdrvr render --out /tmp/render --json >/tmp/hdrvr-render.json || fail "hdrvr render"
else
  step "hdrvr present (built-in test image)"
  in_root hdrvr present --out /tmp/present --json >/dev/null || fail "hdrvr present"
fi
if in_root sh -c 'command -v hdrvr-viewer' >/dev/null; then
  step "hdrvr-viewer start-up under Xvfb"
  in_root xvfb-run -a hdrvr-viewer --smoke-test || fail "hdrvr-viewer --smoke-test"
fi

step "remove, then purge: the site's calibration must survive"
in_root env DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq hdrvr >/dev/null
[ -f "$ROOT/etc/hdrvr/displays/site-reading-room-1.json" ] || fail "remove deleted the site profile"
in_root env DEBIAN_FRONTEND=noninteractive apt-get purge -y -qq hdrvr >/dev/null
[ -f "$ROOT/etc/hdrvr/displays/site-reading-room-1.json" ] || fail "purge deleted the site profile"
[ "$(md5sum "$ROOT/etc/hdrvr/displays/site-reading-room-1.json" | cut -d' ' -f1)" = "$sum_before" ] || fail "the site profile changed"
in_root sh -c '! command -v hdrvr' >/dev/null || fail "hdrvr still installed after purge"
step "reinstall over the kept site configuration"
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends /tmp/hdrvr.deb >/dev/null || fail "reinstall"
in_root hdrvr display show site-reading-room-1 >/dev/null || fail "site profile not found after reinstall"
echo "install-test: 1 passed, 0 failed"
