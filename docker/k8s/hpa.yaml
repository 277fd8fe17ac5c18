# Scale on CPU: on lavapipe the renderer is CPU-bound, so CPU utilisation tracks frame demand
# (sessions x their frame rate + HTTP renders). Scale-down is slow because removing a pod closes
# its sessions (they reconnect to another pod). For GPU pods, scale on sessions instead: the
# sssd_sessions gauge of /metrics through a metrics adapter (docker/README.md).
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: sssd
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: sssd}
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 30
      policies: [{type: Pods, value: 2, periodSeconds: 60}]
    scaleDown:
      stabilizationWindowSeconds: 600
      policies: [{type: Pods, value: 1, periodSeconds: 300}]
