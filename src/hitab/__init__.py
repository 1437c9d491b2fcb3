"""hitab: Hierarchical Training of Agent Behaviors.

Train agent behaviors by demonstration: a behavior is a hierarchical finite-state automaton
whose transitions are learned from the examples a demonstrator makes by driving an agent.
Everything a first program needs is importable from here::

    from hitab import Automaton, Catalog, Example, Ref, State, StateKind, Testbed, VectorisedRuntime

The subpackages, lowest layer first: :mod:`hitab.model` (automata, features, behaviors, worlds,
the JSON document), :mod:`hitab.learn` (transition classifiers, unlearning),
:mod:`hitab.runtime` (the vectorised runtime and the reference interpreter),
:mod:`hitab.training` (sessions, teachers, the SQLite library), :mod:`hitab.teams` (controller
hierarchies), :mod:`hitab.domains` (the worlds); :mod:`hitab.experiments`, :mod:`hitab.app` (the
web trainer) and :mod:`hitab.cli` sit on top. Only the names listed in ``__all__`` here and in
each subpackage's ``__init__`` are the public interface; modules named with a leading
underscore are internal.
"""

from hitab.domains import DomainSpec, WorldCheckError, all_domains, check_world, get_domain
from hitab.domains.foraging import Foraging
from hitab.domains.keepaway import Keepaway
from hitab.domains.servo import Servo
from hitab.domains.testbed import Testbed
from hitab.errors import DefinitionError, FormatError, HitabError, NotFittedError
from hitab.learn import (
    C45,
    KNN,
    SVM,
    TransitionClassifier,
    check_spec,
    fit_transitions,
    make_classifier,
)
from hitab.learn.checks import ClassifierCheckError, check_classifier
from hitab.model import (
    START,
    Automaton,
    BasicBehavior,
    Catalog,
    ClassifierSpec,
    Column,
    Domain,
    Example,
    FeatureKind,
    FeatureSpec,
    FunctionBehavior,
    Ref,
    State,
    StateKind,
    TargetSpec,
    Vocabulary,
)
from hitab.model.document import dumps, loads, parse, to_document
from hitab.model.world import SUPERIOR_TARGET, Camera, Drawing, World
from hitab.runtime import Program, ReferenceInterpreter, Runtime, StepRecord, VectorisedRuntime
from hitab.runtime.policies import Decision, HandCoded, Script, install_hand_coded
from hitab.teams import ControllerSpec, Hierarchy, TeamSession, parse_structure, team_library
from hitab.training import (
    Curriculum,
    Database,
    FunctionTeacher,
    Lesson,
    Library,
    Mode,
    SampleCounts,
    ScriptTeacher,
    Teacher,
    TrainingSession,
    View,
    coach,
    run_teacher,
    trim,
)

__version__ = "0.1.0"

__all__ = [
    "C45",
    "KNN",
    "START",
    "SUPERIOR_TARGET",
    "SVM",
    "Automaton",
    "BasicBehavior",
    "Camera",
    "Catalog",
    "ClassifierCheckError",
    "ClassifierSpec",
    "Column",
    "ControllerSpec",
    "Curriculum",
    "Database",
    "Decision",
    "DefinitionError",
    "Domain",
    "DomainSpec",
    "Drawing",
    "Example",
    "FeatureKind",
    "FeatureSpec",
    "Foraging",
    "FormatError",
    "FunctionBehavior",
    "FunctionTeacher",
    "HandCoded",
    "Hierarchy",
    "HitabError",
    "Keepaway",
    "Lesson",
    "Library",
    "Mode",
    "NotFittedError",
    "Program",
    "Ref",
    "ReferenceInterpreter",
    "Runtime",
    "SampleCounts",
    "Script",
    "ScriptTeacher",
    "Servo",
    "State",
    "StateKind",
    "StepRecord",
    "TargetSpec",
    "Teacher",
    "TeamSession",
    "Testbed",
    "TrainingSession",
    "TransitionClassifier",
    "VectorisedRuntime",
    "View",
    "Vocabulary",
    "World",
    "WorldCheckError",
    "__version__",
    "all_domains",
    "check_classifier",
    "check_spec",
    "check_world",
    "coach",
    "dumps",
    "fit_transitions",
    "get_domain",
    "install_hand_coded",
    "loads",
    "make_classifier",
    "parse",
    "parse_structure",
    "run_teacher",
    "team_library",
    "to_document",
    "trim",
]
