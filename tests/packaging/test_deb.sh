#!/bin/bash
# The Debian package: built with CPack from this build, installed by dpkg (into its own root, so
# that the test machine's packages are not touched), and run from the installed files.
#   test_deb.sh BUILD_DIR WORK_DIR VERSION
set -euo pipefail
build=$(realpath "$1")
work=$(realpath -m "$2")
want_version=${3:?VERSION}
rm -rf "$work"
mkdir -p "$work/root/var/lib/dpkg/info" "$work/root/var/lib/dpkg/updates"
touch "$work/root/var/lib/dpkg/status"
(cd "$build" && cpack -G DEB -B "$work/out" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/out/hocap-studio_*.deb)
echo "package: $deb ($(du -h "$deb" | cut -f1))"
info=$(dpkg-deb --info "$deb")
echo "$info" | grep -E "Package|Version|Depends|Installed-Size"
# dpkg-shlibdeps found the libraries the programs link.
for lib in libqt6widgets6 libvtk9 libopencv libassimp libpcl; do
  echo "$info" | grep -q "Depends:.*$lib" || { echo "Depends lacks $lib"; exit 1; }
done
# Every dependency names a package this machine has (it built the programs against them).
dpkg-deb -f "$deb" Depends | tr ',' '\n' | sed 's/|.*//; s/(.*//; s/ //g' | while read -r pkg; do
  [ -z "$pkg" ] && continue
  dpkg-query -W -f='${Status}\n' "$pkg" 2>/dev/null | grep -q "install ok installed" || { echo "Depends names $pkg, which is not installed here"; exit 1; }
done
contents=$(dpkg-deb --contents "$deb")
for f in ./usr/bin/hocap ./usr/bin/hocap-studio ./usr/share/applications/hocap-studio.desktop \
         ./usr/share/icons/hicolor/scalable/apps/hocap-studio.svg ./usr/share/hocap-studio/hocap-objects.tsv \
         ./usr/share/doc/hocap-studio/MODELS.md; do
  echo "$contents" | grep -q " $f\$" || { echo "the package lacks $f"; exit 1; }
done
# Installed by dpkg itself; the dependencies are this machine's, not in the empty database.
dpkg --root="$work/root" --force-not-root --force-depends --log="$work/dpkg.log" -i "$deb" > "$work/dpkg.out" 2>&1 || { cat "$work/dpkg.out"; exit 1; }
dpkg --root="$work/root" -s hocap-studio | grep -q "Status: install ok installed"
version=$("$work/root/usr/bin/hocap" --version)
echo "installed hocap --version: $version"
[ "$version" = "hocap $want_version" ] || { echo "installed hocap says '$version', not 'hocap $want_version'"; exit 1; }
file -L "$work/root/usr/bin/hocap" | grep -q ", stripped" || { echo "usr/bin/hocap is not stripped"; exit 1; }
QT_QPA_PLATFORM=offscreen "$work/root/usr/bin/hocap-studio" --help | grep -q -- "--label" || { echo "hocap-studio --help failed"; exit 1; }
grep -q "^Exec=hocap-studio" "$work/root/usr/share/applications/hocap-studio.desktop"
echo "the package installs and runs"
