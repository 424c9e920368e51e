# CPU-bound and stateless: add replicas when average CPU use passes 70 % of the
# 250m request.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: satrack
  labels:
    app.kubernetes.io/name: satrack
    app.kubernetes.io/component: api
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: satrack
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 0
      policies:
        - type: Percent
          value: 100
          periodSeconds: 30
    scaleDown:
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 60
