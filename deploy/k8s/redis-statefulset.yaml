# The shared WDF cache tier: one Redis, an LRU bounded in memory, no
# persistence needed (every entry can be recomputed).
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: fringe-redis
  labels:
    app.kubernetes.io/name: fringe-redis
spec:
  serviceName: fringe-redis
  replicas: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: fringe-redis
  template:
    metadata:
      labels:
        app.kubernetes.io/name: fringe-redis
    spec:
      containers:
        - name: redis
          image: redis:7.0
          args: ["/etc/redis/redis.conf"]
          ports:
            - name: redis
              containerPort: 6379
          readinessProbe:
            exec:
              command: ["redis-cli", "ping"]
            periodSeconds: 5
          resources:
            requests:
              cpu: 500m
              memory: 4Gi
            limits:
              cpu: "1"
              memory: 5Gi
          volumeMounts:
            - name: config
              mountPath: /etc/redis
            - name: data
              mountPath: /data
      volumes:
        - name: config
          configMap:
            name: fringe-redis-config
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 1Gi
