# Example autoscaler: CPU is the honest signal (each session costs simulation time at a fixed
# rate). A custom-metrics adapter could scale on stride_sessions from /metrics instead.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: stride
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: stride
  minReplicas: 2
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 60}
  behavior:
    scaleDown:
      # Scaling down closes sessions (clients reconnect elsewhere): do it slowly.
      stabilizationWindowSeconds: 300
      policies:
        - {type: Pods, value: 1, periodSeconds: 120}
