#!/usr/bin/env bash
# Vigil's enforced habits (docs/style.md): clang-format over every C/C++ file of the tree,
# clang-tidy (the check set of .clang-tidy) over every product and harness translation unit.
# Both are pinned to LLVM 14 (Debian 12's clang-format-14 / clang-tidy-14): another version
# formats differently.
#   usage: tests/lint/lint.sh format            check formatting, print the first diff lines
#          tests/lint/lint.sh fix-format        rewrite the files in place
#          tests/lint/lint.sh tidy BUILD_DIR    clang-tidy over BUILD_DIR/compile_commands.json
# Exit status: 0 clean, 1 findings, 2 usage or a missing tool.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
JOBS="${VIGIL_JOBS:-$(nproc 2>/dev/null || echo 2)}"
FORMAT="${CLANG_FORMAT:-clang-format-14}"
TIDY="${CLANG_TIDY:-clang-tidy-14}"
log() { printf '[lint] %s\n' "$*" >&2; }

# Every C/C++ source of the tree: the tracked files in a git checkout, else (a source
# package) the same folders searched.
sources() {
  cd "$ROOT"
  if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    git ls-files -- '*.cpp' '*.hpp' '*.h' '*.c'
  else
    find common firmware hostlink sim_controller tests -type f \
      \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' \) | sort
  fi
}

need() { command -v "$1" >/dev/null || { log "$1 missing (Debian package ${1}; ./vigil deps)"; exit 2; }; }

case "${1:-}" in
  format)
    need "$FORMAT"
    bad=0
    while IFS= read -r f; do
      if ! "$FORMAT" --dry-run --Werror "$ROOT/$f" 2>/dev/null; then
        bad=$((bad + 1))
        log "not formatted: $f (tests/lint/lint.sh fix-format rewrites it)"
        "$FORMAT" "$ROOT/$f" | diff -u "$ROOT/$f" - | sed -n '3,12p' >&2 || true
      fi
    done < <(sources)
    ((bad == 0)) || { log "$bad files not formatted"; exit 1; }
    log "format: $(sources | wc -l) files clean"
    ;;
  fix-format)
    need "$FORMAT"
    sources | (cd "$ROOT" && xargs "$FORMAT" -i)
    ;;
  tidy)
    need "$TIDY"
    build="${2:?usage: lint.sh tidy BUILD_DIR}"
    db="$build/compile_commands.json"
    [[ -f "$db" ]] || { log "$db missing: configure with CMAKE_EXPORT_COMPILE_COMMANDS (the default here)"; exit 2; }
    # Product and harness translation units that the build compiles; tests are formatted but
    # not tidied (GoogleTest's macros expand to code the checks were not written for).
    mapfile -t units < <(sources | grep -E '^(common|firmware|hostlink|sim_controller)/.*\.cpp$' |
      while IFS= read -r f; do grep -qF "\"file\": \"$ROOT/$f\"" "$db" && echo "$ROOT/$f"; done)
    ((${#units[@]} > 0)) || { log "no product translation unit in $db"; exit 2; }
    out="$(mktemp)"; trap 'rm -f "$out"' EXIT
    printf '%s\n' "${units[@]}" | xargs -P "$JOBS" -n 2 "$TIDY" -p "$build" --quiet \
      --header-filter="^$ROOT/(common|firmware|hostlink|sim_controller)/" >"$out" 2>/dev/null || true
    findings="$(grep -cE ': (warning|error): ' "$out" || true)"
    if ((findings > 0)); then
      grep -E ': (warning|error): ' "$out" | sort -u >&2
      log "tidy: $findings findings in ${#units[@]} translation units"
      exit 1
    fi
    log "tidy: ${#units[@]} translation units clean"
    ;;
  *) sed -n '2,9p' "${BASH_SOURCE[0]}" >&2; exit 2 ;;
esac
