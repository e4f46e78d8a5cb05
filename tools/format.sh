#!/usr/bin/env bash
# clang-format (style in .clang-format) over shoal's C++ files: tracked, or new and not ignored.
#
#   tools/format.sh           formats every such .h, .cc and .cpp file in place (make format)
#   tools/format.sh --check   changes nothing; lists each file that formatting would change and
#                             exits 1 if there is one (make test runs this)
#
# Environment: CLANG_FORMAT (default clang-format; Debian package clang-format).
set -euo pipefail
root=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
cd "$root"
format=${CLANG_FORMAT:-clang-format}
command -v "$format" >/dev/null || { echo "format: $format not found (Debian package clang-format, make deps)" >&2; exit 2; }

# Tracked files and new ones not yet added (untracked, not ignored): a new header is checked
# before its first commit.
mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.h' '*.cc' '*.cpp')
case "${1:-}" in
  "")
    printf '%s\0' "${files[@]}" | xargs -0 -n 32 "$format" -i
    echo "format: ${#files[@]} files formatted";;
  --check)
    bad=0
    for f in "${files[@]}"; do
      if ! "$format" "$f" | cmp -s - "$f"; then echo "format: $f is not formatted (tools/format.sh)"; bad=1; fi
    done
    [ "$bad" = 0 ] && echo "format: ${#files[@]} files, all formatted"
    exit "$bad";;
  *) echo "usage: tools/format.sh [--check]" >&2; exit 2;;
esac
