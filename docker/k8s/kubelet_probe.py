#!/usr/bin/env python3
"""Runs a Deployment's httpGet probes against a pod that `podman kube play` started, as the
kubelet would (podman 4.3 runs none of them itself: see podman_play.py), from the host through
the pod's published port.

    python3 docker/k8s/kubelet_probe.py probes.json HOST_PORT startupProbe readinessProbe ...

For each probe, in the order given: after initialDelaySeconds, one HTTP GET of its path every
periodSeconds with its timeoutSeconds; a 2xx or 3xx answer is a success (the kubelet's rule). It
passes after successThreshold successes in a row and fails after failureThreshold failures in a
row, so a startupProbe of period 2 and threshold 30 gives the pod 60 s to come up. Exit 0 when
every probe passed, 1 (naming the probe and its last answer) when one failed.
"""
import json
import sys
import time
import urllib.error
import urllib.request


def attempt(url, timeout):
    try:
        with urllib.request.urlopen(url, timeout=timeout) as r:
            return 200 <= r.status < 400, f"HTTP {r.status}"
    except urllib.error.HTTPError as e:
        return False, f"HTTP {e.code}"
    except (urllib.error.URLError, OSError) as e:
        return False, str(getattr(e, "reason", e))


def run(kind, probe, host_port):
    url = f"http://127.0.0.1:{host_port}{probe['path']}"
    start = time.monotonic()
    time.sleep(probe["initialDelaySeconds"])
    successes = failures = tries = 0
    while True:
        tries += 1
        ok, answer = attempt(url, probe["timeoutSeconds"])
        successes, failures = (successes + 1, 0) if ok else (0, failures + 1)
        if successes >= probe["successThreshold"]:
            print(f"kubelet_probe: {kind} GET {probe['path']}: {answer} after {tries} "
                  f"tries, {time.monotonic() - start:.1f} s")
            return True
        if failures >= probe["failureThreshold"]:
            print(f"kubelet_probe: {kind} GET {url} failed {failures} times in a row "
                  f"(period {probe['periodSeconds']} s); last: {answer}", file=sys.stderr)
            return False
        time.sleep(probe["periodSeconds"])


def main(argv):
    if len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        probes = json.load(f)["probes"]
    host_port = int(argv[2])
    for kind in argv[3:]:
        if kind not in probes:
            print(f"kubelet_probe: no {kind} in {argv[1]}", file=sys.stderr)
            return 2
        if not run(kind, probes[kind], host_port):
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
