# ingress-nginx. A WebSocket session lives on one pod: /ws is sticky by cookie, so a browser
# that reconnects (the client does, with backoff, and restores its view) returns to the same pod
# while it is up. /api/render and the static files are stateless and balanced per request.
#
# TLS terminates here (spec.tls, the Secret sss-tls: kubectl create secret tls sss-tls
# --cert=fullchain.pem --key=privkey.pem, or cert-manager): browsers get HTTPS and WSS, which
# WebCodecs (the video stream) needs on a remote page, and nginx speaks plain HTTP to the pods.
# For TLS all the way to sssd instead, see docs/video.md and the comments in deployment.yaml
# (then add nginx.ingress.kubernetes.io/backend-protocol: HTTPS to both Ingresses).
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: sssd-ws
  annotations:
    nginx.ingress.kubernetes.io/affinity: cookie
    nginx.ingress.kubernetes.io/affinity-mode: persistent
    nginx.ingress.kubernetes.io/session-cookie-name: sss-route
    nginx.ingress.kubernetes.io/session-cookie-path: /ws
    nginx.ingress.kubernetes.io/session-cookie-samesite: Lax
    nginx.ingress.kubernetes.io/session-cookie-max-age: "3600"
    # WebSockets are long-lived; sssd itself pings idle connections (every 15 s).
    nginx.ingress.kubernetes.io/proxy-read-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-body-size: 64k
spec:
  ingressClassName: nginx
  tls:
    - hosts: [sss.example.com]
      secretName: sss-tls
  rules:
    - host: sss.example.com
      http:
        paths:
          - path: /ws
            pathType: Exact
            backend:
              service: {name: sssd-ws, port: {name: http}}
---
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: sssd-http
  annotations:
    # sssd answers 413 above 64 KiB itself; nginx refuses earlier.
    nginx.ingress.kubernetes.io/proxy-body-size: 64k
    # A render waits its turn behind the sessions (503 + Retry-After when the queue is full).
    nginx.ingress.kubernetes.io/proxy-read-timeout: "60"
    # 503 from a full pod: try the next one.
    nginx.ingress.kubernetes.io/proxy-next-upstream: "error timeout http_503"
    nginx.ingress.kubernetes.io/proxy-next-upstream-tries: "3"
spec:
  ingressClassName: nginx
  tls:
    - hosts: [sss.example.com]
      secretName: sss-tls
  rules:
    - host: sss.example.com
      http:
        paths:
          - path: /api/render
            pathType: Exact
            backend:
              service: {name: sssd-http, port: {name: http}}
          - path: /
            pathType: Prefix
            backend:
              service: {name: sssd-http, port: {name: http}}
---
# Model uploads (POST /api/models, docs/models.md): a body up to sssd's --max-model-bytes
# (64 MiB), buffered by nginx so a 503 (this pod is importing another model) is retried on the
# next pod; every pod writes the same ReadWriteMany library.
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: sssd-models
  annotations:
    nginx.ingress.kubernetes.io/proxy-body-size: 64m
    nginx.ingress.kubernetes.io/proxy-request-buffering: "on"
    nginx.ingress.kubernetes.io/proxy-read-timeout: "120"
    nginx.ingress.kubernetes.io/proxy-next-upstream: "error timeout http_503"
    nginx.ingress.kubernetes.io/proxy-next-upstream-tries: "3"
spec:
  ingressClassName: nginx
  rules:
    - host: sss.example.com
      http:
        paths:
          - path: /api/models
            pathType: Prefix
            backend:
              service: {name: sssd-http, port: {name: http}}
