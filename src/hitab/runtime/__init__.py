"""Running automata: the vectorised runtime and the per-agent reference interpreter."""

from hitab.runtime.base import Runtime, StepRecord
from hitab.runtime.program import Program
from hitab.runtime.reference import ReferenceInterpreter
from hitab.runtime.vectorised import VectorisedRuntime

__all__ = ["Program", "ReferenceInterpreter", "Runtime", "StepRecord", "VectorisedRuntime"]
