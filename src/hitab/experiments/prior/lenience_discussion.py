"""What explains each lenience table, written for the committed run (``hitab experiment prior
--table 3.4 ... --table 3.10 --seed 0``, ``docs/results/prior-lenience.md``).

The tables regenerate from the code; these paragraphs do not: they read the committed run's
tables and ablations, and say so where they are printed. Every number in them is in the tables
above them.
"""

from __future__ import annotations

HEADING = (
    "What explains it (read from the committed run, seed 0; this paragraph is not regenerated)"
)

DISCUSSION: dict[str, str] = {
    "3.4": """\
Under creep mutation the fixed settings rise with the number of collaborators as published (958
with one, 1039 with ten; published 960 and 1042): the runs end at one of the two peaks, and more
collaborators send more of them to the narrow global one. 10*5+2*rest (1038) is better than 1 to
7 collaborators but not than 8 to 10, where the text has it better than all. Under bit-flip
mutation five or more collaborators reach the global peak almost always (the two peaks, actions
256 and 768, are one bit apart), while 10*5+2*rest ends where 2 collaborators end (927 against
929): its last 250 generations, at 2 collaborators, decide where its final best pair lies. The
best reward ever evaluated is about 1050 for every setting under bit-flip; under creep it has the
published shape (991 to 1046) but 10*5+2*rest is again not better than 7-10.""",
    "3.5": """\
On this unimodal function every reading ranks the schedules the same way: the more
collaborators, the better the final pair (creep: 999.651 with one, 999.988 with ten), and
10*5+2*rest (999.845) is never different from 2 collaborators, whose generations it shares after
the fifth. The published table is flat from 2 to 10 collaborators (999.93-999.95) with
10*5+2*rest far above (999.987); none of our readings (both operators, half the budget, random
collaborators, creep sd 4 or 64, the best reward ever evaluated) shows that. With creep sd 4 every
setting but one collaborator is above the published 10*5+2*rest, so the level of the table
depends mostly on the step size, which the text does not give.""",
    "3.6": """\
With creep mutation our rows match the published ones: 10 of 11 are not significantly different
(Welch), level and spread alike. The runs end either at the optimum (1000) or at a suboptimal
peak near (±π, ±4.44), worth 999.9926, which is what makes the means 999.993-999.995 with sds
near 0.003. 10*5+2*rest (999.99524) is not different from 8 collaborators, as published, but
neither from 1, 6, 7, 9 and 10. Bit-flip mutation leaves the final pairs far from either peak
(999.35-999.92).""",
    "3.7": """\
As on Rosenbrock: more collaborators give a better final pair under every reading, and
10*5+2*rest (creep 999.877) is not different from 2 collaborators. The published table falls with
more collaborators (999.945 with one, 999.877 with ten) and has 10*5+2*rest far above (999.997);
we see neither. The claim that the decreasingly lenient schedule beats every fixed one does not
reproduce on any of the four functions; what does reproduce, under creep mutation, is the part
of the argument about multimodal search: on Two-peaks 10*5+2*rest (1038) escapes the broad peak
far more often than the 2 collaborators it ends with (971).""",
    "3.9": """\
Algorithm 1 with the published constants reproduces the table. Climb and the partially and fully
stochastic Climb agree cell by cell (chi-square p = 0.68, 0.15 and 0.79), the small cells included:
(b, b) 7.1 per 1000 against 7.6 in Climb; (b, b), (b, c) and (c, c) 21.1, 19.9 and 25.6 against
20.2, 20.4 and 24.1 in the fully stochastic game, whose optimum is reached in 933.4 runs per 1000
against 935.2. Penalty differs only through our k: at k = -100, 3.7 runs per 1000 settle on
(b, b), which the published table never does; at k = 0, -10 and -30 the sensitivity runs find every
run at an optimum, as published, so the text's k was most likely no harsher than -30.""",
    "3.10": """\
Only LMRL-LMRL reproduces throughout (Climb 992.0, partially stochastic 997.3, fully stochastic
930.1, against 991.6, 998.0 and 928.5). The other pairs depend on how fast each learner stops
exploring, which the text does not give for RL, FMQ or the EA. With ours, RL and FMQ are near
their final temperature within about 1500 moves while LMRL, cooling only the actions it plays,
explores for thousands:
LMRL then adapts to a partner already settled on the safe action, and RL-LMRL and FMQ-LMRL end at
(c, c) (Climb 0.0 and 247.4 per 1000, published 468.9 and 999.9). Run on LMRL's per-action
temperatures, RL-LMRL, FMQ-LMRL and RL-FMQ reach 461, 997 and 988 in Climb, the published values,
so the heterogeneous pairs' Climb results are explained by matched exploration schedules. RL-RL
(53; 39 on LMRL's temperatures, 178 on FMQ's) stays far from the published 462.7 under every
reading: which "traditional RL" gives 46 % in all three Climb games is not found. Our EA is
lenient (the best of its plays): it solves Climb with itself (999.7, published 837.3) but takes the
stochastic (b, b), which pays 14 half of the time, for the best action (28.6 and 8.7, published
303.8 and 197.0); with the mean of its plays it gives 528 and 579, above the published, so the
published EA lies between the two. The Penalty column (all pairs above 98 % published) is the
k = 0 row of the sensitivity table: at k = -100 every pair of unlike learners fails (4.2 per 1000
at most), and at k = -10 only RL-LMRL (1.0) and RL-EA (758) fall short of 98 %. Of the prose
claims, three reproduce on our numbers: FMQ helps RL in the partially stochastic game, and in the
fully stochastic game only LMRL-LMRL solves it while RL, FMQ and LMRL each do best with
themselves.""",
}
"""Each table's paragraph, by id."""
