"""The front door: the public names, and what importing and using the core needs.

Mesa's ``test_import_namespace`` in spirit: the public namespace changes only on purpose, and a
user who installed hitab without extras can learn and run automata (the README example)
without the trainer's server stack, Dask or matplotlib.
"""

from __future__ import annotations

import importlib
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import hitab

PUBLIC = {
    # the model
    "Automaton", "State", "StateKind", "START", "Example", "Ref", "Catalog", "Vocabulary",
    "ClassifierSpec", "FeatureSpec", "FeatureKind", "Domain", "Column", "BasicBehavior",
    "FunctionBehavior", "TargetSpec", "World", "Drawing", "Camera", "SUPERIOR_TARGET",
    "dumps", "loads", "parse", "to_document",
    # errors
    "HitabError", "DefinitionError", "FormatError", "NotFittedError",
    # learning
    "C45", "KNN", "SVM", "TransitionClassifier", "make_classifier", "check_spec",
    "fit_transitions", "check_classifier", "ClassifierCheckError",
    # running
    "VectorisedRuntime", "ReferenceInterpreter", "Runtime", "StepRecord", "Program",
    "Script", "Decision", "HandCoded", "install_hand_coded",
    # training
    "TrainingSession", "Mode", "Library", "Database", "SampleCounts", "Teacher",
    "FunctionTeacher", "ScriptTeacher", "View", "run_teacher", "coach", "Curriculum", "Lesson",
    "trim",
    # teams
    "Hierarchy", "ControllerSpec", "TeamSession", "team_library", "parse_structure",
    # domains
    "DomainSpec", "all_domains", "get_domain", "check_world", "WorldCheckError",
    "Testbed", "Servo", "Foraging", "Keepaway",
    "__version__",
}  # fmt: skip


def test_public_namespace_is_exactly_the_documented_one() -> None:
    assert set(hitab.__all__) == PUBLIC
    for name in hitab.__all__:
        assert hasattr(hitab, name), name


@pytest.mark.parametrize(
    "package",
    ["model", "learn", "runtime", "training", "teams", "domains"],
)
def test_subpackages_export_what_they_list(package: str) -> None:
    module = importlib.import_module(f"hitab.{package}")
    names = module.__all__
    assert len(set(names)) == len(names)
    for name in names:
        assert hasattr(module, name), f"hitab.{package}.{name}"


def test_subpackages_stay_reachable() -> None:
    """No front-door name shadows a subpackage (``hitab.domains`` must stay the package)."""
    for package in ("model", "learn", "runtime", "training", "teams", "domains"):
        assert getattr(hitab, package).__name__ == f"hitab.{package}"


# Not pydantic: the command line's Typer depends on it.
BLOCKED = ("fastapi", "uvicorn", "starlette", "websockets", "dask", "distributed", "matplotlib",
           "playwright")  # fmt: skip

_BLOCKER = """
import importlib.abc, sys
BLOCKED = {blocked!r}
class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked by the test)")
        return None
sys.meta_path.insert(0, Refuse())
"""


def test_the_core_runs_without_the_optional_dependencies() -> None:
    """``pip install .`` without extras: the README example learns and runs with the server
    stack, Dask and matplotlib made unimportable."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    example = readme.split("```python\n", 1)[1].split("```", 1)[0]
    script = (
        _BLOCKER.format(blocked=BLOCKED)
        + textwrap.dedent(
            """
        import hitab
        import hitab.cli  # the command line's core commands need none of them either
        """
        )
        + example
        + "\nassert team.world.t == 300\nprint('ok')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith("ok")


def test_the_blocker_blocks() -> None:
    """The previous test can fail: importing the trainer under the blocker fails."""
    script = _BLOCKER.format(blocked=BLOCKED) + "import hitab.app.server\n"
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert done.returncode != 0
    assert "blocked by the test" in done.stderr


def test_serve_without_the_app_extra_names_it() -> None:
    script = _BLOCKER.format(blocked=BLOCKED) + textwrap.dedent(
        """
        import sys
        from hitab.cli import main
        sys.argv = ["hitab", "serve"]
        main()
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 1
    assert "needs hitab's 'app' extra" in done.stderr
    assert "Traceback" not in done.stderr
