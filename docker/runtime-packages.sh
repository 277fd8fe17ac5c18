#!/bin/sh
# Prints the Debian packages that provide the shared libraries the given binaries link
# (ldd -> dpkg -S), so the runtime stage installs exactly what the builder's binaries need.
# Libraries loaded with dlopen (the Vulkan loader and its ICDs) are not visible to ldd; the
# Dockerfile names those itself. Usage: runtime-packages.sh BINARY...
set -eu
for bin in "$@"; do
  ldd "$bin" | awk '/=> \// { print $3 }'
done | sort -u | while read -r lib; do
  real="$(readlink -f "$lib")"
  # merged /usr: dpkg may have recorded /lib/... or /usr/lib/...
  for p in "$lib" "$real" "/usr$lib" "/usr$real" "${lib#/usr}" "${real#/usr}"; do
    pkg="$(dpkg -S "$p" 2>/dev/null | head -n1 | cut -d: -f1)" && [ -n "$pkg" ] && { echo "$pkg"; break; }
  done || { echo "runtime-packages.sh: no package owns $lib" >&2; exit 1; }
done | sort -u
