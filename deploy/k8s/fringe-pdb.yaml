apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: fringe-server
spec:
  minAvailable: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: fringe-server
