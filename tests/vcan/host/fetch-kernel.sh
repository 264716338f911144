#!/bin/sh
# Fetch and unpack the Debian kernel for the vcan test VM, reproducibly.
#
#   tests/vcan/host/fetch-kernel.sh [VMDIR]        (VMDIR default build/vm)
#
# Downloads the package pinned in tests/vcan/host/kernel.pin with `apt-get download`
# (no install), checks its SHA-256, unpacks it with `dpkg -x` and generates
# modules.dep with `depmod -b` (the package ships none: its postinst makes it).
# If the mirror no longer has the pinned version, it resolves linux-image-amd64
# to the concrete package apt would install now, warns, and uses that.
# The result is recorded in VMDIR/kernel.lock as
#   package=... version=... sha256=... release=... tree=...
# and every later run that finds the lock and the unpacked tree does nothing.
set -eu
vmdir=${1:-build/vm}
mkdir -p "$vmdir" && vmdir=$(cd "$vmdir" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
pin="$here/kernel.pin"
lock="$vmdir/kernel.lock"
say() { echo "vm-kernel: $*"; }
die() { echo "vm-kernel: FAIL: $*" >&2; exit 1; }

if [ -f "$lock" ]; then
    tree=$(sed -n 's/^tree=//p' "$lock")
    release=$(sed -n 's/^release=//p' "$lock")
    if [ -n "$tree" ] && [ -f "$tree/boot/vmlinuz-$release" ] \
        && [ -f "$tree/lib/modules/$release/modules.dep" ]; then
        exit 0   # cached
    fi
fi
for tool in apt-get apt-cache dpkg depmod sha256sum; do
    command -v "$tool" >/dev/null 2>&1 || die "'$tool' not found (Debian packages apt, dpkg, kmod, coreutils)"
done

pin_pkg=$(sed -n 's/^package=//p' "$pin")
pin_ver=$(sed -n 's/^version=//p' "$pin")
pin_sha=$(sed -n 's/^sha256=//p' "$pin")
[ -n "$pin_pkg" ] && [ -n "$pin_ver" ] || die "$pin has no package= or version= line"

mkdir -p "$vmdir/debs"
debs="$vmdir/debs"

# apt-get download needs package lists; a fresh machine may have none yet.
have_lists() { apt-cache policy linux-image-amd64 2>/dev/null | grep -q 'Candidate: [0-9]'; }
if ! have_lists; then
    if [ "$(id -u)" = 0 ]; then
        say "no apt package lists: apt-get update"
        apt-get update -qq || die "apt-get update failed (is the Debian mirror reachable?)"
    fi
    have_lists || die "apt knows no linux-image-amd64: run 'apt-get update' as root (Debian mirror needed)"
fi

# Download PKG=VER into $debs; prints nothing, returns apt's status.
download() {
    (cd "$debs" && apt-get download -q -o APT::Sandbox::User=root "$1=$2" >/dev/null 2>"$vmdir/apt-download.err")
}

pkg=$pin_pkg ver=$pin_ver want_sha=$pin_sha
deb="$debs/${pkg}_${ver}_amd64.deb"
if [ ! -f "$deb" ]; then
    say "apt-get download $pkg=$ver (about 70 MB)"
    if ! download "$pkg" "$ver"; then
        # The pin is gone from the mirror (security updates replace old versions).
        meta_dep=$(apt-cache depends linux-image-amd64 | sed -n 's/^ *Depends: \(linux-image-[^ ]*\)$/\1/p' | head -n1)
        [ -n "$meta_dep" ] || die "cannot resolve linux-image-amd64 to a kernel package: $(cat "$vmdir/apt-download.err")"
        new_ver=$(apt-cache show --no-all-versions "$meta_dep" | sed -n 's/^Version: //p' | head -n1)
        say "WARNING: pinned $pkg=$ver is not on the mirror ($(tr '\n' ' ' <"$vmdir/apt-download.err"))"
        say "WARNING: using what apt resolves for linux-image-amd64 now: $meta_dep=$new_ver"
        say "WARNING: re-pin by copying build/vm/kernel.lock's package/version/sha256 into tests/vcan/host/kernel.pin"
        pkg=$meta_dep ver=$new_ver
        want_sha=$(apt-cache show --no-all-versions "$pkg" | sed -n 's/^SHA256: //p' | head -n1)
        deb="$debs/${pkg}_${ver}_amd64.deb"
        [ -f "$deb" ] || download "$pkg" "$ver" || die "apt-get download $pkg=$ver failed: $(cat "$vmdir/apt-download.err")"
    fi
fi
# apt-get writes the epoch-less version into the file name; find what it wrote.
[ -f "$deb" ] || deb=$(ls "$debs/${pkg}_"*"_amd64.deb" 2>/dev/null | head -n1)
[ -f "$deb" ] || die "apt-get download reported success but no $pkg .deb is in $debs"
got_sha=$(sha256sum "$deb" | cut -d' ' -f1)
if [ -n "$want_sha" ] && [ "$got_sha" != "$want_sha" ]; then
    rm -f "$deb"
    die "SHA-256 of $(basename "$deb") is $got_sha, expected $want_sha; deleted it"
fi

tree="$vmdir/kernel/$pkg-$ver"
tree=$(mkdir -p "$tree" && cd "$tree" && pwd)
say "unpacking $(basename "$deb") into $tree"
rm -rf "$tree.tmp"
dpkg -x "$deb" "$tree.tmp" || die "dpkg -x $deb failed"
release=$(ls "$tree.tmp/lib/modules" | head -n1)
[ -n "$release" ] && [ -f "$tree.tmp/boot/vmlinuz-$release" ] || die "$(basename "$deb") holds no /boot/vmlinuz-*: not a kernel image package?"
depmod -b "$tree.tmp" "$release" || die "depmod -b failed for $release"
rm -rf "$tree"
mv "$tree.tmp" "$tree"

printf 'package=%s\nversion=%s\nsha256=%s\nrelease=%s\ntree=%s\n' \
    "$pkg" "$ver" "$got_sha" "$release" "$tree" >"$lock"
say "kernel $release from $pkg=$ver recorded in $lock"
