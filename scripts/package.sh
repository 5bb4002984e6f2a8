#!/usr/bin/env bash
# Build the Debian package hooke_VERSION_ARCH.deb (dpkg-deb) for this machine's architecture:
#   /usr/bin/hooke, /usr/bin/hooke-server            the native Release binaries (stripped)
#   /usr/share/hooke/site, /usr/share/hooke/lessons  the web build and the lessons
#   /lib/systemd/system/hooke-server.service         the service (user hooke, data in /var/lib/hooke)
#   /etc/default/hooke-server                        its options (a conffile)
#   /usr/share/man/man1/hooke{,-server}.1.gz         man pages made from each binary's --help
#   /usr/share/doc/hooke/                            README.md, server.md, protocol.md, copyright
# Depends: is computed by dpkg-shlibdeps from the libraries the binaries link, plus adduser.
# Usage: scripts/package.sh [--no-build] [--out DIR]   (env: HOOKE_BUILD, HOOKE_WASM_BUILD, HOOKE_JOBS)
#   --no-build  package the binaries and site already built (else scripts/build.sh runs first)
#   --out DIR   where the .deb goes (default: BUILD/package); its path is the last line printed
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${HOOKE_BUILD:-$root/build}"
wasm_build="${HOOKE_WASM_BUILD:-$root/build-wasm}"
out="$build/package"
do_build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) do_build=0 ;;
    --out) [ $# -ge 2 ] || { echo "package: --out needs a folder" >&2; exit 2; }; out="$2"; shift ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "package: unknown argument \"$1\" (see --help)" >&2; exit 2 ;;
  esac
  shift
done
for tool in dpkg-deb dpkg-shlibdeps strip gzip; do
  command -v "$tool" >/dev/null || { echo "package: $tool is missing (scripts/setup.sh --run installs it)" >&2; exit 2; }
done

if [ "$do_build" = 1 ]; then bash "$root/scripts/setup.sh" --run && bash "$root/scripts/build.sh"; fi

site="$wasm_build/site"
for f in "$build/hooke" "$build/server/hooke-server"; do
  [ -x "$f" ] || { echo "package: $f is not built (run scripts/build.sh, or drop --no-build)" >&2; exit 2; }
done
[ -f "$site/index.html" ] || { echo "package: no web site at $site (run scripts/build-web.sh, or drop --no-build)" >&2; exit 2; }
[ -n "$(find "$site" -name '*.wasm' -print -quit)" ] || { echo "package: no .wasm file in $site" >&2; exit 2; }

version="$(sed -n 's/^project(hooke VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")"
[ -n "$version" ] || { echo "package: no version in CMakeLists.txt project()" >&2; exit 2; }
arch="$(dpkg --print-architecture)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
deb="$out/hooke_${version}_${arch}.deb"

work="$(mktemp -d "$out/.stage.XXXXXX")"
trap 'rm -rf "$work"' EXIT
stage="$work/hooke"
install -d "$stage/DEBIAN" "$stage/usr/bin" "$stage/usr/share/hooke" "$stage/usr/share/man/man1" \
  "$stage/usr/share/doc/hooke" "$stage/lib/systemd/system" "$stage/etc/default"

install -m 0755 "$build/hooke" "$build/server/hooke-server" "$stage/usr/bin/"
strip --strip-unneeded --remove-section=.comment --remove-section=.note "$stage/usr/bin/hooke" "$stage/usr/bin/hooke-server"
cp -r "$site" "$stage/usr/share/hooke/site"
mkdir -p "$stage/usr/share/hooke/lessons"
for d in "$root"/lessons/*/; do
  [ -f "$d/scene.json" ] && cp -r "${d%/}" "$stage/usr/share/hooke/lessons/"
done
install -m 0644 "$root/packaging/hooke-server.service" "$stage/lib/systemd/system/"
install -m 0644 "$root/packaging/hooke-server.default" "$stage/etc/default/hooke-server"
install -m 0644 "$root/README.md" "$root/docs/server.md" "$root/docs/protocol.md" "$stage/usr/share/doc/hooke/"
cat > "$stage/usr/share/doc/hooke/copyright" <<COPY
Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: hooke
Comment: the site bundles three.js (MIT), uPlot (MIT) and marked (MIT) from npm.
COPY

# Man pages: the --help text of each binary, with the files the package installs.
manpage() {  # name, one-line summary, help text, files section
  local name="$1" summary="$2" help="$3" files="$4"
  {
    printf '.TH %s 1 "" "hooke %s" "User Commands"\n' "$(echo "$name" | tr a-z A-Z)" "$version"
    printf '.SH NAME\n%s \\- %s\n.SH SYNOPSIS\n.nf\n' "$name" "$summary"
    printf '%s\n' "$help" | sed -e 's/\\/\\e/g' -e 's/^\([.'"'"']\)/\\\&\1/'
    printf '.fi\n.SH FILES\n%s\n' "$files"
    printf '.SH SEE ALSO\n/usr/share/doc/hooke/README.md, /usr/share/doc/hooke/server.md\n'
  } | gzip -9n > "$stage/usr/share/man/man1/$name.1.gz"
}
manpage hooke "mass-spring rigid bodies: run, check and study scenes" "$("$build/hooke" --help)" \
  "$(printf '.TP\n/usr/share/hooke/lessons\nthe lessons, found next to /usr/bin when --dir is not given')"
manpage hooke-server "classroom simulator server (HTTP and WebSocket)" "$("$build/server/hooke-server" --help)" \
  "$(printf '.TP\n/etc/default/hooke-server\nHOOKE_SERVER_OPTS, the options of the hooke-server service\n.TP\n/usr/share/hooke/site, /usr/share/hooke/lessons\nthe web site and the lessons, found next to /usr/bin when --web-root and --lessons-dir are not given\n.TP\n/var/lib/hooke\nthe service'"'"'s data folder (scenes.db)')"

# Depends: the Debian packages of the shared libraries the binaries link (dpkg-shlibdeps wants a
# debian/control beside it), plus adduser for the maintainer scripts.
mkdir -p "$work/src/debian"
printf 'Source: hooke\n\nPackage: hooke\nArchitecture: any\n' > "$work/src/debian/control"
shlibs="$(cd "$work/src" && dpkg-shlibdeps -O "$stage/usr/bin/hooke" "$stage/usr/bin/hooke-server" 2>"$work/shlibdeps.err")" || {
  cat "$work/shlibdeps.err" >&2; exit 1; }
depends="$(printf '%s' "$shlibs" | sed -n 's/^shlibs:Depends=//p')"
[ -n "$depends" ] || { echo "package: dpkg-shlibdeps found no dependencies" >&2; exit 1; }

installed_kb="$(du -sk --exclude=DEBIAN "$stage" | cut -f1)"
cat > "$stage/DEBIAN/control" <<CONTROL
Package: hooke
Version: $version
Architecture: $arch
Maintainer: hooke developers <hooke@localhost>
Installed-Size: $installed_kb
Depends: $depends, adduser
Section: education
Priority: optional
Homepage: http://localhost/hooke
Description: classroom simulator of rigid bodies made of point masses and stiff springs
 hooke-server serves the browser app (three.js, WebAssembly) and the lessons over HTTP on
 port 8080 and simulation sessions over WebSocket on port 8081, with class mode for a teacher
 and students on the LAN; hooke is the command-line tool (run, compare, study, lessons).
 The service hooke-server runs as the system user hooke with its data in /var/lib/hooke and
 its options in /etc/default/hooke-server.
CONTROL
echo "/etc/default/hooke-server" > "$stage/DEBIAN/conffiles"
install -m 0755 "$root/packaging/postinst" "$root/packaging/prerm" "$root/packaging/postrm" "$stage/DEBIAN/"

find "$stage" -type d -exec chmod 0755 {} +
find "$stage/usr/share" "$stage/etc" "$stage/lib" -type f -exec chmod 0644 {} +
dpkg-deb --root-owner-group -Zxz --build "$stage" "$deb" >/dev/null
echo "package: $(dpkg-deb -f "$deb" Package)_$(dpkg-deb -f "$deb" Version)_$(dpkg-deb -f "$deb" Architecture), Depends: $(dpkg-deb -f "$deb" Depends)"
echo "$deb"
