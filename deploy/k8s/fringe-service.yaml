# Headless: DNS returns every ready pod, and the client balances over them
# (fringe --server fringe-server.fringe.svc:50051 resolves to all replicas).
apiVersion: v1
kind: Service
metadata:
  name: fringe-server
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: fringe-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
    - name: http
      port: 8080
      targetPort: http
