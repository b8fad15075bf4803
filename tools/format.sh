#!/usr/bin/env bash
# Lays out every C++ file of the repository by .clang-format (Google's style at 120 columns), with Debian's
# clang-format-14. `tools/format.sh` rewrites the files in place; `tools/format.sh --check` changes nothing and
# fails, naming each file that is not laid out, as tools/test.sh does before it builds.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=clang-format-14
command -v "$tool" >/dev/null || { echo "format: $tool not found (tools/install-deps.sh installs it)" >&2; exit 2; }
mapfile -t files < <(git ls-files -- '*.cpp' '*.h' '*.cc')
if [ "${1:-}" = "--check" ]; then
  # One clang-format for all files: each line out of place is reported as "FILE:LINE:COL: error: ...".
  status=0
  report=$("$tool" --style=file --dry-run -Werror "${files[@]}" 2>&1) || status=$?
  mapfile -t bad < <(grep -oE '^[^:]+:[0-9]+:[0-9]+: error' <<<"$report" | cut -d: -f1 | sort -u)
  if [ "${#bad[@]}" -ne 0 ]; then
    echo "format: ${#bad[@]} file(s) not laid out by .clang-format (run tools/format.sh): ${bad[*]}" >&2
    exit 1
  fi
  if [ "$status" -ne 0 ]; then
    echo "format: $tool failed: ${report%%$'\n'*}" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files laid out by .clang-format"
else
  "$tool" --style=file -i "${files[@]}"
fi
