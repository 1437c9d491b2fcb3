"""What explains the favors claims, written for the committed run (``hitab experiment prior
--table favors --runs 20 --seed 0``, ``docs/results/prior-favors.md``).

The report regenerates from the code; this paragraph does not: it reads the committed run's
claims, numbers and other readings, and is printed (marked as such) only under a run of the
same seed and run count. Every number in it is in the report above it.
"""

from __future__ import annotations

from hitab.experiments.prior.lenience_discussion import HEADING

RUN = (0, 20)
"""(seed, runs) of the committed run the paragraph reads."""

DISCUSSION = """\
Five claims reproduce: shorter queues complete fewer tasks (line 555), greedy agents (alpha -1)
do not improve (line 557), a very altruistic society is near its steady state from the first
100 steps and the beta curves end the same (line 583), and alpha does not change the brokers'
results (line 593). Most of the others are claims about a warm-up, and under our arrival model
there is almost none to measure: at beta 2 a first favor of cost 2 is always granted (Eq. 3.1
with v = 0), one favor returned (value 3) leaves room for more, and an agent receives a burst of
about 100 tasks every 100 steps, so every pair that meets exchanges favors from the first burst
on. The curves reach 95 % of their steady state by step 300 with 2 agents and at once with 64
or 125, whatever alpha, beta, the noise or the brokers, which leaves the alpha, noise, beta and
broker comparisons of the first 10,000 steps within 0.1 task of one another. The same bursts
explain the two claims that go the other way: 2 agents with queues of 10 keep at most 20 tasks
of a burst and lose the rest, so they complete 18.6 tasks per 100 steps against 91.2 for 64
agents (line 567 says the steady states are the same), and their queues run empty between
bursts (mean 0.87 against 5.40 for 125 agents; line 569 says more agents idle longer and all
queues fill). The other readings say which choice this is: with one arrival every 100 steps on
the whole floor the warm-up becomes visible and lasts longer with more agents (700-900 steps
for 64 agents against 100-300 for 2), so that claim of line 567 reproduces, but the floor is
then nearly idle (1.6 tasks per agent per 100 steps); with bursts of 10 every 10 steps random
assignment is worse than round robin (98.8 against 99.1, p = 1.4e-17), as line 579 says. Under
no reading does round robin show a spike near step 12,500 (line 579)."""

__all__ = ["DISCUSSION", "HEADING", "RUN"]
