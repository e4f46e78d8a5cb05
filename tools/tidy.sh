#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) over shoal's C++ files that changed, using the compile
# database of the release build (build/compile_commands.json). Exits 1 on any finding.
#
#   tools/tidy.sh                 files changed since the merge base with origin/main (or main),
#                                 committed or not: what to run before submitting (make tidy)
#   tools/tidy.sh HEAD~1          files changed by the last commit (make test runs this)
#   TIDY_ALL=1 tools/tidy.sh      every file of the compile database
#
# A changed header is checked through the .cc/.cpp beside it, or else through the first
# translation unit that includes it; its findings are reported via the header filter, which
# covers core/, proofs/, checks/, tests/ and bench/ of this checkout and nothing in /usr/include.
# Files that are not in the compile database (tests/fuzz/, which only the clang fuzz preset
# builds) are listed and skipped. Environment: TIDY_BUILD (default build), TIDY_JOBS (default
# nproc), CLANG_TIDY (default clang-tidy).
set -euo pipefail
root=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
cd "$root"
build=${TIDY_BUILD:-build}
jobs=${TIDY_JOBS:-$(nproc)}
tidy=${CLANG_TIDY:-clang-tidy}
db="$build/compile_commands.json"

command -v "$tidy" >/dev/null || { echo "tidy: $tidy not found (Debian package clang-tidy, make deps)" >&2; exit 2; }
[ -f "$db" ] || { echo "tidy: no $db: configure first (cmake --preset release)" >&2; exit 2; }

# The translation units of the compile database, relative to the checkout.
mapfile -t units < <(python3 - "$db" "$root" <<'EOF'
import json, os, sys
root = os.path.realpath(sys.argv[2])
for entry in json.load(open(sys.argv[1])):
    path = os.path.realpath(os.path.join(entry["directory"], entry["file"]))
    if path.startswith(root + "/"):
        print(os.path.relpath(path, root))
EOF
)

if [ "${TIDY_ALL:-0}" = 1 ]; then
  changed=("${units[@]}")
  what="all files"
else
  if [ $# -ge 1 ]; then
    base=$1
    what="changes since $base"
    if ! git rev-parse -q --verify "$base^{commit}" >/dev/null; then
      echo "tidy: $base is not a commit here (a one-commit or shallow clone?): nothing checked"
      exit 0
    fi
    mapfile -t changed < <(git diff --name-only --diff-filter=d "$base" HEAD --)
  else
    upstream=main
    git rev-parse -q --verify origin/main >/dev/null && upstream=origin/main
    base=$(git merge-base HEAD "$upstream")
    what="changes since the merge base with $upstream (${base:0:12}), uncommitted included"
    mapfile -t changed < <({ git diff --name-only --diff-filter=d "$base" --;
                             git ls-files --others --exclude-standard; } | sort -u)
  fi
fi

in_db() { local f; for f in "${units[@]}"; do [ "$f" = "$1" ] && return 0; done; return 1; }

declare -A pick=()
skipped=()
for f in "${changed[@]}"; do
  case "$f" in
    core/*|proofs/*|checks/*|tests/*|bench/*) ;;
    *) continue ;;
  esac
  case "$f" in
    *.cc|*.cpp)
      if in_db "$f"; then pick[$f]=1; else skipped+=("$f"); fi ;;
    *.h)
      stem=${f%.h} unit=
      for c in "$stem.cc" "$stem.cpp"; do in_db "$c" && unit=$c && break; done
      if [ -z "$unit" ]; then
        for c in "${units[@]}"; do
          if grep -q "#include \"$f\"" "$c"; then unit=$c; break; fi
        done
      fi
      if [ -n "$unit" ]; then pick[$unit]=1; else skipped+=("$f"); fi ;;
  esac
done

for f in "${skipped[@]}"; do echo "tidy: skipped $f (not in $db)"; done
if [ ${#pick[@]} -eq 0 ]; then
  echo "tidy: $what: no C++ file to check"
  exit 0
fi
echo "tidy: $what: ${#pick[@]} translation unit(s), $jobs in parallel"

out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
filter="^$root/(core|proofs|checks|tests|bench)/"
status=0
printf '%s\n' "${!pick[@]}" | sort | \
  xargs -P "$jobs" -I{} sh -c '
    log="$1/$(echo "$2" | tr / _).log"
    if "$3" -p "$4" --quiet --header-filter="$5" "$2" >"$log" 2>&1; then
      echo "tidy: ok     $2"
    else
      echo "tidy: FAILED $2"; touch "$log.failed"
    fi' _ "$out" {} "$tidy" "$build" "$filter"
# Findings (errors) and compiler warnings (shown, not fatal), without clang-tidy's chatter.
for log in "$out"/*.log; do
  [ -e "$log" ] || continue
  grep -v -e '^[0-9]* warnings\? generated\.$' -e '^Suppressed [0-9]* warnings' \
          -e '^Use -header-filter' "$log" || true
  [ -e "$log.failed" ] && status=1
done
exit $status
