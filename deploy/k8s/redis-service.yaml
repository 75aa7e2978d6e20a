apiVersion: v1
kind: Service
metadata:
  name: fringe-redis
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: fringe-redis
  ports:
    - name: redis
      port: 6379
      targetPort: redis
