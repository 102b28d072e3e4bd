"""A picture drawn by a second process, started before the work it shows.

``chute census`` spends about 0.4 s on its picture that has nothing to do with the census: matplotlib's
import (some 0.25 s) and its first drawing.  A painter is a Python process started with the command:
it imports the drawing module and draws a small picture into memory (:func:`census_draw.warm_up
<bvp_chute.io.census_draw.warm_up>`) while this process does the work, then waits for one job on its
stdin: the plain data of the picture (pickled), the path, the ``savefig`` keywords.  It draws, saves
and answers on its stdout.  On a machine with a second core that import and first drawing overlap the
work; on one core they cost what they cost in-process.

The painter runs this file as a script and imports the drawing module as a module of stand-ins for
the packages ``bvp_chute`` and ``bvp_chute.io`` (namespaces on the same folders), so that it loads
NumPy and matplotlib and the drawing code, not the package's own ``__init__`` (the model, the solvers):
the drawing module and what it imports of the package (:mod:`bvp_chute.io.style`) import nothing else
of it.

The painter is an optimisation only: wherever it cannot start, dies, or fails to draw, :meth:`Painter.paint`
says so (False) and the caller draws in its own process, which then reports any error as usual.  It
runs in a session of its own (a Ctrl-C at the terminal reaches the command, not it), with none of the
command's output streams, and ends when the command closes its stdin or exits.  ``BVP_CHUTE_PAINTER=0``
turns it off (the picture is then drawn in-process); it is used on POSIX systems only.
"""
from __future__ import annotations

import importlib
import os
import pickle
import subprocess
import sys
import types

#: whether commands start a painter (POSIX, and ``BVP_CHUTE_PAINTER`` is not 0)
ENABLED = os.name == "posix" and os.environ.get("BVP_CHUTE_PAINTER", "1") != "0"
_HERE = os.path.dirname(os.path.abspath(__file__))


class Painter:
    """One painter process for one picture (:func:`start`); use as a context manager, so that it is
    ended whatever happens to the command."""

    def __init__(self, proc: subprocess.Popen):
        self._proc = proc

    def paint(self, data, path, **savefig) -> bool:
        """Have the painter draw ``data`` and save it at ``path``; True when it did, False when it could
        not (the caller then draws; whatever the painter left at ``path`` is overwritten)."""
        p = self._proc
        try:
            pickle.dump((data, str(path), savefig), p.stdin, protocol=pickle.HIGHEST_PROTOCOL)
            p.stdin.close()
            reply = pickle.load(p.stdout)
        except (OSError, EOFError, pickle.PickleError, ValueError):
            reply = None
        finally:
            self.close()
        return reply == "ok"

    def close(self):
        """End the painter (at once if it is still waiting or drawing)."""
        p = self._proc
        if p.poll() is None:
            p.kill()
        p.wait()
        for f in (p.stdin, p.stdout):
            try:
                f.close()
            except OSError:
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def start(module: str, function: str, warm: str | None = None) -> Painter | None:
    """A painter that has begun importing ``module`` (a module of ``bvp_chute.io``, e.g.
    "bvp_chute.io.census_draw") and calling its ``warm`` function, and will draw with
    ``module.function(data)`` (a matplotlib Figure); None where painters are off or cannot start."""
    if not ENABLED:
        return None
    try:
        proc = subprocess.Popen([sys.executable, os.path.join(_HERE, "painter.py"), module, function, warm or ""],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                start_new_session=True, close_fds=True)
    except OSError:
        return None
    return Painter(proc)


def _stand_ins():
    """``bvp_chute`` and ``bvp_chute.io`` as namespaces on their folders (their ``__init__`` not run)."""
    io_dir = _HERE
    root = os.path.dirname(io_dir)
    for name, folder in (("bvp_chute", root), ("bvp_chute.io", io_dir)):
        mod = types.ModuleType(name)
        mod.__path__ = [folder]
        sys.modules[name] = mod


def serve(module: str, function: str, warm: str = ""):
    """The painter's side (run by :func:`start`): import, warm up, wait for the job, draw, save, answer
    "ok" (or the error's text); a closed stdin before the job ends it quietly."""
    out = sys.stdout.buffer
    try:
        mod = importlib.import_module(module)
        if warm:
            getattr(mod, warm)()
        job = pickle.load(sys.stdin.buffer)
    except EOFError:
        return
    try:
        data, path, savefig = job
        getattr(mod, function)(data).savefig(path, **savefig)
        reply = "ok"
    except Exception as e:            # the caller draws again in its own process and reports it there
        reply = f"{type(e).__name__}: {e}"
    pickle.dump(reply, out)
    out.flush()


if __name__ == "__main__":
    sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != _HERE]     # not this folder's modules
    _stand_ins()
    serve(*sys.argv[1:4])


__all__ = ["ENABLED", "Painter", "serve", "start"]
