"""Adding measured files to the catalogue (``workbench datasets add``) and checking a dataset's
files (``workbench datasets check``): each file's SHA-256 against its ``dataset.toml`` and its
parse by the reader of its format (:mod:`workbench.io`), so that nothing a reader refuses ever
enters ``lab_data/``.
"""

from __future__ import annotations

import dataclasses
import datetime
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..errors import InputError, WorkbenchError
from ..io import reader_for
from ..records import Record, sha256_file, write_atomic
from ..tomlfile import read_toml
from .datasets import KINDS, DataFile, Dataset, lab_data_root, load_dataset

#: [[files]] attributes a kind's stage needs and its files cannot carry (``--meta KEY=VALUE``)
KIND_ATTRIBUTES: dict[str, dict[str, str]] = {
    "coupons": {"coupon": "the coupon model it tests, as named in fe_models/coupons (TC0D, TC90D, TC45D, planar)"}}


@dataclasses.dataclass(frozen=True)
class FileCheck(Record):
    path: str
    hash_ok: bool
    parsed: bool
    message: str = ""


def check_dataset(ds: Dataset) -> list[FileCheck]:
    """For each file: does its SHA-256 match dataset.toml, and does its reader parse it?"""
    results = []
    for f in ds.files:
        p = ds.path(f)
        if not p.is_file():
            results.append(FileCheck(f.path, False, False, "file missing"))
            continue
        actual = sha256_file(p)
        ok = actual == f.sha256
        msg = "" if ok else f"sha256 {actual[:12]}... differs from dataset.toml {f.sha256[:12]}..."
        try:
            reader_for(f.attributes.get("format", ds.format))(p, ds)
            parsed = True
        except WorkbenchError as exc:
            parsed, msg = False, (msg + "; " if msg else "") + str(exc)
        results.append(FileCheck(f.path, ok, parsed, msg))
    return results




def _split_meta(meta: dict[str, str]) -> tuple[dict[str, str], dict[str, dict[str, str]]]:
    """``--meta`` pairs -> (each file's [[files]] attributes, dataset tables): ``coupon=TC0D`` is
    a file attribute, ``specimen.width=6 mm`` goes to ``[specimen]`` (also dataset, test, columns)."""
    files: dict[str, str] = {}
    tables: dict[str, dict[str, str]] = {}
    for key, text in meta.items():
        table_name, dot, name = key.partition(".")
        if not dot:
            if key in ("path", "sha256"):
                raise InputError(f"--meta {key}: set by the workbench, not by hand")
            files[key] = text
        elif table_name in ("dataset", "specimen", "test", "columns") and name:
            if table_name == "dataset" and name in ("synthetic", "format"):
                raise InputError(f"--meta {key}: set by the workbench from the kind and the files")
            tables.setdefault(table_name, {})[name] = text
        else:
            raise InputError(f"--meta {key}: expected NAME (a file attribute) or "
                             f"dataset|specimen|test|columns.NAME")
    return files, tables


def _parsed_summary(record) -> dict[str, Any]:
    """What the reader made of a file, SI with units in the names, for its [[files]] entry."""
    out: dict[str, Any] = {"record": type(record).__name__}
    for f in dataclasses.fields(record):
        v = getattr(record, f.name)
        if isinstance(v, str) and f.name != "path" and v:
            out[f.name] = v
        elif isinstance(v, (float, int)) and not isinstance(v, bool) and np.isfinite(v):
            out[f.name] = float(v)
        elif isinstance(v, np.ndarray) and "samples" not in out:
            out["samples"] = int(len(v))
    if isinstance(getattr(record, "file_units", None), dict):
        out["file_units"] = dict(record.file_units)
    return out


def add_files(kind: str, files, tire: str, meta: dict[str, str] | None = None,
              root: str | Path | None = None) -> Dataset:
    """Copy measured files into ``lab_data/<tire>/<kind>/`` and list them in its dataset.toml.

    Each file is copied byte for byte (the original is only read) into a staging folder, its
    copy's SHA-256 checked against the original, and parsed by the reader of the kind
    (:data:`KINDS`) with the dataset.toml it will have; only when every file parses are the
    copies moved in and dataset.toml written (atomically). Refused with one line, leaving
    nothing behind: an unknown kind or tire, a missing or unreadable file, a name or the same
    bytes already in the dataset, a measured file into a synthetic dataset or the reverse.
    ``synthetic`` is false unless the files declare themselves generated (a tensile header
    ``Synthetic,true``, a TTC title saying SYNTHETIC): the dataset then says so, honestly.
    """
    if kind not in KINDS:
        raise InputError(f"unknown dataset kind '{kind}' (known: {', '.join(KINDS)})")
    base = lab_data_root(root)
    tire_dir = base / tire
    if not tire_dir.is_dir():
        raise InputError(f"no tire '{tire}' in {base} (scaffold it with `workbench datasets new-tire {tire}`)")
    sources = [Path(f) for f in files]
    if not sources:
        raise InputError("no files given")
    file_attrs, tables = _split_meta(dict(meta or {}))
    for key, what in KIND_ATTRIBUTES.get(kind, {}).items():
        if key not in file_attrs:
            raise InputError(f"{kind} files need --meta {key}=...: {what}")
    folder = tire_dir / kind
    toml_path = folder / "dataset.toml"
    old = read_toml(toml_path) if toml_path.is_file() else {}
    existing = load_dataset(toml_path, base) if old else None
    known_hash = {f.sha256: f.path for f in existing.files} if existing else {}
    names: set[str] = set()
    digests = []
    for s in sources:
        if not s.is_file():
            raise InputError("file not found" if not s.exists() else "not a file", path=s)
        if s.name == "dataset.toml" or s.name.startswith("."):
            raise InputError("not a data file name", path=s)
        if s.name in names or (folder / s.name).exists():
            raise InputError(f"a file named '{s.name}' is already in {tire}/{kind}", path=s)
        digest = sha256_file(s)
        if digest in known_hash:
            raise InputError(f"same bytes as '{known_hash[digest]}', already in {tire}/{kind}", path=s)
        names.add(s.name)
        known_hash[digest] = s.name
        digests.append(digest)
    now = datetime.datetime.now(datetime.timezone.utc)
    head = dict(old.get("dataset", {})) or {
        "title": f"{tire} {kind.replace('_', ' ')}", "synthetic": False,
        "source": "measured; files added with `workbench datasets add`",
        "format": KINDS[kind]}   # no date: the test's date is the lab's to give (dataset.date=...)
    for name, text in tables.pop("dataset", {}).items():
        if existing and head.get(name, text) != text:
            raise InputError(f"--meta dataset.{name}: the dataset says '{head[name]}'", path=toml_path)
        head[name] = text
    merged = {k: dict(old.get(k, {})) for k in ("specimen", "test", "columns")}
    for table_name, pairs in tables.items():
        for name, text in pairs.items():
            if existing and merged[table_name].get(name, text) != text:
                raise InputError(f"--meta {table_name}.{name}: the dataset says "
                                 f"'{merged[table_name][name]}'", path=toml_path)
            merged[table_name][name] = text
    stamp = now.isoformat(timespec="seconds")
    entries = [dict(path=s.name, **file_attrs, added_from=str(s.resolve()), added=stamp, sha256=d)
               for s, d in zip(sources, digests)]
    staging = Path(tempfile.mkdtemp(prefix=f".add-{kind}-", dir=tire_dir))
    made_folder, moved = not folder.exists(), []
    try:
        probe = Dataset(id=f"{tire}/{kind}", root=str(staging), title=head["title"],
                        synthetic=bool(head["synthetic"]), source=head["source"], format=head["format"],
                        date=str(head.get("date", "")), **merged,
                        files=tuple(DataFile(e["path"], e["sha256"], {k: v for k, v in e.items()
                                                                      if k not in ("path", "sha256")})
                                    for e in entries))
        claims = []
        for s, e in zip(sources, entries):
            copy = staging / e["path"]
            shutil.copyfile(s, copy)
            if sha256_file(copy) != e["sha256"]:
                raise InputError("the copy's bytes differ from the original's", path=s)
            try:
                record = reader_for(head["format"])(copy, probe)
            except WorkbenchError as exc:
                raise InputError(f"not accepted into {tire}/{kind}: {str(exc).replace(str(copy), s.name)}",
                                 path=s) from None
            claims.append(bool(getattr(record, "synthetic", False) or
                               getattr(getattr(record, "provenance", None), "synthetic", False)))
            e["parsed"] = _parsed_summary(record)
        synthetic = bool(existing.synthetic) if existing else claims[0]
        if any(c != synthetic for c in claims):
            which = "synthetic" if synthetic else "measured"
            raise InputError(f"{tire}/{kind} would mix generated and measured files (it is {which}); "
                             f"give each its own dataset")
        head["synthetic"] = synthetic
        if synthetic and not existing:
            head["source"] = "files that declare themselves synthetic (generated), added with " \
                             "`workbench datasets add`"
        folder.mkdir(exist_ok=True)
        for e in entries:
            target = folder / e["path"]
            os.replace(staging / e["path"], target)
            moved.append(target)
        doc = {"dataset": head, **{k: v for k, v in merged.items() if v},
               **{k: v for k, v in old.items() if k not in ("dataset", "specimen", "test", "columns", "files")},
               "files": [*old.get("files", []), *entries]}
        write_atomic(toml_path, tomli_w.dumps(doc))
    except BaseException:
        for target in moved:
            target.unlink(missing_ok=True)
        if made_folder and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
        raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return load_dataset(toml_path, base)
