#!/usr/bin/python3
"""The deployment files, checked offline (no cluster, no container build).

- deploy/k8s: `kubectl kustomize` renders it; the essentials hold: several
  fringe-server replicas with a gRPC readiness probe on the health service,
  resource limits, every flag a real fringe-server flag and every $(VAR) in
  its config map; a headless Service selecting the pods; Redis as its own
  StatefulSet behind a headless Service, at the address the servers use.
- deploy/systemd: `systemd-analyze verify` accepts the unit (pointed at the
  built binary), its flags are real and its variables defined.
- deploy/container/Containerfile: its runtime packages exist in the archive,
  its ports are the manifests' and its flags are real.

Usage: deploy_test.py REPO_ROOT BIN_DIR
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import yaml

root, bin_dir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


server_help = subprocess.run([os.path.join(bin_dir, "fringe-server"), "--help"],
                             capture_output=True, text=True).stdout
known_flags = set(re.findall(r"(--[a-z0-9-]+)", server_help))
check("--cache-redis" in known_flags and "--auth-token-file" in known_flags,
      "fringe-server --help lists its flags")


def flags_known(args, where):
    flags = [a.split("=")[0] for a in args if a.startswith("--")]
    unknown = [f for f in flags if f not in known_flags]
    check(not unknown, f"{where}: every flag is a fringe-server flag {unknown or ''}")
    return flags


# --- Kubernetes ---------------------------------------------------------------
rendered = subprocess.run(["kubectl", "kustomize", os.path.join(root, "deploy/k8s")],
                          capture_output=True, text=True)
check(rendered.returncode == 0, "kubectl kustomize deploy/k8s renders " + rendered.stderr.strip())
docs = [d for d in yaml.safe_load_all(rendered.stdout) if d]
by_kind = {}
for d in docs:
    by_kind.setdefault(d["kind"], {})[d["metadata"]["name"]] = d
    if d["kind"] != "Namespace":
        check(d["metadata"].get("namespace") == "fringe", f"{d['kind']}/{d['metadata']['name']} in namespace fringe")

deploy = by_kind.get("Deployment", {}).get("fringe-server")
check(deploy is not None, "a fringe-server Deployment")
if deploy:
    spec = deploy["spec"]
    check(spec.get("replicas", 1) >= 2, f"several replicas ({spec.get('replicas')})")
    pod = spec["template"]
    labels = pod["metadata"]["labels"]
    check(all(labels.get(k) == v for k, v in spec["selector"]["matchLabels"].items()),
          "the Deployment selects its pods")
    c = pod["spec"]["containers"][0]
    ports = {p["name"]: p["containerPort"] for p in c["ports"]}
    probe = c.get("readinessProbe", {}).get("grpc", {})
    check(probe.get("port") == ports.get("grpc") == 50051, "gRPC readiness probe on the gRPC port")
    check(probe.get("service") == "fringe.v1.Renderer", "the probe asks the Renderer's health")
    limits = c.get("resources", {}).get("limits", {})
    check("cpu" in limits and "memory" in limits, "resource limits set")
    check(c.get("resources", {}).get("requests"), "resource requests set")
    args = c["args"]
    flags_known(args, "Deployment args")
    cms = [e["configMapRef"]["name"] for e in c.get("envFrom", []) if "configMapRef" in e]
    check(len(cms) == 1 and cms[0] in by_kind.get("ConfigMap", {}), "its config map is rendered")
    data = by_kind["ConfigMap"][cms[0]]["data"] if cms and cms[0] in by_kind.get("ConfigMap", {}) else {}
    used = set(re.findall(r"\$\(([A-Z0-9_]+)\)", " ".join(args)))
    check(used and used <= set(data), f"every $(VAR) in args is in the config map {sorted(used - set(data))}")
    token_arg = [a for a in args if a.startswith("--auth-token-file=")]
    mounts = {m["name"]: m["mountPath"] for m in c.get("volumeMounts", [])}
    vols = {v["name"]: v for v in pod["spec"].get("volumes", [])}
    check(token_arg and "tokens" in mounts and token_arg[0].split("=", 1)[1].startswith(mounts["tokens"])
          and "secret" in vols.get("tokens", {}), "bearer tokens mounted from a Secret")
    grace = pod["spec"].get("terminationGracePeriodSeconds", 30)
    check(grace > 30, f"termination grace ({grace} s) outlasts the 30 s drain")
    redis_url = data.get("FRINGE_CACHE_REDIS", "")

svc = by_kind.get("Service", {}).get("fringe-server")
check(svc is not None and svc["spec"].get("clusterIP") == "None", "a headless fringe-server Service")
if svc and deploy:
    check(all(labels.get(k) == v for k, v in svc["spec"]["selector"].items()), "the Service selects the pods")
    check({p["targetPort"] for p in svc["spec"]["ports"]} <= set(ports), "Service ports name container ports")

sts = by_kind.get("StatefulSet", {}).get("fringe-redis")
check(sts is not None, "Redis as its own StatefulSet")
if sts:
    rsvc = by_kind.get("Service", {}).get(sts["spec"]["serviceName"])
    check(rsvc is not None and rsvc["spec"].get("clusterIP") == "None", "Redis behind its headless Service")
    rport = sts["spec"]["template"]["spec"]["containers"][0]["ports"][0]["containerPort"]
    want = f"redis://{sts['metadata']['name']}-0.{sts['spec']['serviceName']}:{rport}"
    check(deploy is not None and redis_url == want, f"the servers' --cache-redis is Redis's address ({redis_url} vs {want})")
    rlimits = sts["spec"]["template"]["spec"]["containers"][0].get("resources", {}).get("limits", {})
    check("memory" in rlimits, "Redis has a memory limit")
    rcm = [v["configMap"]["name"] for v in sts["spec"]["template"]["spec"]["volumes"] if "configMap" in v]
    conf = by_kind.get("ConfigMap", {}).get(rcm[0], {}).get("data", {}).get("redis.conf", "") if rcm else ""
    check("maxmemory-policy allkeys-lru" in conf, "Redis bounded as an LRU by its config map")

pdb = by_kind.get("PodDisruptionBudget", {}).get("fringe-server")
check(pdb is not None and deploy is not None and pdb["spec"]["minAvailable"] < deploy["spec"]["replicas"],
      "a disruption budget below the replica count")

# --- systemd ------------------------------------------------------------------
unit_path = os.path.join(root, "deploy/systemd/fringe-server.service")
unit = open(unit_path).read()
with tempfile.TemporaryDirectory() as d:
    copy = os.path.join(d, "fringe-server.service")
    with open(copy, "w") as f:
        f.write(unit.replace("/usr/local/bin/fringe-server", os.path.join(bin_dir, "fringe-server")))
    if shutil.which("systemd-analyze"):
        v = subprocess.run(["systemd-analyze", "verify", copy], capture_output=True, text=True)
        check(v.returncode == 0, "systemd-analyze verify accepts the unit " + v.stderr.strip())
    else:
        print("note: systemd-analyze not here; the unit's syntax is not verified")
exec_start = re.search(r"^ExecStart=(.*?)(?<!\\)$", unit, re.S | re.M).group(1).replace("\\\n", " ")
flags_known(exec_start.split(), "systemd ExecStart")
defaults = open(os.path.join(root, "deploy/systemd/fringe-server.default")).read()
defined = set(re.findall(r"^([A-Z0-9_]+)=", defaults, re.M))
used = set(re.findall(r"\$\{?([A-Z0-9_]+)\}?", exec_start))
check(used <= defined, f"the unit's variables are in fringe-server.default {sorted(used - defined)}")

# --- Container ----------------------------------------------------------------
cf = open(os.path.join(root, "deploy/container/Containerfile")).read().replace("\\\n", " ")
stages = cf.split("\nFROM ")
runtime = stages[-1]
pkgs = re.search(r"--no-install-recommends\s+(.*?)&&", runtime, re.S).group(1).split()
missing = [p for p in pkgs if subprocess.run(["apt-cache", "show", p], capture_output=True).returncode != 0]
check(not missing, f"the runtime packages exist in Debian's archive {missing or ''}")
exposed = {int(p) for p in re.search(r"^EXPOSE (.*)$", cf, re.M).group(1).split()}
check(deploy is not None and exposed == set(ports.values()), f"EXPOSE {sorted(exposed)} are the manifests' ports")
cmd = re.search(r"^CMD (\[.*?\])", cf, re.M | re.S).group(1)
flags_known(yaml.safe_load(cmd), "Containerfile CMD")
check("USER 65532" in cf, "the container runs unprivileged")

print(f"{len(failures)} check(s) failed" if failures else "all checks passed")
sys.exit(1 if failures else 0)
