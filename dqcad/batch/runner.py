"""One batch: look every set up in the build cache, build the misses locally or on a cluster.

:func:`build_batch` is what ``dqcad build --params`` runs for several sets (and for any build
with ``--scheduler``, ``--manifest`` or ``--contact-sheet``): the cache's hits are written from
the cache, the misses are built by :func:`~dqcad.pipeline.build_sets` (``jobs`` local worker
processes) or by :func:`~dqcad.batch.dask.build_on_cluster` (a ``distributed`` client), and
every new successful build is stored. Each set gives a :class:`BatchResult`: its
:class:`~dqcad.pipeline.BuildRecord` and whether it came from the cache.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from dqcad.batch.cache import BuildCache
from dqcad.batch.outputs import check_templates, save_record
from dqcad.batch.sources import ModelSources
from dqcad.errors import DqcadError, InputError
from dqcad.models import Model, parameters_to_json
from dqcad.pipeline import BuildRecord, build_sets, check_outputs

__all__ = ["BatchResult", "build_batch"]


@dataclass(frozen=True)
class BatchResult:
    """One set of a batch: its build record and whether it was read from the cache.

    Attributes
    ----------
    record : BuildRecord
        As built (or as stored in the cache), without the outputs' data.
    cache_hit : bool
        True when the outputs were written from the cache.
    """

    record: BuildRecord
    cache_hit: bool


def build_batch(
    model: Model,
    sets: Mapping[str, Mapping[str, Any]],
    outputs: Sequence[str],
    *,
    assignments: Sequence[str] = (),
    tolerance: float | None = None,
    parts: Sequence[str] | None = None,
    jobs: int = 1,
    client: Any = None,
    connect: Callable[[], Any] | None = None,
    cache: BuildCache | None = None,
    retries: int = 2,
    with_traceback: bool = False,
    on_result: Callable[[BatchResult], None] | None = None,
    local_options: Mapping[str, Any] | None = None,
) -> list[BatchResult]:
    """Build several parameter sets through the cache, locally or on a Dask cluster.

    Parameters
    ----------
    model : Model
        The loaded model (:func:`~dqcad.models.load_model`).
    sets : mapping of str to mapping
        Set name to parameter values.
    outputs : sequence of str
        Output names with ``{set}`` (and ``{part}``): local files, or fsspec URLs (cluster
        only; then the cache is not used, since the bytes never reach this process).
    assignments, tolerance, parts
        As :func:`~dqcad.pipeline.build_sets`.
    jobs : int, optional
        Local worker processes when there is no ``client``.
    client : distributed.Client, optional
        Build the misses on this cluster (see :func:`~dqcad.batch.dask.open_client`).
    connect : callable, optional
        Called as ``connect()`` for a client only when some set missed the cache (so an
        all-hits run starts no cluster); instead of ``client``.
    cache : BuildCache, optional
        Read hits from and store new builds in this cache (None: build everything).
    retries : int, optional
        Cluster route: times a task that raised is run again.
    with_traceback : bool, optional
        Keep the traceback of a failed set.
    on_result : callable, optional
        Called as ``on_result(result)`` when each set is done (hits first).
    local_options : mapping, optional
        Further keyword arguments for :func:`~dqcad.pipeline.build_sets`.

    Returns
    -------
    list of BatchResult
        One per set, in the order of ``sets``.

    Raises
    ------
    InputError
        A set's parameters do not fit the model, the outputs do not fit the sets, or URL
        outputs without a cluster. Nothing was built.
    """
    urls = check_templates(outputs)
    if urls and client is None and connect is None:
        raise InputError(
            "output URLs are written by the workers of a Dask cluster; add --scheduler "
            "(e.g. --scheduler local) or give local file names"
        )
    names = check_outputs(outputs, list(sets), files=not urls)
    resolved = {}
    for name, values in sets.items():
        try:
            resolved[name] = model.resolve(values, list(assignments))
        except InputError as exc:
            raise InputError(f"parameter set {name!r}: {exc}") from None
    notify = on_result or (lambda result: None)
    done: dict[str, BatchResult] = {}
    keys: dict[str, str] = {}
    use_cache = cache is not None and not urls
    if use_cache:
        from dqcad.tolerances import get_tolerance

        assert cache is not None
        sources = ModelSources.of(model.path)
        tol = get_tolerance()
        pair = (tolerance or tol.chordal, tol.angular)
        for name in sets:
            expanded = [n.replace("{set}", name) for n in names]
            keys[name] = cache.key(
                sources, parameters_to_json(resolved[name]), expanded, tolerance=pair, parts=parts
            )
            hit = cache.get(keys[name], expanded)
            if hit is None:
                continue
            hit = replace(hit, set=name)
            try:
                result = BatchResult(save_record(hit), cache_hit=True)
            except DqcadError as exc:
                result = BatchResult(BuildRecord.failed(name, sets[name], exc), cache_hit=False)
            done[name] = result
            notify(result)

    def built(record: BuildRecord) -> None:
        name = str(record.set)
        if use_cache and record.ok:
            assert cache is not None
            with_data = record
            if any(o.data is None for o in record.outputs):  # written by a local worker
                with_data = replace(
                    record,
                    outputs=tuple(
                        replace(o, data=Path(o.path).read_bytes()) for o in record.outputs
                    ),
                )
            try:
                cache.put(keys[name], with_data, [n.replace("{set}", name) for n in names])
            except (DqcadError, OSError):
                pass  # a cache that cannot be written only costs a rebuild next time
        result = BatchResult(replace(record, bodies={}), cache_hit=False)
        done[name] = result
        notify(result)

    misses = {name: sets[name] for name in sets if name not in done}
    if misses and client is None and connect is not None:
        client = connect()
    if misses:
        if client is not None:
            from dqcad.batch.dask import build_on_cluster

            build_on_cluster(
                client, model, misses, names, assignments=assignments, tolerance=tolerance,
                parts=parts, retries=retries, with_traceback=with_traceback, on_record=built,
            )  # fmt: skip
        else:
            build_sets(
                model, misses, names, assignments=assignments, tolerance=tolerance,
                parts=parts, measure=True, jobs=jobs, with_traceback=with_traceback,
                on_record=built, **dict(local_options or {}),
            )  # fmt: skip
    return [_plain(done[name]) for name in sets]


def _plain(result: BatchResult) -> BatchResult:
    outputs = tuple(replace(o, data=None) for o in result.record.outputs)
    return replace(result, record=replace(result.record, outputs=outputs, bodies={}))
