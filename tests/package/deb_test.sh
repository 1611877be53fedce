#!/usr/bin/env bash
# The Debian package, end to end: `cpack -G DEB` makes timelight_<version>_amd64.deb; its control
# fields declare Debian's libraries (none is bundled); it is unpacked into a fresh root with
# `dpkg-deb -x`; no installed ELF file has a RUNPATH but $ORIGIN; the desktop entry validates and
# the MIME type compiles; then the installed `timelight demo --batch` runs from that root with the
# build and source trees hidden (a private mount namespace covers them with empty folders, so a
# path into them fails instead of silently working), and its shutter demo matches the build
# tree's render of the same project bit for bit, on the CPU and on OSMesa.
#
# usage: deb_test.sh BUILD_DIR SOURCE_DIR
# The unpacked root lives outside the build tree (the build tree is hidden while it runs).
set -euo pipefail
build=$(cd "$1" && pwd)
source=$(cd "$2" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/timelight-deb-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
t0=$SECONDS

# --- the package -------------------------------------------------------------------------------
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
[ -n "$version" ] || fail "no CMAKE_PROJECT_VERSION in $build/CMakeCache.txt"
(cd "$build" && cpack -G DEB -B "$work/cpack" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack -G DEB failed"; }
deb="$work/cpack/timelight_${version}_amd64.deb"
[ -f "$deb" ] || { ls "$work/cpack"; fail "cpack made no timelight_${version}_amd64.deb"; }
echo "package: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB, cpack took $((SECONDS - t0)) s"

[ "$(dpkg-deb -f "$deb" Package)" = timelight ] || fail "Package is not timelight"
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "Version is not $version"
[ "$(dpkg-deb -f "$deb" Architecture)" = amd64 ] || fail "Architecture is not amd64"
depends=$(dpkg-deb -f "$deb" Depends)
echo "Depends: $depends"
# One library of each kind the program links, and the two it loads by name at run time.
for dep in libc6 libqt6widgets6 libqt6opengl6 libqt6svg6 libopencv-core406 libavcodec59 libavformat59 \
           libswscale6 libopenimageio2.4 libopenexr-3-1-30 libpng16-16 libosmesa6 libglfw3 librsvg2-2 \
           libzstd1 qt6-qpa-plugins libgl1-mesa-dri; do
  grep -Eq "(^|, )$dep( |,|$)" <<<"$depends" || fail "Depends does not name $dep"
done

# Only timelight's own modules are shared objects in the package: nothing of Debian is bundled.
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
sos=$(grep -E '\.so(\.|$)' <<<"$contents" | sort | tr '\n' ' ')
[ "$sos" = "./usr/lib/timelight/libtimelight-engine.so ./usr/lib/timelight/libtimelight-oiio.so ./usr/lib/timelight/libtimelight-studio.so " ] \
  || fail "the package's shared objects are: $sos"
for f in ./usr/bin/timelight ./usr/share/applications/timelight.desktop \
         ./usr/share/icons/hicolor/scalable/apps/timelight.svg ./usr/share/mime/packages/timelight.xml \
         ./usr/share/doc/timelight/copyright ./usr/share/timelight/resources/shutters/box.json \
         ./usr/share/timelight/farm/slurm-render.sh ./usr/share/timelight/farm/parallel-render.sh \
         ./usr/share/timelight/farm/farm-task.sh ./usr/share/timelight/farm/farm-common.sh; do
  grep -qxF "$f" <<<"$contents" || fail "the package has no $f"
done
# Every shader of the source tree, and nothing else under shaders/.
want=$(cd "$source/shaders" && find . -type f | sed 's|^\.|./usr/share/timelight/shaders|' | sort)
have=$(grep '^./usr/share/timelight/shaders/.*[^/]$' <<<"$contents" | sort)
[ "$want" = "$have" ] || fail "the package's shaders differ from the source tree's: $(diff <(echo "$want") <(echo "$have") | head -5)"

# --- a fresh root ------------------------------------------------------------------------------
root="$work/root"
dpkg-deb -x "$deb" "$root"
for elf in "$root/usr/bin/timelight" "$root"/usr/lib/timelight/*.so; do
  readelf -h "$elf" | grep -q "Class: *ELF64" || fail "$elf is not a 64-bit ELF file"
  paths=$(readelf -d "$elf" | sed -n 's/.*(\(RPATH\|RUNPATH\)).*\[\(.*\)\]/\2/p')
  case "$paths" in
    ""|'$ORIGIN') ;;
    *) fail "$(basename "$elf") has run path '$paths'" ;;
  esac
done
# No installed text file names the build or source tree.
if grep -rIl -e "$build" -e "$source" "$root" > "$work/named" 2>/dev/null; then
  fail "installed files name the build tree: $(cat "$work/named")"
fi
desktop-file-validate "$root/usr/share/applications/timelight.desktop" > "$work/desktop.log" 2>&1 \
  || { cat "$work/desktop.log"; fail "the desktop entry does not validate"; }
[ ! -s "$work/desktop.log" ] || { cat "$work/desktop.log"; fail "desktop-file-validate has remarks on the desktop entry"; }
XDG_DATA_DIRS="$root/usr/share" update-mime-database "$root/usr/share/mime" > "$work/mime.log" 2>&1 \
  || { cat "$work/mime.log"; fail "the MIME type does not compile"; }
grep -q '^application/x-timelight-project application/json$' "$root/usr/share/mime/subclasses" \
  || fail "the MIME database does not make timelight projects a kind of JSON"
grep -qa 'application/x-timelight-project' "$root/usr/share/mime/magic" || fail "the MIME database has no magic for projects"

# --- the installed program, with the build and source trees out of sight -----------------------
hide=("$source")
case "$build/" in "$source/"*) ;; *) hide+=("$build") ;; esac
if [ "$(id -u)" -eq 0 ] && unshare -m true 2> /dev/null; then
  installed() {
    unshare -m bash -c 'for d in "${@:2:$1}"; do mount -t tmpfs -o size=1m,mode=0755 timelight-hidden "$d"; done
                        shift $(($1 + 1)); exec "$@"' _ "${#hide[@]}" "${hide[@]}" \
      env -u TL_SHADER_DIR -u TL_RESOURCE_DIR -u LD_LIBRARY_PATH "$@"
  }
  installed test ! -e "$build/CMakeCache.txt" || fail "the mount namespace did not hide the build tree"
  echo "the build and source trees are hidden from the installed program"
else
  installed() { env -u TL_SHADER_DIR -u TL_RESOURCE_DIR -u LD_LIBRARY_PATH "$@"; }
  echo "note: not root (or no mount namespaces): the build and source trees stay visible to the installed program"
fi
ldd_out=$(installed ldd "$root/usr/lib/timelight/libtimelight-studio.so" "$root/usr/lib/timelight/libtimelight-engine.so" "$root/usr/lib/timelight/libtimelight-oiio.so")
! grep -q 'not found' <<<"$ldd_out" || fail "a module's library is not found: $(grep 'not found' <<<"$ldd_out")"
grep -q "$root/usr/lib/timelight/libtimelight-engine.so" <<<"$ldd_out" || fail "the studio module does not find the engine beside it"

[ "$(installed "$root/usr/bin/timelight" --version)" = "timelight $version" ] || fail "the installed --version is wrong"
for recipe in slurm-render.sh parallel-render.sh; do
  [ -x "$root/usr/share/timelight/farm/$recipe" ] || fail "the installed $recipe is not executable"
  installed "$root/usr/share/timelight/farm/$recipe" --help | grep -q "^usage: $recipe" || fail "the installed $recipe --help fails"
done
t1=$SECONDS
installed "$root/usr/bin/timelight" demo --batch -o "$work/installed" > "$work/demo.log" 2>&1 \
  || { tail -20 "$work/demo.log"; fail "the installed timelight demo --batch failed"; }
echo "installed demo --batch: $((SECONDS - t1)) s"
grep -q 'rendered [0-9]* projects' "$work/demo.log" || fail "the demo did not say what it rendered"
project="$work/installed/projects/shutter-speeds.json"
[ -f "$project" ] && [ -s "$work/installed/shutter-speeds.mp4" ] || fail "the installed demo wrote no shutter project and movie"
# The demo's own output: the build tree renders the same project to the same movie, byte for byte.
"$build/timelight" render "$project" -o "$work/build-speeds.mp4" --quiet || fail "the build tree's render of the demo project failed"
cmp "$work/installed/shutter-speeds.mp4" "$work/build-speeds.mp4" || fail "the installed demo's shutter-speeds.mp4 differs from the build tree's render"
# The shader library in use is the installed one: a render on OSMesa needs it.
for gpu in none osmesa; do
  installed "$root/usr/bin/timelight" render "$project" -o "$work/installed-$gpu.####.exr" --frames 2-4 --gpu "$gpu" --quiet \
    || fail "the installed render (--gpu $gpu) failed"
  "$build/timelight" render "$project" -o "$work/build-$gpu.####.exr" --frames 2-4 --gpu "$gpu" --quiet \
    || fail "the build tree's render (--gpu $gpu) failed"
  for f in 0002 0003 0004; do
    cmp "$work/installed-$gpu.$f.exr" "$work/build-$gpu.$f.exr" || fail "frame $f (--gpu $gpu) differs between the package and the build tree"
  done
done
echo "package test passed in $((SECONDS - t0)) s"
