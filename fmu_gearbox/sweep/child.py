"""One sweep run in a process of its own: ``python -m fmu_gearbox.sweep.child JOB.json RESULT.json``.

pythonfmu 0.7 corrupts the heap when many gearbox FMU instances live and die in one process
(tests/cosim/conftest.py); one run per process is reliable.  So every run of a sweep is a fresh
child process started by :func:`run_in_child` from inside the Dask task: a child that dies of a
signal is reported as a native crash with its signal, and the Dask worker lives on.

The job (JSON): ``system`` (path), ``scenario`` (path or null), ``stop_time_s``, ``step_s``,
``algorithm``, ``sets`` {instance.variable: value}, ``signals`` [{name, variable, stat,
after_s}], ``want_log`` (the summary needs the review of a log), ``log`` (where to keep the MCAP,
or null: a temporary file), ``timeout_s``.  The result (JSON, written atomically):
``{"ok": true, "summary": {...}}`` or ``{"ok": false, "error_type", "message", "user_error"}``.
The child ends with ``os._exit`` right after writing it (the known crash at interpreter exit of a
process that had gearbox FMUs would otherwise turn a good run into a crash).

Test hook: the environment variable ``FMU_GEARBOX_SWEEP_TEST_CRASH`` = JSON ``{"match":
{instance.variable: value, ...}, "how": "abort" | "kill" | "raise" | "worker"}`` (or a list of
such rules) makes a run whose
``sets`` contain those values abort (SIGABRT), kill itself (SIGKILL), raise, or -- "worker",
handled by the Dask task -- kill the worker process.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

TEST_HOOK_ENV = "FMU_GEARBOX_SWEEP_TEST_CRASH"
STDERR_TAIL = 2000


class RunFailure(Exception):
    """A run that did not give a summary.  ``status``: "error" (it raised), "crashed" (its
    process died: native crash or signal), "timeout"; ``retryable``: False for user errors."""

    def __init__(self, status: str, message: str, retryable: bool = True):
        super().__init__(message)
        self.status, self.message, self.retryable = status, message, retryable

    def __reduce__(self):
        return (RunFailure, (self.status, self.message, self.retryable))


def test_hook(sets: dict) -> str | None:
    """The hook's "how" if the environment asks this run (by its sets) to fail, else None.
    The variable holds one rule or a list of rules."""
    raw = os.environ.get(TEST_HOOK_ENV)
    if not raw:
        return None
    rules = json.loads(raw)
    for rule in rules if isinstance(rules, list) else [rules]:
        match = rule.get("match", {})
        if all(k in sets and sets[k] == v for k, v in match.items()):
            return rule.get("how", "abort")
    return None


def review_available() -> str | None:
    """None if the review summary can be computed here, else why not."""
    try:
        from ..review import summarize_file  # noqa: F401
        from ..runlog import McapLogger  # noqa: F401
    except ImportError as exc:
        return f"fmu_gearbox.review / runlog not importable ({exc})"
    return None


def run_job(job: dict) -> dict:
    """Run one job in this process and return its summary (with a ``signals`` section)."""
    from ..cosim.run import run_system
    from .metrics import SignalObserver
    from .spec import Signal

    signals = [Signal(**s) for s in job.get("signals", [])]
    observer = SignalObserver(signals) if signals else None
    missing = review_available() if job.get("want_log") else "not needed"
    log = None
    if missing is None:
        log = job.get("log") or str(Path(tempfile.mkdtemp(prefix="fmu-gearbox-run-")) / "run.mcap")
    outcome = run_system(job["system"], scenario=job.get("scenario"), stop_time_s=job.get("stop_time_s"),
                         step_s=job.get("step_s"), sets=job.get("sets", {}), algorithm=job.get("algorithm"),
                         out=log, log=log is not None, quiet=True, observers=[observer] if observer else ())
    if outcome.interrupted:
        raise RunFailure("error", "the run was interrupted (SIGINT/SIGTERM) before its stop time")
    summary = dict(outcome.summary)
    if observer is not None:
        summary["signals"] = observer.results()
    if missing not in (None, "not needed"):
        summary["run"] = dict(summary.get("run", {}), review=f"unavailable: {missing}")
    if log is not None and not job.get("log"):
        Path(log).unlink(missing_ok=True)
        try:
            Path(log).parent.rmdir()
        except OSError:
            pass
    return summary


def _watch_parent() -> None:
    """End this process when the worker that started it dies (it would be orphaned)."""
    parent = os.getppid()

    def watch():
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(70)

    threading.Thread(target=watch, daemon=True).start()


def _jsonable(obj):
    """numpy scalars and arrays as Python numbers and lists; anything else as its str."""
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if hasattr(obj, "item"):
        return obj.item()
    return str(obj)


def _write_atomic(path: Path, doc: dict) -> None:
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w") as f:
        json.dump(doc, f, default=_jsonable)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def main(argv: list[str]) -> None:
    job_path, result_path = Path(argv[0]), Path(argv[1])
    _watch_parent()
    job = json.loads(job_path.read_text())
    how = test_hook(job.get("sets", {}))
    if how == "abort":
        os.abort()
    if how == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    from ..errors import ParameterError
    try:
        if how == "raise":
            raise RuntimeError("test hook: this run raises")
        result = {"ok": True, "summary": run_job(job)}
    except RunFailure as exc:
        result = {"ok": False, "error_type": "RunFailure", "message": exc.message, "user_error": not exc.retryable}
    except BaseException as exc:  # noqa: BLE001 - every failure is reported, never dropped
        result = {"ok": False, "error_type": type(exc).__name__, "message": str(exc),
                  "user_error": isinstance(exc, ParameterError)}
    _write_atomic(result_path, result)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _signal_name(num: int) -> str:
    try:
        return signal.Signals(num).name
    except ValueError:
        return f"signal {num}"


def run_in_child(job: dict) -> dict:
    """Run ``job`` in a fresh Python process and return its summary; RunFailure otherwise.
    The default run function of a sweep (picklable: a module-level function)."""
    with tempfile.TemporaryDirectory(prefix="fmu-gearbox-sweep-") as tmp:
        job_path, result_path = Path(tmp) / "job.json", Path(tmp) / "result.json"
        job_path.write_text(json.dumps(job, default=str))
        cmd = [sys.executable, "-m", "fmu_gearbox.sweep.child", str(job_path), str(result_path)]
        timeout = job.get("timeout_s")
        try:
            proc = subprocess.run(cmd, cwd=tmp, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.PIPE, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise RunFailure("timeout", f"no result after {timeout} s; the run's process was killed",
                             retryable=False) from None
        if result_path.is_file():
            result = json.loads(result_path.read_text())
            if result["ok"]:
                return result["summary"]
            raise RunFailure("error", f"{result['error_type']}: {result['message']}",
                             retryable=not result["user_error"])
        tail = proc.stderr.decode(errors="replace")[-STDERR_TAIL:].strip()
        tail = f"; stderr: ...{tail}" if tail else ""
        if proc.returncode < 0:
            sig = _signal_name(-proc.returncode)
            raise RunFailure("crashed", f"native crash: the run's process died of {sig} (signal {-proc.returncode}){tail}")
        raise RunFailure("crashed", f"the run's process exited with status {proc.returncode} and no result{tail}")


if __name__ == "__main__":
    main(sys.argv[1:])
