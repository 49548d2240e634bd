#!/usr/bin/env bash
# check_layering.sh SOURCE_DIR LAYERS_FILE: every quoted include of a library folder names a header
# of that folder or of a library it links (directly or through others), and the link graph has no
# cycle. LAYERS_FILE is written by CMake from the hilstation_library() calls, one line per
# library: "folder: dep-folder dep-folder ...", so the CMake links are the one statement of the
# layering (docs/architecture.md) and this test holds the includes to it.
set -euo pipefail
src=$1
layers=$2

declare -A direct=()
folders=()
while IFS= read -r line; do
  folder=${line%%:*}
  folders+=("$folder")
  direct[$folder]=${line#*:}
done <"$layers"

# Transitive closure of the link graph; a folder reached from itself is a cycle.
declare -A reach=()
closure() {
  local start=$1 seen=" " queue=(${direct[$1]}) next
  while [ ${#queue[@]} -gt 0 ]; do
    next=${queue[0]}
    queue=("${queue[@]:1}")
    [[ $seen == *" $next "* ]] && continue
    seen+="$next "
    queue+=(${direct[$next]:-})
  done
  reach[$start]=$seen
}
status=0
for f in "${folders[@]}"; do
  closure "$f"
  if [[ ${reach[$f]} == *" $f "* ]]; then
    echo "cycle: $f links itself through${reach[$f]}"
    status=1
  fi
done

# The library folder an include path belongs to: the longest folder that prefixes it.
owner() {
  local path=$1 best=""
  for f in "${folders[@]}"; do
    if [[ $path == "$f/"* && ${#f} -gt ${#best} ]]; then best=$f; fi
  done
  printf '%s' "$best"
}

checked=0
for f in "${folders[@]}"; do
  for file in "$src/$f"/*.hpp "$src/$f"/*.cpp; do
    [ -e "$file" ] || continue
    while IFS= read -r include; do
      target=$(owner "$include")
      [ -n "$target" ] || continue
      checked=$((checked + 1))
      if [ "$target" != "$f" ] && [[ ${reach[$f]} != *" $target "* ]]; then
        echo "${file#"$src"/}: includes \"$include\" from $target, which $f does not link"
        status=1
      fi
    done < <(sed -n 's/^[[:space:]]*#include "\([^"]*\)".*/\1/p' "$file")
  done
done
[ $status -eq 0 ] && echo "layering: ${#folders[@]} libraries, $checked project includes, no upward include, no cycle"
exit $status
