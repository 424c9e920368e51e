apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: satrack
  labels:
    app.kubernetes.io/name: satrack
    app.kubernetes.io/component: api
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: satrack
      app.kubernetes.io/component: api
