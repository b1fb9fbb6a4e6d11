"""``flexsim`` command lines run as processes of their own, forked from one that has already imported what a run
has imported when it locks its output folder (PRELOAD): for the tests that signal whole runs (test_interrupts,
test_robustness), without Python's start-up and about 1 s of CPU of imports in each. conftest's session fixture
``fork_server`` starts one server per test process (``python -c _SERVER``, this file loaded by path);
``ForkServer.run`` asks it for a run and returns a handle like subprocess.Popen's (pid, poll, wait, send_signal,
communicate, returncode).

Why a forked run behaves as ``flexsim ARGS`` (the console script) started afresh, where the tests look:
- The server is started as the tests start ``python -m flexsim.cli`` (the test process's interpreter, environment
  and working folder), sets OPENBLAS_NUM_THREADS / OMP_NUM_THREADS / MKL_NUM_THREADS to 1 where unset before numpy
  is imported (as the CLI does: so OpenBLAS starts no threads), imports PRELOAD and calls nothing of flexsim. It
  forks only while it has one thread (/proc/self/task, which counts native threads too: a fork of a process with
  other threads would copy their locks held), else the run is refused. No matplotlib, rerun or Dask is imported
  (a flutter run imports none of them; its figures are drawn by the figure process it spawns afresh).
- A child: its own pid (the one the tests signal) and exit status as the kernel reports it (a signal's default
  action: -N, as subprocess reports), standard input /dev/null, output and errors to files, the working folder
  asked for; signal dispositions as a fresh interpreter started with SIGINT at its default (as the tests start
  theirs): SIGINT Python's default handler, SIGCHLD and SIGTERM default, Python's own SIGPIPE/SIGXFSZ settings kept.
  Then ``sys.exit(flexsim.cli.main())`` with ``sys.argv`` set, at the top level of the server's program as in
  the console script, so the process ends through the interpreter's normal exit (atexit, threads, flushing).
- What differs: no start-up and no imports before the CLI installs its handlers (a phase the tests interrupt in
  fresh processes), the parent (the server; a run's own children are its), and the hash seed (the server's, shared
  by its children; no result of flexsim depends on it). After the lock a run imports, builds and writes as a fresh
  one does (PRELOAD gives the very modules a fresh flutter run has imported at its lock: 732, the same set,
  measured when this was written; a module missing from it would only be imported after the fork).

Not multiprocessing's forkserver: its children run multiprocessing's bootstrap (which may import the parent's main
module again) and end with os._exit, without atexit handlers or the interpreter's exit.
"""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import subprocess
import sys
from pathlib import Path

# what a `flexsim run` process has imported when it locks its output folder (the CLI, the runner, scenario loading
# with the schemas and their structure models, numpy, scipy.linalg, CasADi, pydantic); see the module docstring
PRELOAD = ("flexsim.cli", "flexsim.allocator", "flexsim.scenario.runner", "flexsim.scenario.loading", "flexsim.study")


def _threads() -> int:
    return len(os.listdir("/proc/self/task"))


def serve(address: str) -> None:
    """The server's loop (it ends when its standard input closes: the test process has gone); returns only in a
    forked child, set up as described in the module docstring."""
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    import importlib

    for name in PRELOAD:
        importlib.import_module(name)
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(address)
    listener.listen(16)
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    signal.set_wakeup_fd(wake_w)
    signal.signal(signal.SIGCHLD, lambda *_: None)  # wakes the select below through the wake-up pipe
    runs: dict[int, socket.socket] = {}  # pid -> the connection its exit status goes to
    sys.stdout.write(f"ready {sys.modules['flexsim'].__file__}\n")
    sys.stdout.flush()
    while True:
        ready = select.select([listener, wake_r, sys.stdin], [], [])[0]
        if sys.stdin in ready and not os.read(sys.stdin.fileno(), 1):
            os._exit(0)  # the test process closed its end (or ended): nothing more to run
        if wake_r in ready:
            os.read(wake_r, 4096)
        if listener in ready:
            conn = listener.accept()[0]
            data = b""
            while not data.endswith(b"\n"):
                chunk = conn.recv(65536)
                if not chunk:
                    break
                data += chunk
            if not data.endswith(b"\n"):
                conn.close()
            elif _threads() != 1:
                conn.sendall(f"error: the server has {_threads()} threads\n".encode())
                conn.close()
            else:
                request = json.loads(data)
                pid = os.fork()
                if pid == 0:
                    for s in [listener, conn, *runs.values()]:
                        s.close()
                    signal.set_wakeup_fd(-1)
                    os.close(wake_r)
                    os.close(wake_w)
                    _become_a_run(request)
                    return None
                runs[pid] = conn
                conn.sendall(f"{pid}\n".encode())
        while runs:  # reap every child that has ended and report its exit status
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                break
            if pid == 0:
                break
            conn = runs.pop(pid, None)
            if conn is not None:
                try:
                    conn.sendall(f"{os.waitstatus_to_exitcode(status)}\n".encode())
                except OSError:
                    pass
                conn.close()


def _become_a_run(request: dict) -> None:
    """In the forked child: the dispositions, files, folder and arguments of a fresh ``flexsim`` process."""
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    for fd, path, flags in ((0, os.devnull, os.O_RDONLY), (1, request["stdout"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
                            (2, request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC)):
        f = os.open(path, flags, 0o644)
        os.dup2(f, fd)
        os.close(f)
    os.chdir(request["cwd"])
    sys.argv = request["argv"]


class ForkedRun:
    """A run forked by the server: what the tests use of subprocess.Popen. ``communicate`` returns the run's
    standard output and errors (text) once it has ended."""

    def __init__(self, address: str, argv: list[str], stdout: Path, stderr: Path, cwd: Path):
        self.args, self.returncode, self._files = argv, None, (Path(stdout), Path(stderr))
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._sock.connect(address)
        self._sock.sendall((json.dumps({"argv": argv, "stdout": str(stdout), "stderr": str(stderr),
                                        "cwd": str(cwd)}) + "\n").encode())
        self._lines = self._sock.makefile("r")
        first = self._lines.readline()
        if not first.strip().lstrip("-").isdigit():
            raise RuntimeError(f"the fork server did not start {argv}: {first.strip() or 'no answer'}")
        self.pid = int(first)

    def _status(self, timeout: float | None) -> None:
        if self.returncode is None and select.select([self._sock], [], [], timeout)[0]:
            line = self._lines.readline()
            if not line:
                raise RuntimeError(f"the fork server went away during {self.args}")
            self.returncode = int(line)
            self._lines.close()
            self._sock.close()

    def poll(self) -> int | None:
        self._status(0)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        self._status(timeout)
        if self.returncode is None:
            raise subprocess.TimeoutExpired(self.args, timeout)
        return self.returncode

    def send_signal(self, sig: int) -> None:
        """As Popen.send_signal: nothing if the process has exited (here: ended and not yet reaped by the server,
        a zombie, or reaped), else the signal."""
        if self.poll() is not None:
            return
        try:
            state = Path(f"/proc/{self.pid}/stat").read_text().rpartition(")")[2].split()[0]
        except OSError:
            state = "gone"
        if state in ("Z", "gone"):
            self.wait(30)
            return
        try:
            os.kill(self.pid, sig)
        except ProcessLookupError:
            self.wait(30)

    def communicate(self, timeout: float | None = None) -> tuple[str, str]:
        self.wait(timeout)
        return tuple(p.read_text(errors="replace") for p in self._files)


class ForkServer:
    """The server process (started at once; ``close`` ends it)."""

    def __init__(self, folder: Path):
        self.address = str(folder / "fork.sock")
        # `python -c`, as `python -m flexsim.cli` has the working folder first on its path; this file loaded by path
        self._proc = subprocess.Popen([sys.executable, "-c", _SERVER, str(Path(__file__)), self.address],
                                      stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        import flexsim

        answer = self._proc.stdout.readline().split()
        if answer != ["ready", flexsim.__file__]:  # and the same flexsim as this process's
            raise RuntimeError(f"the fork server did not start: {answer} (exit status {self._proc.poll()})")

    def run(self, args: list[str], stdout: Path, stderr: Path, cwd: Path | None = None) -> ForkedRun:
        """``flexsim ARGS`` as a forked process; its output and errors written to ``stdout`` and ``stderr``."""
        return ForkedRun(self.address, ["flexsim", *args], stdout, stderr, Path.cwd() if cwd is None else cwd)

    def close(self) -> None:
        self._proc.stdin.close()
        try:
            self._proc.wait(10)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()


# the server's program (`python -c _SERVER FILE ADDRESS`): the loop, and in a forked child what the console script
# `flexsim` runs (its module is flexsim.cli, its line ``sys.exit(main())``)
_SERVER = """import importlib.util, sys
spec = importlib.util.spec_from_file_location("fork_server", sys.argv[1])
server = importlib.util.module_from_spec(spec)
spec.loader.exec_module(server)
server.serve(sys.argv[2])  # returns only in a forked child, set up as a fresh `flexsim` process
del spec, server
from flexsim.cli import main
sys.exit(main())
"""
