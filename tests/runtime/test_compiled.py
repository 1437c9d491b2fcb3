"""The compiled backend's pieces: backend choice, the domain rule, kernel modules on disk, the
arctan2 loop, and what falls back to numpy."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hitab.domains.servo.world import Servo
from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog, Example, State, StateKind
from hitab.model.features import Domain
from hitab.model.refs import Ref
from hitab.runtime import VectorisedRuntime
from hitab.runtime import jit as jit_module
from hitab.runtime.backend import available_backends, resolve_backend
from hitab.testing import random_library

needs_numba = pytest.mark.skipif(
    "numba" not in available_backends(), reason="the compiled backend cannot run here"
)


def test_backend_choice(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("HITAB_BACKEND", raising=False)
    assert resolve_backend() == available_backends()[0]
    assert resolve_backend("numpy") == "numpy"
    monkeypatch.setenv("HITAB_BACKEND", "numpy")
    assert resolve_backend() == "numpy"
    case = random_library(Testbed.VOCABULARY, 1, depth=2)
    assert VectorisedRuntime(Testbed(2, 0), case.root, case.catalog).backend == "numpy"
    with pytest.raises(HitabError, match="unknown backend 'cuda', expected one of: numba, numpy"):
        resolve_backend("cuda")


def test_numba_unavailable_is_said(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without Numba the numpy backend runs, and asking for numba says why it cannot."""
    from hitab.runtime import backend

    monkeypatch.setattr(backend, "unavailable", lambda: "numba cannot be imported (ImportError: x)")
    monkeypatch.delenv("HITAB_BACKEND", raising=False)
    assert backend.resolve_backend() == "numpy"
    assert backend.available_backends() == ("numpy",)
    with pytest.raises(HitabError, match=r"cannot run here: numba cannot be imported"):
        backend.resolve_backend("numba")


@needs_numba
def test_the_kernel_domain_rule_is_domain_contains() -> None:
    from hitab.runtime import kernels

    values = np.array([0.0, -0.0, 1.0, 0.5, 0.7, 2.0, 3.0, 2.9999, -1.0, 1e300, np.nan, np.inf])
    for domain, code in [
        (Domain.boolean(), kernels.BOOLEAN),
        (Domain.categorical(["a", "b", "c"]), kernels.CATEGORICAL),
        (Domain.continuous(0.0, 1.0), kernels.CONTINUOUS),
    ]:
        want = domain.contains(values)
        got = [kernels.contains(code, domain.n_values, float(v)) for v in values]
        np.testing.assert_array_equal(want, got, err_msg=str(domain.kind))
    period = 2 * np.pi
    wrapped = [kernels.normalise(period, float(v)) for v in [*values, -1e-20, 7.0]]
    want = Domain.toroidal(period).normalise(np.array([*values, -1e-20, 7.0]))
    np.testing.assert_array_equal(want, wrapped)


@needs_numba
def test_the_kernel_clip_is_numpys() -> None:
    """``kernels.clip`` gives ``np.clip``'s bits: signed zeros at a bound, NaN, and bounds in
    either order (it used to give ``+0.0`` for ``clip(-0.0, 0.0, 1.0)``)."""
    from hitab.runtime.kernels import clip

    values = np.array([-2.0, -0.0, 0.0, 0.5, 1.0, 3.0, -1e300, 1e300, np.inf, -np.inf, np.nan])
    for lo, hi in [(0.0, 1.0), (-0.0, 0.0), (0.0, -0.0), (-1.0, 2.5), (1.0, 0.0)]:
        got = np.array([clip(float(v), lo, hi) for v in values])
        want = np.clip(values, lo, hi)
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(want))


@needs_numba
def test_arctan2_is_numpys() -> None:
    from hitab.runtime.kernels import arctan2

    rng = np.random.default_rng(0)
    y, x = rng.uniform(-10, 10, 10_000), rng.uniform(-10, 10, 10_000)
    y[:4], x[:4] = [0.0, -0.0, 0.0, 1.0], [0.0, -1.0, -1.0, 0.0]
    out = np.empty_like(x)
    arctan2(y, x, out)
    np.testing.assert_array_equal(out, np.arctan2(y, x))


@needs_numba
def test_borrowed_arrays_read_and_write_the_same_memory_and_leak_nothing() -> None:
    """``borrow`` drops the reference count, not the data: views of a borrowed array read and
    write the caller's array, and neither the array nor a fresh one made from it leaks."""
    import sys

    import numba

    from hitab.runtime.kernels import borrow

    @numba.njit  # type: ignore[untyped-decorator]
    def twice(a: np.ndarray, k: int) -> tuple[float, float, int]:
        b = borrow(a)
        view = b[1:]
        view[0] += 1.0  # the caller's a[1]
        fresh = view.copy()  # an array of its own, counted as usual
        fresh[0] = -1.0
        return b[1], fresh.sum(), borrow(k)

    a = np.arange(4.0)
    before = sys.getrefcount(a)
    for _ in range(1000):
        got = twice(a, 7)
    assert sys.getrefcount(a) == before
    assert a[1] == 1001.0
    assert got == (1001.0, -1.0 + 2.0 + 3.0, 7)


@needs_numba
def test_kernel_modules_are_written_once_in_the_cache_dir(tmp_path: Path) -> None:
    from hitab.runtime import codegen

    case = random_library(Testbed.VOCABULARY, 2, depth=2)
    rt = VectorisedRuntime(Testbed(3, 2), case.root, case.catalog, backend="numba")
    rt.step()
    engine = rt._engine
    assert engine is not None
    assert engine.packed is not None
    module = codegen.kernel_module(engine.packed.forms)
    path = Path(module.__file__ or "")
    assert path.parent == jit_module.cache_dir() / "kernels"
    text = path.read_text()
    assert "def features(code, w, idx, args, out):" in text
    assert "from hitab.domains.testbed.kernels import distance_to as _features_0" in text
    stamp = path.stat().st_mtime_ns
    codegen._loaded.clear()  # a new process: the module is imported again, not rewritten
    assert codegen.kernel_module(engine.packed.forms).__file__ == module.__file__
    assert path.stat().st_mtime_ns == stamp


def test_cache_dir_follows_the_environment(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("HITAB_CACHE_DIR", str(tmp_path))
    assert jit_module.cache_dir() == tmp_path
    monkeypatch.delenv("HITAB_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert jit_module.cache_dir() == tmp_path / "xdg" / "hitab"


@needs_numba
def test_a_program_with_nothing_compiled_runs_on_numpy() -> None:
    """A world without compiled forms: the numba backend leaves every node to numpy."""
    vocab = Servo.VOCABULARY
    behavior = sorted(vocab.behaviors)[0]
    feature = sorted(vocab.features)[0]
    a = Automaton(
        "plain",
        (State("start", StateKind.START), State("go", StateKind.BEHAVIOR, Ref(behavior))),
        (Ref(feature),),
        examples=(Example("start", "go", {feature: 0.0}),),
    )
    rt = VectorisedRuntime(Servo(3, 0), a, Catalog(vocab), backend="numba")
    rt.step()
    assert rt.backend == "numba"
    assert not rt.compiled
    assert rt.stacks()[:, 0].tolist() == [1, 1, 1]


def test_the_command_line_chooses_the_backend(monkeypatch: pytest.MonkeyPatch) -> None:
    import os

    from typer.testing import CliRunner

    from hitab.cli import app

    monkeypatch.delenv("HITAB_BACKEND", raising=False)
    runner = CliRunner()
    bad = runner.invoke(app, ["--backend", "cuda", "check", "nothing.json"])
    assert isinstance(bad.exception, HitabError)
    assert "unknown backend 'cuda'" in str(bad.exception)
    monkeypatch.setenv("HITAB_BACKEND", "numba")  # restored afterwards by monkeypatch
    runner.invoke(app, ["--backend", "numpy", "check", "nothing.json"])
    assert os.environ["HITAB_BACKEND"] == "numpy"


@pytest.mark.parametrize("backend", available_backends())
def test_a_new_root_with_more_features_runs_alike(backend: str) -> None:
    """Training replaces the root with one that reads more features than any node did: the
    compiled backend lays itself out again and stays in step with the reference."""
    from hitab.runtime import ReferenceInterpreter

    def root(features: tuple[str, ...]) -> Automaton:
        examples = tuple(
            Example(s, t, {f: v if f in ("energy", "heading") else 1.0 for f in features})
            for s, t, v in [("start", "go", 0.2), ("go", "rest", 0.9), ("rest", "go", 0.1)]
        )
        return Automaton(
            "grow",
            (
                State("start", StateKind.START),
                State("go", StateKind.BEHAVIOR, Ref("wander")),
                State("rest", StateKind.BEHAVIOR, Ref("rest")),
            ),
            tuple(Ref.parse(f) for f in features),
            examples=examples,
        )

    small, big = root(("energy",)), root(("energy", "heading", "zone", "near(home)"))
    cat = Catalog(Testbed.VOCABULARY)
    runs = [ReferenceInterpreter(Testbed(5, 1), small, cat)]
    runs.append(VectorisedRuntime(Testbed(5, 1), small, cat, backend=backend))
    for t in range(60):
        if t == 20:
            for rt in runs:
                rt.replace_root(big)
        a, b = (rt.step() for rt in runs)
        np.testing.assert_array_equal(a.stacks, b.stacks, err_msg=f"step {t}")
        np.testing.assert_array_equal(runs[0].world.energy, runs[1].world.energy)  # type: ignore[attr-defined]
