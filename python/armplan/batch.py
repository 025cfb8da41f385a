"""Many plans at once: on all cores (threads or processes) or on a Ray cluster.

``backend="threads"`` with the default planner runs the whole batch in one core call on the
core's own thread pool (rayon, the GIL released; :func:`armplan.planning.planner.plan_batch`):
only the argument checks and the result objects are Python, on the calling thread. Any other
`planner` runs on Python threads and relies on it releasing the GIL; ``backend="processes"``
(spawned worker processes, the scene and robot sent once to each) suits planners that do not,
at a start-up cost of about a second.

:func:`plan_many` keeps the input order and gives the same results whatever the worker count
or backend (each query is planned independently; the planner is deterministic). A query that
raises (a malformed start, say) becomes a :class:`QueryError` in its slot; the batch goes on.

Ray (``pip install "armplan[ray]"``): ``backend="ray"`` sends chunks of queries as tasks. The
scene and the robot are put in the object store once (the scene as its obstacle shapes +
inflation, the robot pickled whole: chain, limits and collision geometry, so any robot works,
built-in or read from a URDF that the workers do not have). If Ray is not initialised yet,
:func:`plan_many` calls ``ray.init()``, which starts a local instance — or joins the cluster
named by the ``RAY_ADDRESS`` environment variable. To use an existing cluster explicitly,
call ``ray.init(address="ray://head-node:10001")`` (or ``"auto"`` on a cluster node) before
:func:`plan_many`.
"""

from __future__ import annotations

import os
import pickle
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Optional, Sequence

import numpy as np

from ._core import PlannerSettings
from .errors import InvalidInputError

__all__ = ["QueryError", "plan_many", "as_queries"]


@dataclass(frozen=True)
class QueryError:
    """A query that raised instead of returning a result (falsy, like a failed plan)."""

    index: int
    error_type: str
    message: str

    status = None

    def __bool__(self) -> bool:
        return False


def as_queries(queries: Any) -> list[tuple[Any, Any]]:
    """Normalise `queries` to a list of (start, goal) pairs.

    Accepts a sequence of (start, goal) pairs, of dicts with ``start`` and ``goal`` keys, or a
    pair of stacked arrays ``(starts, goals)`` — (n, 6) joints or (n, 4, 4) poses each.
    """
    if isinstance(queries, tuple) and len(queries) == 2 and all(isinstance(a, np.ndarray) and a.ndim in (2, 3) for a in queries):
        starts, goals = queries
        if len(starts) != len(goals):
            raise InvalidInputError(f"queries: {len(starts)} starts for {len(goals)} goals")
        return list(zip(starts, goals))
    out = []
    for i, q in enumerate(queries):
        if isinstance(q, dict):
            if "start" not in q or "goal" not in q:
                raise InvalidInputError(f"queries[{i}] must have 'start' and 'goal', got keys {sorted(q)}")
            out.append((q["start"], q["goal"]))
        else:
            try:
                start, goal = q
            except (TypeError, ValueError):
                raise InvalidInputError(f"queries[{i}] must be a (start, goal) pair, got {type(q).__name__}") from None
            out.append((start, goal))
    return out


def _default_planner() -> Callable[..., Any]:
    from . import plan  # type: ignore[attr-defined]

    return plan  # type: ignore[no-any-return]


def _plan_one(planner: Callable[..., Any], robot: Any, scene: Any, settings: Any, index: int, start: Any, goal: Any) -> Any:
    try:
        if settings is None:
            return planner(robot, scene, start=start, goal=goal)
        return planner(robot, scene, start=start, goal=goal, settings=settings)
    except Exception as exc:  # noqa: BLE001 - one failure never stops the batch
        return QueryError(index, type(exc).__name__, str(exc))


def _plan_chunk(planner: Any, robot: Any, scene: Any, settings: Any, chunk: Sequence[tuple[int, Any, Any]]) -> list[Any]:
    return [_plan_one(planner, robot, scene, settings, i, s, g) for i, s, g in chunk]


def _progress_bar(progress: Any, total: int, desc: str) -> Any:
    if progress is None:
        progress = sys.stderr.isatty()
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="plan", file=sys.stderr)


def _chunks(n: int, size: int) -> list[range]:
    return [range(i, min(n, i + size)) for i in range(0, n, size)]


def plan_many(
    robot: Any,
    scene: Any,
    queries: Any,
    *,
    workers: Optional[int] = None,
    backend: str = "threads",
    settings: Any = None,
    progress: Optional[bool] = None,
    chunk_size: Optional[int] = None,
    planner: Optional[Callable[..., Any]] = None,
) -> list[Any]:
    """Plan every (start, goal) of `queries` in `scene`; results in input order.

    Parameters
    ----------
    robot, scene
        As for :func:`armplan.plan`, shared read-only by all workers.
    queries
        See :func:`as_queries`: (start, goal) pairs — joints (6,) or poses (4, 4).
    workers
        Threads, processes, or Ray tasks in flight; default: all CPUs (``os.cpu_count()``; for
        Ray, the cluster's CPUs).
    backend
        ``"threads"`` or ``"processes"`` (this machine), or ``"ray"`` (a Ray cluster;
        ``armplan[ray]``). Processes and Ray need a picklable `planner`, `settings` and `robot`
        (every :class:`~armplan.Robot` pickles, URDF robots included).
    settings
        A :class:`~armplan.PlannerSettings` for every query; None: the defaults.
    progress
        Show a tqdm bar on stderr; default: only when stderr is a terminal.
    chunk_size
        Queries per task; default: about four chunks per worker, at most 64.
    planner
        The planning function (default :func:`armplan.plan`); any
        ``f(robot, scene, *, start, goal[, settings])`` works, e.g. a baseline.

    Returns
    -------
    list
        One :class:`~armplan.PlanResult` per query, or a :class:`QueryError` where planning
        raised. Identical for every `workers` and `backend`.
    """
    pairs = as_queries(queries)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InvalidInputError(f"workers must be an integer >= 1 or None, got {workers!r}")
    if backend not in ("threads", "processes", "ray"):
        raise InvalidInputError(f"backend must be 'threads', 'processes' or 'ray', got {backend!r}")
    fn = planner if planner is not None else _default_planner()
    n = len(pairs)
    if n == 0:
        return []
    if backend == "ray":
        return _plan_many_ray(fn, robot, scene, settings, pairs, workers, progress, chunk_size)
    nw = workers or os.cpu_count() or 1
    size = chunk_size or max(1, min(64, -(-n // (4 * nw))))
    chunks = _chunks(n, size)
    out: list[Any] = [None] * n
    bar = _progress_bar(progress, n, f"planning ({nw} {backend})")
    try:
        if backend == "processes":
            _run_processes(fn, robot, scene, settings, pairs, chunks, nw, out, bar)
        elif fn is _default_planner() and (settings is None or isinstance(settings, PlannerSettings)):
            _run_native(robot, scene, settings, pairs, nw, out, bar)
        elif nw == 1:
            for r in chunks:
                for i in r:
                    out[i] = _plan_one(fn, robot, scene, settings, i, *pairs[i])
                if bar is not None:
                    bar.update(len(r))
        else:
            pool = ThreadPoolExecutor(max_workers=nw, thread_name_prefix="armplan")
            try:
                futures = [(r, pool.submit(_plan_chunk, fn, robot, scene, settings, [(i, *pairs[i]) for i in r])) for r in chunks]
                for r, fut in futures:
                    for i, res in zip(r, fut.result()):
                        out[i] = res
                    if bar is not None:
                        bar.update(len(r))
            except KeyboardInterrupt:
                # Ctrl-C reaches only this (main) thread; the workers' plans would run to their
                # time limits (25 s measured). Stop them all, drop queued chunks, re-raise.
                from . import _core

                _core._cancel_all()
                try:
                    pool.shutdown(wait=True, cancel_futures=True)
                finally:
                    _core._reset_cancel_all()
                raise
            pool.shutdown(wait=True)
    finally:
        if bar is not None:
            bar.close()
    return out


def _run_native(robot: Any, scene: Any, settings: Any, pairs: list[tuple[Any, Any]], nw: int, out: list[Any],
                bar: Any) -> None:
    """The default planner on the core's own threads (:func:`armplan.planning.planner.plan_batch`):
    no plan waits on another's GIL; Ctrl-C cancels them all in the core."""
    from .planning.planner import plan_batch

    shown = 0

    def progress(n: int) -> None:
        nonlocal shown
        bar.update(n - shown)
        shown = n

    results = plan_batch(robot, scene, pairs, settings=settings, workers=nw,
                         progress=progress if bar is not None else None)
    for i, r in enumerate(results):
        out[i] = QueryError(i, type(r).__name__, str(r)) if isinstance(r, Exception) else r
    if bar is not None:
        bar.update(len(pairs) - shown)


# ----------------------------------------------------------------------------- processes

_WORKER: Any = None


def _process_init(robot: Any, scene_spec: Any, planner: Any, settings: Any) -> None:
    global _WORKER
    _WORKER = (robot, _rebuild_scene(scene_spec), planner, settings)


def _process_chunk(chunk: list[tuple[int, Any, Any]]) -> list[Any]:
    robot, scene, planner, settings = _WORKER
    return [_strip(r) for r in _plan_chunk(planner, robot, scene, settings, chunk)]


def _reattach(res: Any, robot: Any, scene: Any) -> Any:
    import dataclasses

    if dataclasses.is_dataclass(res) and not isinstance(res, type) and hasattr(res, "robot"):
        return dataclasses.replace(res, robot=robot, scene=scene)
    return res


def _run_processes(planner: Any, robot: Any, scene: Any, settings: Any, pairs: list[tuple[Any, Any]],
                   chunks: list[range], nw: int, out: list[Any], bar: Any) -> None:
    """Worker processes (spawned: no fork of a threaded parent); the scene and the robot are
    sent once per process, so no query waits on the GIL of another."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    _check_picklable("processes", pickle.dumps, robot=robot, planner=planner, settings=settings)
    ctx = multiprocessing.get_context("spawn")
    init = (robot, _scene_spec(scene), planner, settings)
    with ProcessPoolExecutor(max_workers=nw, mp_context=ctx, initializer=_process_init, initargs=init) as pool:
        futures = [(r, pool.submit(_process_chunk, [(i, *pairs[i]) for i in r])) for r in chunks]
        for r, fut in futures:
            for i, res in zip(r, fut.result()):
                out[i] = _reattach(res, robot, scene)
            if bar is not None:
                bar.update(len(r))


# ----------------------------------------------------------------------------- what workers get


def _scene_spec(scene: Any) -> Any:
    """Something picklable that rebuilds `scene` (the compiled core does not pickle)."""
    return ("scene", tuple(scene.obstacles), float(scene.inflation), scene.allowed_collision_matrix)


def _check_picklable(backend: str, dumps: Callable[[Any], bytes], **objects: Any) -> None:
    """Refuses up front, naming the argument, what the workers could not receive (`dumps`: the
    pickler the backend uses, stdlib for processes, cloudpickle for Ray)."""
    for name, obj in objects.items():
        try:
            dumps(obj)
        except Exception as exc:  # noqa: BLE001 - any pickling failure is the caller's to fix
            raise InvalidInputError(
                f"{name} must pickle to reach backend={backend!r} workers, got {type(obj).__name__}: {exc}"
            ) from None


_SCENES: dict[Any, Any] = {}


def _rebuild_scene(spec: Any) -> Any:
    """The scene of a spec, built once per worker process."""
    hit = _SCENES.get(spec)
    if hit is None:
        from .model.scene import Scene

        hit = _SCENES[spec] = Scene(spec[1], inflation=spec[2], allowed_collision_matrix=spec[3])
    return hit


# ----------------------------------------------------------------------------- Ray


def _ray_task(planner: Any, robot: Any, scene_spec: Any, settings: Any, chunk: list[tuple[int, Any, Any]]) -> list[Any]:
    scene = _rebuild_scene(scene_spec)
    results = _plan_chunk(planner, robot, scene, settings, chunk)
    # Results reference the robot and scene; ship them without (re-attached by the driver).
    return [_strip(r) for r in results]


def _strip(result: Any) -> Any:
    import dataclasses

    if dataclasses.is_dataclass(result) and not isinstance(result, type) and hasattr(result, "robot"):
        return dataclasses.replace(result, robot=None, scene=None)
    return result


def _plan_many_ray(planner: Any, robot: Any, scene: Any, settings: Any, pairs: list[tuple[Any, Any]],
                   workers: Optional[int], progress: Optional[bool], chunk_size: Optional[int]) -> list[Any]:
    try:
        import ray
    except ImportError:
        raise InvalidInputError('backend="ray" needs Ray: pip install "armplan[ray]"') from None
    _check_picklable("ray", ray.cloudpickle.dumps, robot=robot, planner=planner, settings=settings)
    if not ray.is_initialized():
        ray.init(include_dashboard=False, log_to_driver=False, configure_logging=False)
    n = len(pairs)
    nw = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    size = chunk_size or max(1, min(64, -(-n // (4 * nw))))
    robot_ref = ray.put(robot)
    scene_ref = ray.put(_scene_spec(scene))
    planner_ref = ray.put(planner)
    settings_ref = ray.put(settings)
    task = ray.remote(num_cpus=1)(_ray_task)
    chunks = _chunks(n, size)
    out: list[Any] = [None] * n
    bar = _progress_bar(progress, n, f"planning (ray, {nw} in flight)")
    pending: dict[Any, range] = {}
    todo = list(chunks)
    try:
        while todo or pending:
            while todo and len(pending) < nw:
                r = todo.pop(0)
                ref = task.remote(planner_ref, robot_ref, scene_ref, settings_ref, [(i, *pairs[i]) for i in r])
                pending[ref] = r
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                r = pending.pop(ref)
                for i, res in zip(r, ray.get(ref)):
                    out[i] = _reattach(res, robot, scene)
                if bar is not None:
                    bar.update(len(r))
    finally:
        if bar is not None:
            bar.close()
    return out

