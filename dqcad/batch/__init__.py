"""Batches of parameter sets: cache, sampler, manifest, contact sheet and the Dask route.

One module per concern: :mod:`~dqcad.batch.sources` (a model's file and the local modules it
imports, to key the cache and to ship to workers), :mod:`~dqcad.batch.cache` (the
content-addressed build cache), :mod:`~dqcad.batch.runner` (cache look-up, then the local or the
cluster route, then the writes), :mod:`~dqcad.batch.dask` (one Dask task per set on a
``distributed`` cluster; imports Dask), :mod:`~dqcad.batch.outputs` (writing a record's bytes to
files or fsspec URLs), :mod:`~dqcad.batch.sample` (parameter sets from a model's bounds),
:mod:`~dqcad.batch.manifest` (one JSON line per set) and :mod:`~dqcad.batch.sheet` (a grid of
small renders). Nothing here imports Dask except :mod:`~dqcad.batch.dask`, and only that route
loads it.
"""
