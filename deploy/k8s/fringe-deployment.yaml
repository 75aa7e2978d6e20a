apiVersion: apps/v1
kind: Deployment
metadata:
  name: fringe-server
  labels:
    app.kubernetes.io/name: fringe-server
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: fringe-server
  strategy:
    rollingUpdate:
      maxUnavailable: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: fringe-server
    spec:
      terminationGracePeriodSeconds: 45  # the server drains for up to 30 s
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532
        fsGroup: 65532
      containers:
        - name: fringe-server
          image: fringe-server
          args:
            - --listen=0.0.0.0:50051
            - --http-listen=0.0.0.0:8080
            - --auth-token-file=/etc/fringe/tokens
            - --cache-dir=/var/cache/fringe
            - --cache-bytes=$(FRINGE_CACHE_BYTES)
            - --max-concurrent-renders=$(FRINGE_MAX_CONCURRENT_RENDERS)
            - --cache-redis=$(FRINGE_CACHE_REDIS)
            - --cache-redis-ttl-seconds=$(FRINGE_CACHE_REDIS_TTL_SECONDS)
            - --max-connection-age-seconds=$(FRINGE_MAX_CONNECTION_AGE_SECONDS)
          envFrom:
            - configMapRef:
                name: fringe-config
          ports:
            - name: grpc
              containerPort: 50051
            - name: http
              containerPort: 8080
          readinessProbe:
            grpc:
              port: 50051
              service: fringe.v1.Renderer
            periodSeconds: 5
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            initialDelaySeconds: 10
            periodSeconds: 10
          resources:
            requests:
              cpu: "2"
              memory: 4Gi
            limits:
              cpu: "4"
              memory: 8Gi
          volumeMounts:
            - name: tokens
              mountPath: /etc/fringe
              readOnly: true
            - name: cache
              mountPath: /var/cache/fringe
      volumes:
        - name: tokens
          secret:
            secretName: fringe-tokens
        - name: cache
          emptyDir:
            sizeLimit: 20Gi
