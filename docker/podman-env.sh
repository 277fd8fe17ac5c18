# Sourced by docker/test-container.sh and docker/k8s/test-podman-play.sh: podman with the OCI
# runtime of this machine (runc: crun cannot set rlimits here; SSS_PODMAN_RUNTIME overrides it)
# and the container rlimits it can set. podman's default rlimits for containers (nofile 1048576)
# exceed this machine's hard limits and the OCI runtime cannot raise them: ask for what the host
# allows (nproc capped at podman's own default, which is what it can set here). $limits is for
# podman run and build; `podman kube play` has no --ulimit and reads them from a
# containers.conf instead (podman_containers_conf writes one).
runtime="${SSS_PODMAN_RUNTIME:-runc}"
podman() { command podman --runtime "$runtime" "$@"; }
cap() { local v="$1" max="$2"; if [ "$v" = unlimited ] || [ "$v" -gt "$max" ]; then echo "$max"; else echo "$v"; fi; }
nofile="$(cap "$(ulimit -Hn)" 1048576)"
nproc="$(cap "$(ulimit -Hu)" 32768)"
limits=(--ulimit "nofile=$nofile:$nofile" --ulimit "nproc=$nproc:$nproc")
podman_containers_conf() {  # podman_containers_conf FILE
  printf '[containers]\ndefault_ulimits = ["nofile=%s:%s", "nproc=%s:%s"]\n' "$nofile" "$nofile" "$nproc" "$nproc" > "$1"
}
