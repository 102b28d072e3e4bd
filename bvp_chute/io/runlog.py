"""What a command wrote into its output folder, and whether it finished: ``run.json``.

Every ``chute`` command that writes into ``--out DIR`` owns what it writes there:

* before it writes, it removes the files its own previous run in ``DIR`` recorded (and only
  those: nothing else in the folder is touched), so a folder never mixes two runs;
* it records in ``DIR/run.json`` the command, its arguments, the package version and git
  commit, the start and end times, the files it wrote and its state: ``running`` while it
  runs, then ``complete`` (with the exit code) or ``interrupted`` (Ctrl-C).

Files under hidden folders (``.cache``, the reproduce cache) are neither recorded nor removed.
"""
from __future__ import annotations

import datetime
import functools
import json
import os
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

RUN_FILE = "run.json"


def package_version() -> str:
    try:
        return version("bvp_chute")
    except PackageNotFoundError:
        return "unknown (not installed)"


@functools.lru_cache(maxsize=1)
def git_commit() -> str | None:
    """The commit of the checkout the package runs from (with ``+dirty`` if it has changes), or None."""
    here = Path(__file__).resolve().parents[2]
    if not (here / ".git").exists():
        return None
    try:
        sha = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return (sha + ("+dirty" if dirty else "")) or None


def provenance() -> dict:
    """``{"version": ..., "commit": ...}``: recorded in every summary and run.json."""
    return {"version": package_version(), "commit": git_commit()}


def _now() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _files_since(out: Path, t0: float) -> list:
    found = []
    for root, dirs, files in os.walk(out):
        dirs[:] = [d for d in dirs if not d.startswith(".")]
        for f in files:
            p = Path(root) / f
            if f == RUN_FILE and p.parent == out:
                continue
            try:
                if p.stat().st_mtime >= t0:
                    found.append(p.relative_to(out).as_posix())
            except OSError:
                pass
    return sorted(found)


class RunFolder:
    """The output folder of one command run (module docstring)."""

    def __init__(self, out: Path, command: str, argv):
        self.out, self.command, self.argv = Path(out), command, list(argv)
        self.record = None
        self.t0 = None

    def previous(self) -> dict | None:
        p = self.out / RUN_FILE
        try:
            return json.loads(p.read_text())
        except (OSError, ValueError):
            return None

    def start(self) -> "RunFolder":
        """Remove the previous run's files, then write run.json with state ``running``."""
        self.out.mkdir(parents=True, exist_ok=True)
        prev = self.previous()
        if prev:
            for rel in prev.get("files", []):
                p = (self.out / rel)
                if p.is_file() and self.out.resolve() in p.resolve().parents:
                    p.unlink()
            for rel in sorted({str(Path(r).parent) for r in prev.get("files", [])}, key=len, reverse=True):
                d = self.out / rel
                if rel != "." and d.is_dir() and not any(d.iterdir()):
                    d.rmdir()
        self.t0 = datetime.datetime.now().timestamp() - 1.0      # mtime resolution of some file systems
        self.record = {"command": self.command, "argv": self.argv, **provenance(), "started": _now(),
                       "ended": None, "state": "running", "exit_code": None, "files": []}
        self._write()
        return self

    def finish(self, state: str, exit_code: int | None) -> dict:
        self.record.update(ended=_now(), state=state, exit_code=exit_code, files=_files_since(self.out, self.t0))
        self._write()
        return self.record

    def _write(self):
        (self.out / RUN_FILE).write_text(json.dumps(self.record, indent=2) + "\n")


__all__ = ["RUN_FILE", "RunFolder", "git_commit", "package_version", "provenance"]
