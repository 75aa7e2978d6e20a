"""Real fringe-server processes for the Python client's tests: on loopback,
on ephemeral ports, each stopped (SIGTERM, then SIGKILL) when its scope ends.

FRINGE_BIN: the folder of fringe-server and fringe (default build/bin);
FRINGE_EXAMPLES: the scene examples (default examples/);
FRINGE_ARTIFACTS: where the example scripts write their PNGs."""
import os
import pathlib
import signal
import subprocess
import time

import pytest

import fringe

ROOT = pathlib.Path(__file__).resolve().parents[3]
BIN = pathlib.Path(os.environ.get("FRINGE_BIN", ROOT / "build" / "bin"))
EXAMPLES = pathlib.Path(os.environ.get("FRINGE_EXAMPLES", ROOT / "examples"))


class Server:
    """One fringe-server on 127.0.0.1:0 with `flags`; .address, .log()."""

    def __init__(self, folder, *flags):
        folder.mkdir(parents=True, exist_ok=True)
        self.folder = folder
        port_file = folder / "port"
        self._log = folder / "server.log"
        with open(self._log, "wb") as log:
            self.process = subprocess.Popen(
                [str(BIN / "fringe-server"), "--listen", "127.0.0.1:0", "--port-file",
                 str(port_file), "--cache-dir", str(folder / "cache"), *flags],
                stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 60  # a sanitizer build starts slowly
        while not (port_file.exists() and port_file.read_text().strip()):
            if self.process.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError("fringe-server did not start: " + self.log())
            time.sleep(0.05)
        self.address = "127.0.0.1:" + port_file.read_text().strip()

    def log(self):
        return self._log.read_text(errors="replace")

    def stop(self):
        """Drains and stops it (SIGTERM; SIGKILL after 30 s): its exit status,
        0 for a clean stop (a sanitizer's report at exit makes it fail)."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
                return "killed after 30 s"
        return self.process.returncode


@pytest.fixture(scope="session")
def start_server(tmp_path_factory):
    """A factory: start_server(*flags) -> a Server, stopped at the session's end."""
    started = []

    def start(*flags):
        server = Server(tmp_path_factory.mktemp("server"), *flags)
        started.append(server)
        return server

    yield start
    unclean = [(server, server.stop()) for server in started]
    unclean = [(server, rc) for server, rc in unclean if rc != 0]
    assert not unclean, "\n".join("fringe-server %s exited %s:\n%s" % (
        server.address, rc, server.log()[-4000:]) for server, rc in unclean)


@pytest.fixture(scope="session")
def server(start_server):
    return start_server()


@pytest.fixture
def client(server):
    with fringe.Client(server.address) as c:
        yield c


@pytest.fixture(scope="session")
def examples():
    return EXAMPLES


@pytest.fixture(scope="session")
def cli(server):
    """run(*args) -> CompletedProcess of the C++ client against the server."""

    def run(*args, check=True):
        return subprocess.run([str(BIN / "fringe"), "--server", server.address, *map(str, args)],
                              capture_output=True, text=True, check=check, timeout=300)

    return run
