"""Nothing acknowledged is lost: a recording process killed with SIGKILL at random moments.

A child process runs a training session on a database file and demonstrates without pause,
printing the id of every example as soon as ``select`` or ``keep_doing`` has returned it (the
acknowledgement). The parent kills it at a random moment, 50 times over the same file; after
every kill each acknowledged id must be in the database and ``PRAGMA integrity_check`` must pass.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

KILLS = 50

CHILD = textwrap.dedent(
    """
    import sys
    from hitab.model.automaton import Automaton, State, StateKind
    from hitab.model.refs import Ref
    from hitab.training.library import Library
    from hitab.training.session import TrainingSession
    from hitab.training.storage import Database
    from hitab.domains.testbed.world import Testbed

    B = StateKind.BEHAVIOR
    draft = Automaton(
        "crash",
        (State("start", StateKind.START), State("a", B, Ref("rest")), State("b", B, Ref("wander"))),
        (Ref("energy"),),
    )
    library = Library(Database(sys.argv[1]), Testbed)
    session = TrainingSession(Testbed(1, int(sys.argv[2])), draft, library=library)
    out = sys.stdout
    out.write("ready\\n")
    out.flush()
    k = 0
    while True:
        k += 1
        ids = session.select("ab"[k % 2])
        if k % 3 == 0:
            ids.append(session.keep_doing())
        session.step()
        out.write(" ".join(map(str, ids)) + "\\n")
        out.flush()
    """
)


def _stored_ids(path: Path) -> tuple[set[int], str]:
    c = sqlite3.connect(path)
    try:
        ids = {int(r[0]) for r in c.execute("SELECT id FROM examples")}
        check = "; ".join(str(r[0]) for r in c.execute("PRAGMA integrity_check"))
    finally:
        c.close()
    return ids, check


@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")
def test_sigkill_never_loses_an_acknowledged_example(tmp_path: Path) -> None:
    db = tmp_path / "crash.sqlite"
    rng = np.random.default_rng(2024)
    acknowledged: set[int] = set()
    # The numpy backend: the compiled one would load its kernels in a thread during the
    # child's first steps, which on a loaded machine leaves fewer examples to kill it among.
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "HITAB_BACKEND": "numpy"}
    for kill in range(KILLS):
        child = subprocess.Popen(
            [sys.executable, "-c", CHILD, str(db), str(kill)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=env,
        )
        assert child.stdout is not None
        first = child.stdout.readline()
        if first != b"ready\n":
            child.kill()
            pytest.fail(
                f"child did not start: {first!r} {child.stderr.read() if child.stderr else ''}"
            )
        time.sleep(float(rng.uniform(0.0, 0.06)))
        child.send_signal(signal.SIGKILL)
        rest, _ = child.communicate(timeout=30)
        assert child.returncode == -signal.SIGKILL
        for line in rest.split(b"\n")[:-1]:  # the last piece may be a line cut by the kill
            acknowledged.update(int(x) for x in line.split())
        stored, check = _stored_ids(db)
        assert check == "ok", f"after kill {kill}: {check}"
        missing = acknowledged - stored
        assert not missing, f"after kill {kill}: acknowledged examples lost: {sorted(missing)[:10]}"
    print(f"{len(acknowledged)} acknowledged examples over {KILLS} kills")
    assert len(acknowledged) > KILLS  # the kills did land while examples were being recorded
