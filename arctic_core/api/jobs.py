"""Jobs of the HTTP API: long solves and sweeps on a local process pool or a Dask cluster, kept with their state.

A job belongs to the server, not to the connection that submitted it: it runs to its end whether or not
its client stays, and its status and result are read by id (``GET /jobs/{id}``) from any connection. With a
:class:`~arctic_core.api.jobstore.JobStore` every job is written down as it changes, so finished jobs survive
a restart and a job the restart cut off comes back ``interrupted`` with the reason.
"""

from __future__ import annotations

import collections
import dataclasses
import logging
import multiprocessing
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from datetime import UTC, datetime
from typing import Any

from arctic_core.errors import ArcticCoreError, SolverUnavailableError

log = logging.getLogger(__name__)


class JobQueueFull(ArcticCoreError):
    """Too many jobs are waiting or running; the client should retry later (HTTP 429)."""


class JobBackendError(SolverUnavailableError):
    """The job's engine failed (a worker process died, the Dask scheduler is unreachable) (HTTP 503)."""


class StoredJobError(ArcticCoreError):
    """The error of a job read back from the job store, with the HTTP status it was answered with."""

    def __init__(self, message: str, http_status: int) -> None:
        super().__init__(message)
        self.http_status = http_status


def _iso(t: float | None) -> str | None:
    return None if t is None else datetime.fromtimestamp(t, UTC).isoformat(timespec="milliseconds")


@dataclasses.dataclass(eq=False)
class Job:
    """A submitted task: its kind (route, sweep), its future and, once finished, its result or error."""

    id: str
    kind: str
    submitted: float
    future: Future[Any]
    finished: float | None = None
    started: float | None = None
    result: dict[str, Any] | None = None
    error: BaseException | None = None
    interrupted: bool = False  # the server stopped while the job waited or ran (read back from the store)

    @property
    def state(self) -> str:
        """queued, running, done, failed, cancelled or interrupted."""
        if self.interrupted:
            return "interrupted"
        if self.future.cancelled():
            return "cancelled"
        if self.finished is not None:
            return "failed" if self.error is not None else "done"
        return "running" if self.future.running() else "queued"

    def status(self) -> dict[str, Any]:
        """The JSON object of ``GET /jobs/{id}``."""
        base = f"/jobs/{self.id}"
        state = self.state
        out: dict[str, Any] = {
            "id": self.id, "kind": self.kind, "state": state, "submitted": _iso(self.submitted),
            "started": _iso(self.started), "finished": _iso(self.finished),
            "seconds": None if self.finished is None else round(self.finished - self.submitted, 3),
            "status_url": base, "result_url": f"{base}/result", "files": {}, "error": None,
        }
        if self.result is not None:
            fmts = self.result.get("files", {})
            out["files"] = {f: f"{base}/route/{f}" if self.kind == "route" else f"{base}/table.{f}" for f in fmts}
        if self.error is not None:
            out["error"] = " ".join(str(self.error).split()) or type(self.error).__name__
        return out

    def record(self, status_of: Callable[[BaseException], int]) -> dict[str, Any]:
        """What the job store keeps of the job (``status_of``: the HTTP status of an error)."""
        state = self.state
        if state == "queued" and self.started is not None:  # its thread started before the future was assigned
            state = "running"
        return {"id": self.id, "kind": self.kind, "state": state, "submitted": self.submitted,
                "started": self.started, "finished": self.finished,
                "error": self.status()["error"] if self.error is not None else None,
                "error_status": status_of(self.error) if self.error is not None else None}

    @classmethod
    def restored(cls, rec: dict[str, Any], result: dict[str, Any] | None, now: float) -> Job:
        """A job read back from the store; one that was queued or running comes back interrupted."""
        fut: Future[Any] = Future()
        job = cls(str(rec["id"]), str(rec["kind"]), float(rec["submitted"]), fut,
                  finished=rec.get("finished"), started=rec.get("started"), result=result)
        state = rec.get("state")
        if state == "cancelled":
            fut.cancel()
            return job
        fut.set_result(None)
        if state == "interrupted":
            job.interrupted = True
            job.error = StoredJobError(str(rec.get("error") or "interrupted by a server restart"), 503)
        elif state in ("queued", "running"):
            job.interrupted, job.finished = True, job.finished or now
            job.error = StoredJobError(f"interrupted: the server stopped while the job was {state} (restarted "
                                       f"{_iso(now)}); submit it again", 503)
        elif state == "failed" or result is None:
            job.error = StoredJobError(rec.get("error") or "the job failed (its result was not kept)",
                                       int(rec.get("error_status") or 500))
        return job


def _end_with_parent(parent_pid: int) -> None:
    """Initializer of a job process: end it when the server that started it is gone (even killed)."""
    import os

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(1.0)
        os._exit(0)

    threading.Thread(target=watch, name="arctic-job-parent-watch", daemon=True).start()


class JobRunner:
    """Runs jobs on ``workers`` local processes (spawned, so each is a clean interpreter), or, with
    ``scheduler``, route jobs as Dask tasks on that cluster and sweeps with their runs spread over it.

    At most ``max_pending`` jobs wait or run at once (:class:`JobQueueFull` beyond); the last ``keep``
    finished jobs stay readable.
    """

    def __init__(self, *, workers: int = 1, scheduler: str | None = None, max_pending: int = 64,
                 keep: int = 1000, store: Any = None, status_of: Callable[[BaseException], int] = lambda e: 500
                 ) -> None:
        self.workers, self.scheduler, self.max_pending, self.keep = workers, scheduler, max_pending, keep
        self.store, self._status_of = store, status_of
        self._closing = False  # set by close(): what its stop cuts off stays queued/running in the store
        self._save_lock = threading.RLock()  # _finish holds it around _save
        self._jobs: collections.OrderedDict[str, Job] = collections.OrderedDict()
        if store is not None:
            self._restore()
        self._lock = threading.Lock()
        self._client: Any = None
        # one thread per job slot: a job is handed to a process (or to Dask) only when a slot is free, so a
        # queued job is really waiting (and can be cancelled) and a running one has started
        self._threads = ThreadPoolExecutor(max_workers=max(2, workers) if scheduler else workers,
                                           thread_name_prefix="arctic-job")
        self._procs: ProcessPoolExecutor | None = None

    # ------------------------------------------------------------------ engines
    def _process_pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._procs is None:
                import os

                self._procs = ProcessPoolExecutor(max_workers=self.workers,
                                                  mp_context=multiprocessing.get_context("spawn"),
                                                  initializer=_end_with_parent, initargs=(os.getpid(),))
            return self._procs

    def _dask(self) -> Any:
        with self._lock:
            if self._client is None:
                from distributed import Client

                try:
                    self._client = Client(self.scheduler, timeout="10s")
                except (OSError, TimeoutError, ValueError) as exc:
                    msg = f"cannot reach the Dask scheduler at {self.scheduler}: {exc}"
                    raise JobBackendError(msg) from exc
            return self._client

    def _on_dask(self, fn: Callable[..., Any], *args: Any) -> Any:
        fut = self._dask().submit(fn, *args, pure=False, key=f"arctic-api-{uuid.uuid4().hex[:16]}")
        return fut.result()

    def _in_process(self, fn: Callable[..., Any], *args: Any) -> Any:
        try:
            return self._process_pool().submit(fn, *args).result()
        except BrokenProcessPool:  # the process died (killed, out of memory): the next job gets a new pool
            with self._lock:
                self._procs = None
            raise

    def _restore(self) -> None:
        """The store's jobs, oldest first; those the last stop cut off are written back as interrupted."""
        now = time.time()
        for rec, result in self.store.load():
            job = Job.restored(rec, result, now)
            self._jobs[job.id] = job
            if job.interrupted and rec.get("state") != "interrupted":
                log.warning("job %s (%s) was %s when the server stopped: marked interrupted", job.id, job.kind,
                            rec.get("state"))
                self._save(job)
        self._evict()

    def _save(self, job: Job) -> None:
        if self.store is None or self._closing:
            return
        try:
            with self._save_lock:  # the record is read and written at once: a later state is never overwritten
                self.store.save(job.record(self._status_of), job.result if job.state == "done" else None)
        except ArcticCoreError as exc:  # a full disk must not fail the job itself
            log.error("job store: cannot write job %s: %s", job.id, exc)

    def _run(self, job: Job, fn: Callable[..., Any], args: tuple[Any, ...], where: str) -> Any:
        job.started = time.time()
        self._save(job)
        if where == "thread":
            return fn(*args)
        if self.scheduler:
            return self._on_dask(fn, *args)
        return self._in_process(fn, *args)

    def warm(self, fn: Callable[..., Any], *args: Any, timeout_s: float = 300.0) -> None:
        """Start every local job process and run ``fn(*args)`` once in each (not jobs: nobody reads them)."""
        import concurrent.futures

        pool = self._process_pool()
        futs = [pool.submit(fn, *args) for _ in range(self.workers)]
        done, _ = concurrent.futures.wait(futs, timeout=timeout_s)
        for f in done:
            if f.exception() is not None:
                log.warning("warming a job process failed: %s", f.exception())

    # ------------------------------------------------------------------ jobs
    def submit(self, kind: str, fn: Callable[..., dict[str, Any]], *args: Any, where: str = "pool") -> Job:
        """Start ``fn(*args)`` as a job: ``where`` "pool" (the process pool, or a Dask task with a scheduler)
        or "thread" (a thread of this process, for a task that itself spreads work over Dask)."""
        with self._lock:
            pending = sum(j.finished is None for j in self._jobs.values())
        if pending >= self.max_pending:
            msg = (f"{pending} jobs are waiting or running, this server's limit (--max-jobs {self.max_pending}); "
                   "retry when some have finished")
            raise JobQueueFull(msg)
        job = Job(uuid.uuid4().hex, kind, time.time(), Future())
        job.future = fut = self._threads.submit(self._run, job, fn, args, where)
        with self._lock:
            self._jobs[job.id] = job
            self._evict()
        self._save(job)
        fut.add_done_callback(lambda f, job=job: self._finish(job, f))
        return job

    def _finish(self, job: Job, fut: Future[Any]) -> None:
        if fut.cancelled():
            with self._save_lock:  # finished and written at once: close() waits for it (see close)
                job.finished = time.time()
                self._save(job)
            return
        exc = fut.exception()
        if isinstance(exc, BrokenProcessPool):
            exc = JobBackendError(f"the job's worker process ended before the job did ({exc}); submit it again")
        if exc is not None:
            job.error = exc
            if not isinstance(exc, ArcticCoreError):
                log.error("job %s (%s) failed: %s: %s", job.id, job.kind, type(exc).__name__, exc)
        else:
            job.result = fut.result()
        with self._save_lock:  # a client sees the job finished only once its record is being written
            job.finished = time.time()
            self._save(job)

    def _evict(self) -> None:
        done = [k for k, j in self._jobs.items() if j.finished is not None]
        for k in done[: max(0, len(self._jobs) - self.keep)]:
            del self._jobs[k]
            if self.store is not None:
                self.store.delete(k)

    def get(self, job_id: str) -> Job | None:
        """The job of ``job_id``, None when unknown (or evicted)."""
        with self._lock:
            return self._jobs.get(job_id)

    def list(self) -> list[Job]:
        """Every kept job, newest first."""
        with self._lock:
            return list(reversed(self._jobs.values()))

    def cancel(self, job_id: str) -> bool:
        """Cancel a job that has not started (True), else False."""
        job = self.get(job_id)
        return job is not None and job.future.cancel()

    @property
    def pending(self) -> int:
        """Jobs waiting or running."""
        with self._lock:
            return sum(j.finished is None for j in self._jobs.values())

    def close(self) -> None:
        """Stop the engines: queued jobs are cancelled, local job processes ended (running jobs with them: the
        store keeps them as they were, queued or running, and the next server marks them interrupted)."""
        with self._save_lock:  # a job that finished before the stop is written down first; later ones are cut off
            self._closing = True
        self._threads.shutdown(wait=False, cancel_futures=True)
        if self._procs is not None:
            procs = list((getattr(self._procs, "_processes", None) or {}).values())
            self._procs.shutdown(wait=False, cancel_futures=True)
            for p in procs:  # a running job ends with the server (the next one reports it interrupted)
                p.terminate()
        if self._client is not None:
            try:
                self._client.close()
            except Exception as exc:  # closing a client of a gone scheduler
                log.debug("closing the Dask client: %s", exc)
        if self.store is not None:
            self.store.close()
