"""The model: features, behaviors, targets and automata (pure: no I/O, no UI)."""

from hitab.model.automaton import (
    START,
    Automaton,
    Catalog,
    ClassifierSpec,
    Example,
    State,
    StateKind,
    Vocabulary,
)
from hitab.model.behaviors import BasicBehavior, FunctionBehavior, TargetSpec
from hitab.model.features import Column, Domain, FeatureKind, FeatureSpec
from hitab.model.refs import Ref

__all__ = [
    "START",
    "Automaton",
    "BasicBehavior",
    "Catalog",
    "ClassifierSpec",
    "Column",
    "Domain",
    "Example",
    "FeatureKind",
    "FeatureSpec",
    "FunctionBehavior",
    "Ref",
    "State",
    "StateKind",
    "TargetSpec",
    "Vocabulary",
]
