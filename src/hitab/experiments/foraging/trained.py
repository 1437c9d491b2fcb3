"""The experiments' trained behaviors: trained once per controllers' design and training seed,
kept in the results folder, and reused by every later run of the same folder.

Training every foraging behavior takes from half a minute on a quiet two-core machine to ten on
a loaded one, so an experiment that resumes (or another setup of the same folder) reads the
behaviors the folder already holds instead of training them again: ``behaviors.json`` for the
default design, ``behaviors.<design>.json`` for another (:func:`behaviors_path`). A file is
reused only if it records the same training seed and holds behaviors made for the same design;
otherwise (or with ``retrain``) the behaviors are trained and the file is written. The world
rules (:class:`~hitab.domains.foraging.rules.Rules`) do not enter: every behavior is trained in
the trainer's scenes under the default rules, and the rules apply to the experiments' runs.

The training seed is kept beside the behaviors in the file (``"train_seed"``), not in
:meth:`ForagingBehaviors.to_dict`, so the behaviors' digest, which keys the stored runs, is the
same whether or not a file records it.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

from hitab.domains.foraging.design import Design
from hitab.domains.foraging.teams import ForagingBehaviors
from hitab.errors import HitabError


def slug(changes: str) -> str:
    """A file-name form of options such as ``gather=join,leave=100``: ``gather-join_leave-100``."""
    return changes.replace("=", "-").replace(",", "_").replace("/", "-")


def behaviors_path(folder: Path, design: Design) -> Path:
    """Where ``folder`` keeps the trained behaviors of ``design``."""
    changes = design.changes
    return folder / ("behaviors.json" if not changes else f"behaviors.{slug(changes)}.json")


def read_behaviors(path: Path) -> tuple[ForagingBehaviors, int | None]:
    """The behaviors saved in ``path`` and the training seed it records (None if it records
    none), or :class:`HitabError` naming what is wrong with the file."""
    try:
        data = json.loads(path.read_text())
        seed = data.get("train_seed")
        return ForagingBehaviors.from_dict(data), seed if isinstance(seed, int) else None
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise HitabError(f"{path}: not a file of trained foraging behaviors ({e})") from e


def write_behaviors(path: Path, behaviors: ForagingBehaviors, train_seed: int) -> None:
    """Save ``behaviors`` with the training seed that made them."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({**behaviors.to_dict(), "train_seed": train_seed}) + "\n")


def trained_behaviors(
    folder: Path,
    design: Design,
    train_seed: int,
    *,
    retrain: bool = False,
    log: Callable[[str], None] = print,
) -> tuple[ForagingBehaviors, Path, bool]:
    """The behaviors of ``design`` trained with ``train_seed``: from ``folder`` if it holds
    them, else trained now and saved there.

    Returns:
        the behaviors, their file, and whether they were trained now.
    """
    from hitab.domains.foraging.training import train_behaviors

    path = behaviors_path(folder, design)
    if path.exists() and not retrain:
        kept, seed = read_behaviors(path)
        if kept.design == design and seed == train_seed:
            log(f"reusing the trained behaviors of {path} (train seed {seed}, {design.label})")
            return kept, path, False
        why = f"design {kept.design.label}" if kept.design != design else f"train seed {seed}"
        log(f"{path} holds behaviors of {why}: training again")
    t0 = time.perf_counter()
    log(f"training the behaviors (seed {train_seed}, design {design.label}) ...")
    behaviors = train_behaviors(train_seed, design=design)
    log(f"trained in {time.perf_counter() - t0:.0f} s")
    write_behaviors(path, behaviors, train_seed)
    return behaviors, path, True


__all__ = ["behaviors_path", "read_behaviors", "slug", "trained_behaviors", "write_behaviors"]
