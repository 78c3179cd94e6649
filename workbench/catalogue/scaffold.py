"""Scaffolding a new tire (``workbench datasets new-tire``): an empty data folder per dataset
kind under ``lab_data/<name>/``, and ``fe_models/<name>/`` copied from a template tire with every
value of the template marked ESTIMATE (a value of another tire is an estimate for this one)
until the lab replaces it with its own measurement.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from pathlib import Path

from ..errors import InputError
from .datasets import KINDS, REPOSITORY, lab_data_root

#: the model definition a new tire starts from (``workbench datasets new-tire``)
TEMPLATE_TIRE = "hoosier_lc0"
#: tire.toml tables of numerical choices and card references, not values of the tire
_NOT_ESTIMATES = frozenset({"mesh", "regions", "profile"})
#: tire.toml entries of the template tire alone, not copied: its weighed mass and the study's
#: published results for it (a mass check or a comparison against another tire's is no estimate)
_NOT_COPIED = frozenset({("tire", "weighed"), ("published", None)})


def _mark_estimates(text: str, name: str, template: str) -> str:
    """The template's tire.toml with every value of the tire marked ESTIMATE (a value of another
    tire is an estimate for this one) and ``[tire] name`` set; the template's header comment
    dropped."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if line.strip() and not line.startswith("#")), 0)
    out = [f"# {name}: the FE tire model definition, scaffolded by `workbench datasets new-tire` from",
           f"# fe_models/{template}/tire.toml. Every value below is still {template}'s and so an ESTIMATE",
           "# for this tire, marked on its line: replace each with this tire's measurement (dimensions,",
           "# thicknesses, cord angle; material cards in materials/) and check with `workbench tire mass`.",
           ""]
    section = ""
    for line in lines[start:]:
        head = re.match(r"\s*\[([^\]]+)\]", line)
        if head:
            section = head.group(1).strip()
        key = re.match(r"\s*([A-Za-z0-9_]+)\s*=", line)
        if (section, None) in _NOT_COPIED or (key and not head and (section, key.group(1)) in _NOT_COPIED):
            continue
        if not key or head:
            out.append(line)
            continue
        if section == "tire" and key.group(1) == "name":
            out.append(f'name = "{name}"')
            continue
        code, hash_, comment = _split_comment(line)
        if "ESTIMATE" in comment or section in _NOT_ESTIMATES or code.rstrip().endswith('.toml"'):
            # numerical choices (mesh, pieces) and references to cards are not the tire's values
            out.append(line)
        elif hash_:
            out.append(f"{code}# ESTIMATE ({template} value): {comment.strip()}")
        else:
            out.append(f"{code.rstrip()}  # ESTIMATE ({template} value)")
    return "\n".join(out) + "\n"


def _split_comment(line: str) -> tuple[str, str, str]:
    """(code, '#' or '', comment) of a TOML line; a '#' inside a quoted string is not a comment."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            return line[:i], "#", line[i + 1:]
    return line, "", ""


def new_tire(name: str, lab_data: str | Path | None = None, fe_models: str | Path | None = None,
             template: str | Path | None = None) -> dict[str, str]:
    """Scaffold a tire: ``lab_data/<name>/<kind>/`` for every kind, and ``fe_models/<name>/``
    (tire.toml and materials/) copied from the template tire with every value marked ESTIMATE.

    ``lab_data`` and ``fe_models`` are created when named and missing; by default the lab-data
    root is :func:`lab_data_root`'s and the models sit in ``fe_models`` beside it. Nothing is
    overwritten: an existing tire of that name is an InputError. Returns the two folders.
    """
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
        raise InputError(f"tire name '{name}': letters, digits, '_', '-', '.' (a folder name)")
    if lab_data is not None:
        Path(lab_data).mkdir(parents=True, exist_ok=True)
    lab = lab_data_root(lab_data)
    models = Path(fe_models).resolve() if fe_models is not None else lab.parent / "fe_models"
    src = Path(template) if template is not None else next(
        (d for d in (models / TEMPLATE_TIRE, REPOSITORY / "fe_models" / TEMPLATE_TIRE)
         if (d / "tire.toml").is_file()), None)
    if src is None or not (src / "tire.toml").is_file():
        raise InputError(f"no template tire.toml for new-tire (looked for {TEMPLATE_TIRE} in {models})")
    for folder in (lab / name, models / name):
        if folder.exists():
            raise InputError(f"tire '{name}' exists already", path=folder)
    models.mkdir(parents=True, exist_ok=True)
    made = []
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".new-{name}-", dir=models))
        made.append(staging)
        shutil.copytree(src, staging / "model", ignore=shutil.ignore_patterns("*.tmp", ".*"))
        model = staging / "model"
        (model / "tire.toml").write_text(_mark_estimates((src / "tire.toml").read_text(), name, src.name))
        for card in sorted(model.glob("materials/*.toml")):
            card.write_text(f"# ESTIMATE: {src.name}'s card, copied by `workbench datasets new-tire`; "
                            f"replace it with this tire's fit\n" + card.read_text())
        (lab / name).mkdir()
        made.append(lab / name)
        for kind in KINDS:
            (lab / name / kind).mkdir()
        model.rename(models / name)
    except BaseException:
        for folder in reversed(made):
            shutil.rmtree(folder, ignore_errors=True)
        raise
    shutil.rmtree(staging, ignore_errors=True)
    return {"lab_data": str(lab / name), "fe_models": str(models / name)}
