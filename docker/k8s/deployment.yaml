# sssd on Kubernetes: one renderer per pod (lavapipe on the pod's CPUs, or a GPU: see
# docker/README.md). Build and push the image with the assets baked in, e.g.
#   docker build -f docker/Dockerfile --build-arg ASSETS=.assets -t registry.example.com/sss/sssd:0.1.0 .
# and set `image:` below (or use the commented volume for assets mounted at run time).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: sssd
  labels: {app.kubernetes.io/name: sssd, app.kubernetes.io/component: renderer}
spec:
  replicas: 2
  revisionHistoryLimit: 5
  selector:
    matchLabels: {app.kubernetes.io/name: sssd}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxSurge: 1, maxUnavailable: 0}
  template:
    metadata:
      labels: {app.kubernetes.io/name: sssd, app.kubernetes.io/component: renderer}
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # preStop (5 s, so the endpoint leaves the Service and Ingress first) + sssd's own drain
      # after SIGTERM (it closes sessions with 1001 and finishes HTTP renders, at most 10 s)
      # + 5 s slack. Beyond this the kubelet sends SIGKILL.
      terminationGracePeriodSeconds: 20
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: sssd
          image: registry.example.com/sss/sssd:0.1.0
          imagePullPolicy: IfNotPresent
          # The image's entrypoint already binds 0.0.0.0:8080 with the web client; these are
          # appended. 4 sessions share ~4 frames/s on 2 lavapipe cores (docker/README.md).
          # Thread counts follow the CPU limit, not the node's cores (which is what the
          # process would see otherwise).
          # Model uploads are on (--allow-uploads, docs/models.md): every pod reads and writes
          # the library on the ReadWriteMany claim sss-models (models-pvc.yaml), so a model
          # uploaded through one pod renders on all. Because uploads are on, the API needs the
          # token of the Secret sss-token:
          #   kubectl create secret generic sss-token --from-literal=token="$(openssl rand -hex 24)"
          args: ["--max-sessions", "4", "--http-queue", "8", "--encode-threads", "2",
                 "--log-level", "info", "--allow-uploads"]
          # TLS at sssd (instead of at the Ingress, ingress.yaml): append
          #   "--tls-cert", "/tls/tls.crt", "--tls-key", "/tls/tls.key"
          # mount the Secret below, and give the three probes `scheme: HTTPS`.
          ports:
            - {name: http, containerPort: 8080, protocol: TCP}
          env:
            - {name: SSS_ASSET_DIR, value: /assets}
            # Mesa's shader cache goes to a writable emptyDir (the root file system is read-only).
            - {name: XDG_CACHE_HOME, value: /tmp/cache}
            # lavapipe renders with one thread per CPU it sees (all of the node's); match the limit.
            - {name: LP_NUM_THREADS, value: "2"}
            - name: SSS_TOKEN
              valueFrom: {secretKeyRef: {name: sss-token, key: token}}
          resources:
            # ~150 MB resident after renders at up to 1280x720 (measured); frames up to
            # --max-resolution 1920x1080 and 4 sessions' buffers fit well inside 1 GiB.
            requests: {cpu: "2", memory: 384Mi}
            limits: {cpu: "2", memory: 1Gi}
          startupProbe:  # renderer start-up: device, assets, pipelines (a few s on lavapipe)
            httpGet: {path: /healthz, port: http}
            periodSeconds: 2
            timeoutSeconds: 2
            failureThreshold: 30
          readinessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          lifecycle:
            preStop:
              exec: {command: ["sleep", "5"]}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
            # The model library (the image's --models /data/models), shared by every pod.
            - {name: models, mountPath: /data/models}
            # Assets mounted at run time instead of baked (image built without ASSETS):
            # - {name: assets, mountPath: /assets, readOnly: true}
            # TLS at sssd: - {name: tls, mountPath: /tls, readOnly: true}
      volumes:
        - name: tmp
          emptyDir: {sizeLimit: 256Mi}
        - name: models
          persistentVolumeClaim: {claimName: sss-models}
        # - name: assets
        #   persistentVolumeClaim: {claimName: sss-assets, readOnly: true}   # holds LeePerrySmith/
        # TLS at sssd: - {name: tls, secret: {secretName: sss-tls}}   # tls.crt, tls.key
---
# Voluntary disruptions (node drains) take one pod at a time: its sessions reconnect elsewhere.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: sssd
spec:
  maxUnavailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: sssd}
