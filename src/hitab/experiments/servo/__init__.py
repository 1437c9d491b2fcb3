"""Ball servoing (dissertation section 4.2.1): trained by scripted demonstrators, then measured.

Four behaviors are trained on the simulated :mod:`~hitab.domains.servo.world` world by the servo
curriculum (:mod:`~hitab.domains.servo.training`): each by its scripted teacher
(:mod:`~hitab.domains.servo.teachers`) driving a :class:`~hitab.training.session.TrainingSession`
exactly as a human would: one short demonstration in training mode, then episodes in testing
mode in which the teacher corrects the learned automaton, until it has had nothing to correct for
three episodes. Every episode starts from a random pose 60 to 200 cm from the ball; none starts
from the test positions.

- ``servo``: the stateful automaton of Figure 4.5 (left, right, forwardL, forwardR);
- ``servo-stateless``: the same behaviors with one forward state, a policy of the features alone;
- ``approach-stop-flat``: approach the ball and stop when it is close, in one automaton;
- ``approach-stop``: the same, hierarchically: a state running the saved ``servo`` automaton and a
  ``stop`` state, reading only the ball's size.

Each is then run from the three starting positions of Figure 4.6 in seeded trials (10 per
position by default). A servo trial succeeds when the robot gets within 15 cm of the ball; an
approach-and-stop trial when the robot stops (stays in ``stop`` for 2 s) within 15 cm without
having walked into the pillar. Times are reported with 95% t confidence intervals. After every
training episode the current automaton is also run on the trials, which gives each behavior's
learning curve: how many examples it took to reach a success rate.

Entry points: :func:`train_all` (``hitab train servo``) stores the four behaviors in a library;
:func:`run` trains and measures them and :func:`write_report` writes ``servo.md`` and one
histogram per starting position (``hitab experiment servo``, which prints its figures as JSON on
the last line).

The package, by job: :mod:`~hitab.experiments.servo.design` (the behaviors, the trials),
:mod:`~hitab.experiments.servo.run` (training and measuring) and
:mod:`~hitab.experiments.servo.report` (the report and figures).
"""

from hitab.experiments.servo.design import TASKS, Task, Trials
from hitab.experiments.servo.report import plot_histograms, report_markdown, write_report
from hitab.experiments.servo.run import (
    Result,
    SeedRun,
    Trained,
    evaluate,
    evaluate_teacher,
    run,
    train_all,
)

__all__ = [
    "TASKS",
    "Result",
    "SeedRun",
    "Task",
    "Trained",
    "Trials",
    "evaluate",
    "evaluate_teacher",
    "plot_histograms",
    "report_markdown",
    "run",
    "train_all",
    "write_report",
]
