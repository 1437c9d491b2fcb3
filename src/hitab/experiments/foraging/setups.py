"""The three box-foraging experiments' set-ups: treatments, comparisons, published findings.

The set-ups are data (``setups.json`` beside this module, with the dissertation's findings for
each comparison and the section they come from); this module reads them into :class:`Setup`
objects whose scenes are the domain's fields (:data:`hitab.domains.foraging.fields.FIELDS`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from importlib import resources
from typing import Any

from hitab.domains.foraging.fields import FIELDS, Field
from hitab.errors import HitabError

DEFAULT_RUNS = 100
"""Runs per treatment in the dissertation."""
DEFAULT_STEPS = 100_000
"""Timesteps per run in the dissertation."""
ABLATION_RUNS = 30
"""Runs per treatment at which the ablation reads its verdicts (``foraging-ablation --runs``'s
default); a report row with fewer is marked *short*: its verdict is provisional."""


@dataclass(frozen=True)
class Treatment:
    """One arm of an experiment.

    Attributes:
        name: label in figures and tables.
        structure: the hierarchy, ``"flat"`` for independent agents or e.g. ``"5x5"``.
        behaviors: ``"trained"`` or ``"hand-coded"``.
    """

    name: str
    structure: str
    behaviors: str


@dataclass(frozen=True)
class Claim:
    """What the dissertation found for one comparison ``(a, b)``, as a checkable claim.

    Attributes:
        better: ``"a"`` or ``"b"``, the treatment it found better.
        significant: True if it reports the difference as significant (or "no contest"),
            None if it does not say.
    """

    better: str
    significant: bool | None

    def verdict(self, diff: float, significant: bool) -> str:
        """``agrees``, ``opposite`` (significant the other way) or ``not significant`` for a
        measured difference ``diff`` (a - b); a claim whose significance the dissertation does
        not state agrees ("agrees (direction)") with a difference of its sign."""
        sign = diff > 0 if self.better == "a" else diff < 0
        if significant:
            return "agrees" if sign else "opposite"
        if self.significant is None and sign and diff != 0:
            return "agrees (direction)"
        return "not significant"


@dataclass(frozen=True)
class Setup:
    """One experiment.

    Attributes:
        name: ``exp1``, ``exp2`` or ``exp3``.
        title: one line for the report.
        field: the scene: agents, the field's size, the boxes (:data:`FIELDS`).
        treatments: the arms.
        comparisons: pairs of treatment names tested at the final step.
        found: what the dissertation found for each comparison, in the same order.
        dissertation: what the dissertation concluded, for the report.
        figure: the dissertation's figure number.
        note: a choice this reproduction made where the dissertation is silent.
        field_name: the key of :attr:`field` in :data:`FIELDS`.
        claims: :attr:`found` as claims, one per comparison.
    """

    name: str
    title: str
    field: Field
    treatments: tuple[Treatment, ...]
    comparisons: tuple[tuple[str, str], ...]
    found: tuple[str, ...]
    dissertation: str
    figure: str
    note: str = ""
    field_name: str = ""
    claims: tuple[Claim, ...] = ()

    @property
    def field_variants(self) -> tuple[str, ...]:
        """The fields this setup can run on: its own and its variants (``exp3-square``)."""
        base = self.name
        return tuple(k for k in FIELDS if k == base or k.startswith(base + "-"))

    def on_field(self, name: str | None) -> Setup:
        """This setup on field ``name`` (one of :attr:`field_variants`; None: its own)."""
        if name is None or name == self.field_name:
            return self
        if name not in self.field_variants:
            raise HitabError(
                f"setup {self.name} has no field {name!r}, expected one of: "
                f"{', '.join(self.field_variants)}"
            )
        return replace(self, field=FIELDS[name], field_name=name)

    @property
    def agents(self) -> int:
        """Number of agents."""
        return self.field.agents

    @property
    def size(self) -> tuple[float, float]:
        """The field's width and height."""
        return self.field.size

    @property
    def boxes(self) -> tuple[int, ...]:
        """The need of each box."""
        return self.field.boxes

    def treatment(self, name: str) -> Treatment:
        """The treatment called ``name``."""
        for t in self.treatments:
            if t.name == name:
                return t
        raise HitabError(
            f"setup {self.name} has no treatment {name!r}, expected one of: "
            f"{', '.join(t.name for t in self.treatments)}"
        )


def _load() -> dict[str, Setup]:
    raw: dict[str, Any] = json.loads(
        resources.files("hitab.experiments.foraging").joinpath("setups.json").read_text()
    )
    return {
        s["name"]: Setup(
            s["name"],
            s["title"],
            FIELDS[s["field"]],
            tuple(Treatment(t["name"], t["structure"], t["behaviors"]) for t in s["treatments"]),
            tuple((a, b) for a, b in s["comparisons"]),
            tuple(s["found"]),
            s["dissertation"],
            s["figure"],
            s["note"],
            s["field"],
            tuple(Claim(c["better"], c["significant"]) for c in s["claims"]),
        )
        for s in raw["setups"]
    }


SETUPS: dict[str, Setup] = _load()
"""The three experiments by name."""

__all__ = [
    "ABLATION_RUNS",
    "DEFAULT_RUNS",
    "DEFAULT_STEPS",
    "SETUPS",
    "Claim",
    "Setup",
    "Treatment",
]
