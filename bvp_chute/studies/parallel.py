"""Running independent solves side by side: one executor interface for every study.

A study that has independent pieces of work (the starts of the multiplicity search, the
cells of an existence map, the chunks of a sweep, the cases of ``chute reproduce``) takes an
``executor``: any :class:`concurrent.futures.Executor`.  ``None`` runs them one after the
other in this process.  ``--jobs N`` on the command line makes a
:class:`~concurrent.futures.ProcessPoolExecutor` with N workers (:func:`executor_for`).

On a cluster, pass the executor of a Dask ``distributed`` client instead::

    from dask.distributed import Client            # pip install "bvp_chute[dask]"
    client = Client("scheduler-address:8786")       # or Client() for a local cluster
    states = bvp_chute.find_all(scene, executor=client.get_executor())

Work is sent as top-level functions and picklable arguments (scenes, options, solutions:
a :class:`~bvp_chute.solve.problem.Problem` pickles as its scene and holdup).  Results
come back in the order of the inputs, whatever order the workers finish in.
"""
from __future__ import annotations

import contextlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from concurrent.futures import Executor


def imap(fn, items, executor: Executor | None = None):
    """``fn(x)`` for each of ``items``, on ``executor`` when given, yielded in input order as they
    come (so that a caller can report progress); ``None`` runs them here, one after the other."""
    items = list(items)
    if executor is None or len(items) <= 1:
        return map(fn, items)
    return executor.map(fn, items)


def pmap(fn, items, executor: Executor | None = None) -> list:
    """``[fn(x) for x in items]``, on ``executor`` when given; results in input order."""
    return list(imap(fn, items, executor))


@contextlib.contextmanager
def executor_for(jobs: int | None):
    """A process pool of ``jobs`` workers (None or 1: no pool, yields None); shut down on exit."""
    if jobs is not None and (not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1):
        raise ValueError(f"jobs = {jobs!r} is not valid; allowed: an integer >= 1")
    if not jobs or jobs == 1:
        yield None
        return
    # imported here: the process pool (multiprocessing, some 20 ms) is only for jobs > 1
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(max_workers=jobs) as ex:
        yield ex


__all__ = ["executor_for", "imap", "pmap"]
