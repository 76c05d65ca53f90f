#!/usr/bin/env bash
# Format check: every tracked C++ file is laid out as .clang-format says (clang-format 14, the
# version Debian 12 ships; another version may lay a few lines out differently). Prints each
# file that differs and how to fix it; exit status 1 when any does.
#   .ci/format.sh          check
#   .ci/format.sh --fix    rewrite the files in place
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format >/dev/null; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang-format >/dev/null
fi
mapfile -t files < <(git ls-files '*.cpp' '*.h')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  printf 'format: %s differs from .clang-format\n' "${bad[@]}" >&2
  echo "format: ${#bad[@]} of ${#files[@]} files; fix with .ci/format.sh --fix" >&2
  exit 1
fi
echo "format: ${#files[@]} files as .clang-format says ($(clang-format --version | head -1))"
