"""What explains the CTO grids, written for the committed run (``hitab experiment prior --table
3.1 --table 3.2 --table 3.3 --runs 16 --seed 0``, ``docs/results/prior-cto.md``).

The report regenerates from the code; this paragraph does not: it reads the committed run's
grids, claims and sensitivity tables, and is printed (marked as such) only under a run of the
same seed and run count. Every number in it is in the report around it.
"""

from __future__ import annotations

from hitab.experiments.prior.lenience_discussion import HEADING

RUN = (0, 16)
"""(seed, runs) of the committed run the paragraph reads."""

DISCUSSION = """\
Where the grids agree they agree on the text's main results: K-means wins with fast targets (all
30 cells at speeds 0.75 and 0.9 of Table 3.1; the text has 24, all but range 25), the combination
beats hill-climbing almost everywhere (Table 3.2: 65 cells, none the other way), and all three
planners do best at large ranges, slow targets and frequent updates. The disagreements are in two
places. (1) Large ranges: at range 25 our 24 observers see 99-100 % of the 48 targets, so the
planners differ by at most about one target, yet with runs of low variance most of those
differences are significant where the text has Table 3.2's range-25 rows equal, and the
combination's lead over K-means at ranges 20-25 (Table 3.3) is gone. Saturation explains Table
3.3's rows: the sparser field, where 80-88 % are seen, agrees in 5 of its 15 range-25 cells
against our 1. It does not explain Table 3.1's: under every variant K-means stays ahead at range
25 where the text has hill-climbing ahead at update rates 5 and 10, and none of the choices
measured (field, team size, where the mutation box is centred) moves that row, so its cause is
not found. (2) Slow targets (0.1, 0.25) at ranges 15-20, where the text has hill-climbing ahead
of K-means and ours differ by less than one target: not significant at the 99.995 % level with
16 runs (the cells of Table 3.1 called equal fall from 18 to 12 between 10 and 16 runs), so
more runs would decide some of them; hill-climbing's lead with slow targets (line 450) holds
only at ranges 5-10. No variant agrees better than our choice at the same 8 runs (127 of 225):
the sparser field 106, half the team 92, the box on the observer 115. The decentralisation
claims for hill-climbing and K-means reproduce; the combination's 1.2-target rise from subsets
of 1 to 24 is significant, unlike line 518's "almost identical" (it inherits part of
hill-climbing's sensitivity, 1.8 targets)."""

__all__ = ["DISCUSSION", "HEADING", "RUN"]
