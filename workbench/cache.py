"""Stage results cached by the hashes of their inputs.

``workbench reproduce`` with nothing changed re-renders the report from here in seconds; a
changed input re-runs only the stages that read it and those downstream. A stage's key is the
SHA-256 of a plain JSON document of everything its result depends on:

* the stage's name and the workbench (version number and a digest of its source files: a code
  change is a changed input);
* the digest of each dataset it reads (:func:`workbench.catalogue.datasets.dataset_digest`:
  dataset.toml and the bytes of every file, which must match their recorded SHA-256);
* the digest of each model folder it reads under ``fe_models`` (tire.toml, coupon models, cards);
* the keys of the upstream stages whose results it takes (absent ones as ``null``);
* the lab-data, model and report roots (results name files by path).

An entry is a folder ``<cache>/<stage>/<key>/`` with ``result.pickle`` (the stage's
:class:`~workbench.stages.base.StageOutput`) and ``files/``: every file the stage wrote into the
report folder (figures, material card, .tir), restored byte for byte on a hit, so the page and
``results.json`` come out as the run wrote them. An entry is written into a temporary folder and
renamed into place: an interrupted run leaves no half-written entry. The cache of a report
folder is its ``.cache/`` (git-ignored with ``reports/``); it holds the last few entries per stage.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import pickle
import shutil
from pathlib import Path
from typing import Any

from . import __version__

#: entries kept per stage (the newest by time of writing); older ones are removed
KEEP_PER_STAGE = 3
#: files of the report folder that are the page itself, not a stage's output
_REPORT_FILES = frozenset({"index.html", "results.json"})
_CACHE_DIR = ".cache"


def digest_json(document: Any) -> str:
    """SHA-256 of a plain document as sorted-key JSON."""
    return hashlib.sha256(json.dumps(document, sort_keys=True, allow_nan=False).encode()).hexdigest()


def tree_digest(folder: str | Path) -> str | None:
    """SHA-256 over the relative paths and bytes of every file below ``folder`` (dotfiles,
    ``__pycache__`` and ``*.pyc`` left out); None for a missing folder."""
    folder = Path(folder)
    if not folder.is_dir():
        return None
    h = hashlib.sha256()
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder)
        if not p.is_file() or any(part.startswith(".") or part == "__pycache__" for part in rel.parts) \
                or p.suffix == ".pyc":
            continue
        h.update(f"{rel.as_posix()}\0{hashlib.sha256(p.read_bytes()).hexdigest()}\n".encode())
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """``<version>+<digest of the package's .py files>``: the code that computed a result."""
    return f"{__version__}+{tree_digest(Path(__file__).resolve().parent)[:16]}"


def snapshot(outdir: Path) -> dict[str, tuple[int, int, int]]:
    """(mtime_ns, size, inode) of every file in a report folder, but the cache and the page."""
    out = {}
    if not outdir.is_dir():
        return out
    for p in outdir.rglob("*"):
        rel = p.relative_to(outdir).as_posix()
        if p.is_file() and not rel.startswith(f"{_CACHE_DIR}/") and rel not in _REPORT_FILES \
                and not p.name.startswith("."):
            st = p.stat()
            out[rel] = (st.st_mtime_ns, st.st_size, st.st_ino)
    return out


class StageCache:
    """The cache of one report folder: ``load`` a stage's result by key, ``store`` a new one."""

    def __init__(self, outdir: str | Path):
        self.outdir = Path(outdir)
        self.root = self.outdir / _CACHE_DIR

    def load(self, stage: str, key: str):
        """The cached result of ``stage`` under ``key`` with its files restored, or None."""
        entry = self.root / stage / key
        try:
            result = pickle.loads((entry / "result.pickle").read_bytes())
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
            return None
        files = entry / "files"
        for src in sorted(files.rglob("*")) if files.is_dir() else ():
            if src.is_file():
                target = self.outdir / src.relative_to(files)
                target.parent.mkdir(parents=True, exist_ok=True)
                tmp = target.with_name(f".{target.name}.tmp")
                shutil.copyfile(src, tmp)
                tmp.replace(target)
        os.utime(entry)          # newest use: kept by the pruning
        return result

    def store(self, stage: str, key: str, result, before: dict[str, tuple[int, int, int]]) -> str | None:
        """Store ``result`` and the files the stage wrote (changed since ``before``, a
        :func:`snapshot`); returns None, or why the result cannot be cached."""
        try:
            blob = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            return f"its result does not pickle ({exc})"
        after = snapshot(self.outdir)
        written = sorted(rel for rel, st in after.items() if before.get(rel) != st)
        folder = self.root / stage
        folder.mkdir(parents=True, exist_ok=True)
        self._clean_temporaries(folder)
        tmp = folder / f".tmp-{os.getpid()}-{key}"
        shutil.rmtree(tmp, ignore_errors=True)
        try:
            (tmp / "files").mkdir(parents=True)
            for rel in written:
                target = tmp / "files" / rel
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(self.outdir / rel, target)
            (tmp / "result.pickle").write_bytes(blob)
            final = folder / key
            shutil.rmtree(final, ignore_errors=True)
            try:
                tmp.rename(final)
            except OSError:        # another run stored the same key meanwhile: theirs is as good
                pass
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        self._prune(folder)
        return None

    @staticmethod
    def _clean_temporaries(folder: Path) -> None:
        """Remove temporary entries of runs that died (their process is gone)."""
        for tmp in folder.glob(".tmp-*"):
            pid = tmp.name.split("-")[1]
            try:
                os.kill(int(pid), 0)
            except (ValueError, ProcessLookupError):
                shutil.rmtree(tmp, ignore_errors=True)
            except PermissionError:
                pass

    @staticmethod
    def _prune(folder: Path) -> None:
        entries = sorted((p for p in folder.iterdir() if p.is_dir() and not p.name.startswith(".")),
                         key=lambda p: p.stat().st_mtime_ns, reverse=True)
        for old in entries[KEEP_PER_STAGE:]:
            shutil.rmtree(old, ignore_errors=True)
