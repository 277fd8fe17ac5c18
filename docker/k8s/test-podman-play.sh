#!/usr/bin/env bash
# docker/k8s/deployment.yaml run for real with `podman kube play` (docker/README.md, "The
# Deployment under podman kube play"); part of docker/test-container.sh, which passes the image
# it built with the assets baked in:
#
#   docker/k8s/test-podman-play.sh IMAGE
#
#   1. docker/k8s/podman_play.py writes a playable copy of the Deployment (this image, a name of
#      this run, replicas 1, the port published on a free 127.0.0.1 port, the liveness probe as
#      an exec of the image's /healthz check) and says what it changed;
#   2. the Secret the Deployment reads (sss-token) is made as a podman secret of this run with a
#      random token, and podman kube play starts the pod;
#   3. the startup and readiness probes run from the host as the kubelet would
#      (docker/k8s/kubelet_probe.py), then the liveness probe with `podman healthcheck run`;
#   4. the pod runs as the manifest says: uid 10001, read-only root, the 1 GiB memory limit;
#   5. the token from the Secret guards the API (401 without it), and docker/container_test.mjs
#      --quick with it: /healthz and a render on the published port;
#   6. podman kube down, and the pod is gone; the secret and the claim's named volume are
#      removed. On failure the pod's log is printed and all of it is torn down the same (trap).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
image="${1:?usage: docker/k8s/test-podman-play.sh IMAGE}"

t_start=$(date +%s)
log() { printf '[kube-play %4ds] %s\n' "$(( $(date +%s) - t_start ))" "$*"; }
die() { printf '[kube-play] FAIL: %s\n' "$*" >&2; exit 1; }
source "$root/docker/podman-env.sh"
py=/usr/bin/python3
"$py" -c 'import yaml' 2>/dev/null || die "no python3 with PyYAML (Debian: python3-yaml)"

work="$(mktemp -d "${TMPDIR:-/tmp}/sss-kube-play.XXXXXX")"
played=""
secrets=()
volumes=()
teardown() {
  local rc=$?
  set +e
  if [ -n "$played" ]; then
    if [ $rc -ne 0 ]; then
      echo "---- logs of $container (last 40 lines) ----" >&2
      podman logs --tail 40 "$container" >&2 2>&1
    fi
    podman kube down "$work/play.yaml" >/dev/null 2>&1
  fi
  for s in "${secrets[@]}"; do podman secret rm "$s" >/dev/null 2>&1; done
  for v in "${volumes[@]}"; do podman volume rm -f "$v" >/dev/null 2>&1; done
  rm -rf "$work"
  exit $rc
}
trap teardown EXIT
trap 'exit 130' INT TERM

podman image exists "$image" || die "no image $image"
# podman kube play has no --ulimit: the rlimits of podman-env.sh go through a containers.conf.
podman_containers_conf "$work/containers.conf"
export CONTAINERS_CONF="$work/containers.conf"
port="$("$py" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
name="sss-kube-test-$$-$(date +%s)"
"$py" docker/k8s/podman_play.py docker/k8s/deployment.yaml --image "$image" --name "$name" \
  --host-port "$port" --out "$work/play.yaml" --probes "$work/probes.json" 2>&1 | sed 's/^/  /'
read -r pod container < <("$py" -c 'import json, sys; p = json.load(open(sys.argv[1])); print(p["pod"], p["container"])' "$work/probes.json")

# The Secrets: podman reads a secretKeyRef from a podman secret holding a JSON object of
# base64 values (what `kubectl create secret generic` would hold). The value of SSS_TOKEN is
# kept for the API calls below.
token=""
while read -r secret file env_token; do
  podman secret create "$secret" "$file" >/dev/null || die "podman secret create $secret failed"
  secrets+=("$secret")
  [ -n "$env_token" ] && token="$(cat "$env_token")"
done < <("$py" - "$work" <<'PY'
import base64, json, os, secrets, sys
work = sys.argv[1]
facts = json.load(open(os.path.join(work, "probes.json")))
for name, keys in facts["secrets"].items():
    values = {key: secrets.token_hex(24) for key in keys}
    path = os.path.join(work, f"secret-{name}.json")
    with open(os.open(path, os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:
        json.dump({k: base64.b64encode(v.encode()).decode() for k, v in values.items()}, f)
    token_file = ""
    for key, env in keys.items():
        if env == "SSS_TOKEN":
            token_file = os.path.join(work, "token")
            with open(os.open(token_file, os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:
                f.write(values[key])
    print(name, path, token_file)
PY
)
[ -n "$token" ] || die "the Deployment reads no SSS_TOKEN from a Secret (its --allow-uploads needs one)"
mapfile -t volumes < <("$py" -c 'import json, sys; print("\n".join(json.load(open(sys.argv[1]))["volumes"]))' "$work/probes.json")

log "podman kube play (Deployment as $name, published on 127.0.0.1:$port)"
played=1
# podman logs that it cannot reach systemd for the liveness probe's timer (there is no systemd
# here); the probe is run by hand below.
timeout 300 podman kube play "$work/play.yaml" > "$work/play.log" 2>&1 \
  || { cat "$work/play.log" >&2; die "podman kube play failed"; }
[ "$(podman pod inspect --format '{{.State}}' "$pod")" = "Running" ] || die "pod $pod is not running"

timeout 120 "$py" docker/k8s/kubelet_probe.py "$work/probes.json" "$port" startupProbe readinessProbe \
  || die "the Deployment's startup or readiness probe fails against the pod"
podman healthcheck run "$container" || die "the Deployment's livenessProbe (podman healthcheck run) fails in $container"
log "probes pass: startup and readiness (from the host, as the kubelet), liveness (podman healthcheck run)"

[ "$(podman exec "$container" /usr/bin/id -u)" = "10001" ] || die "$container does not run as uid 10001"
[ "$(podman inspect --format '{{.HostConfig.ReadonlyRootfs}}' "$container")" = "true" ] \
  || die "the root file system of $container is not read-only"
[ "$(podman inspect --format '{{.HostConfig.Memory}}' "$container")" = "$((1024 * 1024 * 1024))" ] \
  || die "the memory limit of $container is not the manifest's 1Gi"
log "runs as uid 10001 with a read-only root and a 1 GiB memory limit"

status="$(curl -s -o /dev/null -w '%{http_code}' -X POST -H 'content-type: application/json' -d '{}' \
  "http://127.0.0.1:$port/api/render")"
[ "$status" = "401" ] || die "POST /api/render without the Secret's token answered $status, not 401"
log "the API needs the token of the Secret (401 without it)"
SSS_TOKEN="$token" timeout 120 node docker/container_test.mjs "http://127.0.0.1:$port/" --quick \
  || die "health and render on the pod's port failed"

podman kube down "$work/play.yaml" > /dev/null 2> "$work/down.log" || { cat "$work/down.log" >&2; die "podman kube down failed"; }
played=""
! podman pod exists "$pod" || die "pod $pod is still there after podman kube down"
log "PASS: the Deployment's pod started, passed its probes, answered /healthz and a render, and was torn down"
