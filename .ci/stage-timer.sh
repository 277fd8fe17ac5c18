# Sourced by .ci/run and .ci/test: `stage NAME COMMAND...` runs COMMAND, prints how long it took
# and records it; `stage_summary TITLE` prints every recorded stage and the total (also when a
# stage failed: the caller runs it from an EXIT trap). Wall-clock seconds, from bash's SECONDS.
stage_names=()
stage_seconds=()
stage_results=()
stage_started=$SECONDS
stage_prefix="${stage_prefix:-[ci]}"

stage_fmt() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }

stage() {
  local name="$1" start=$SECONDS rc=0
  shift
  echo "$stage_prefix ---- $name: $*"
  "$@" || rc=$?
  local took=$((SECONDS - start))
  stage_names+=("$name")
  stage_seconds+=("$took")
  if [ "$rc" -eq 0 ]; then stage_results+=("ok"); else stage_results+=("FAILED (exit $rc)"); fi
  echo "$stage_prefix ---- $name: ${stage_results[-1]} in $(stage_fmt "$took")"
  return "$rc"
}

stage_summary() {
  local i
  echo "$stage_prefix ==== $1"
  for i in "${!stage_names[@]}"; do
    printf '%s   %-28s %8s  %s\n' "$stage_prefix" "${stage_names[$i]}" "$(stage_fmt "${stage_seconds[$i]}")" "${stage_results[$i]}"
  done
  printf '%s   %-28s %8s\n' "$stage_prefix" "total" "$(stage_fmt $((SECONDS - stage_started)))"
}
