# Fringe on an existing cluster: `kubectl apply -k deploy/k8s` (or render
# with `kubectl kustomize deploy/k8s`). Several fringe-server replicas behind
# a headless Service (clients balance themselves: fringe --server takes the
# pods' addresses, gRPC round-robin over the DNS records), sharing one Redis
# (its own StatefulSet) as the WDF cache tier. The bearer tokens come from a
# Secret the lab creates:
#   kubectl -n fringe create secret generic fringe-tokens --from-file=tokens=./tokens
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: fringe
commonLabels:
  app.kubernetes.io/part-of: fringe
resources:
  - namespace.yaml
  - fringe-deployment.yaml
  - fringe-service.yaml
  - redis-statefulset.yaml
  - redis-service.yaml
  - fringe-pdb.yaml
configMapGenerator:
  - name: fringe-config
    literals:
      - FRINGE_CACHE_BYTES=4294967296
      - FRINGE_MAX_CONCURRENT_RENDERS=4
      - FRINGE_CACHE_REDIS=redis://fringe-redis-0.fringe-redis:6379
      - FRINGE_CACHE_REDIS_TTL_SECONDS=604800
      - FRINGE_MAX_CONNECTION_AGE_SECONDS=300
  - name: fringe-redis-config
    files:
      - redis.conf
images:
  - name: fringe-server
    newName: registry.lab.example/fringe-server
    newTag: 0.1.0
