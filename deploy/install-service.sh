#!/usr/bin/env bash
# Installs fringe-server as a systemd service on this machine (needs root):
# the built binaries into /usr/local/bin, the unit, /etc/default/fringe-server
# (kept if present) and /etc/fringe for the TLS pair and tokens.
# Usage: deploy/install-service.sh   (after deploy/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
[ "$(id -u)" -eq 0 ] || { echo "install-service: run as root" >&2; exit 1; }
install -m 0755 build/bin/fringe-server build/bin/fringe /usr/local/bin/
install -m 0644 deploy/systemd/fringe-server.service /etc/systemd/system/
[ -f /etc/default/fringe-server ] || install -m 0644 deploy/systemd/fringe-server.default /etc/default/fringe-server
install -d -m 0750 /etc/fringe
install -D -m 0644 README.md /usr/local/share/doc/fringe/README.md
systemctl daemon-reload
echo "install-service: put tls.crt, tls.key and tokens in /etc/fringe, then: systemctl enable --now fringe-server"
