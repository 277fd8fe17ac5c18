# Two Services over the same pods, so that the Ingress controller builds two upstreams: one
# with cookie affinity for the WebSocket sessions (/ws) and one balanced plainly for the
# stateless routes (/api/render, the web client, /healthz). ingress-nginx keeps affinity per
# upstream, so sharing one Service would make /api/render sticky too.
apiVersion: v1
kind: Service
metadata:
  name: sssd-ws
  labels: {app.kubernetes.io/name: sssd}
spec:
  type: ClusterIP
  selector: {app.kubernetes.io/name: sssd}
  ports:
    - {name: http, port: 80, targetPort: http, protocol: TCP}
---
apiVersion: v1
kind: Service
metadata:
  name: sssd-http
  labels: {app.kubernetes.io/name: sssd}
spec:
  type: ClusterIP
  selector: {app.kubernetes.io/name: sssd}
  ports:
    - {name: http, port: 80, targetPort: http, protocol: TCP}
