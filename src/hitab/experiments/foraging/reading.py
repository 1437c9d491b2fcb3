"""How this reproduction reads the dissertation's foraging design, point by point.

Each :class:`Point` sets the text's words (with their line in the dissertation text) beside what
the code does, and names the option of the set-up that holds the other reading where there is
one (:class:`~hitab.domains.foraging.design.Design` for the controllers,
:class:`~hitab.domains.foraging.rules.Rules` for the world, field variants for the scenes). The
report prints them as a table, so a reader can tell a failed claim from a different reading of
it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Point:
    """One point where the code makes a choice about the text.

    Attributes:
        topic: what the point is about.
        text: the dissertation's words, quoted, with their line.
        ours: what the default does.
        status: ``"as the text"``, ``"text unclear"``, ``"text silent"`` or ``"added"``.
        option: the option holding the other reading (empty: none).
    """

    topic: str
    text: str
    ours: str
    status: str
    option: str = ""


POINTS: tuple[Point, ...] = (
    Point(
        "An agent holding a box too big for it",
        '"agents could become stranded at boxes waiting for other agents to help pull. These '
        'waiting agents simply relied on random discovery of the box by other agents" (1611); '
        "nothing on whether such an agent can walk away",
        "it can turn but not walk, and holds on until enough agents hold the box or it is "
        "delivered, whatever its controller commands (its `return-with-box` stays in `pull`)",
        "text silent",
        "rules `leave=N`: a holder that has tried to walk on N steps of its wait lets go and "
        "walks (a puller waiting for helpers grabs again at once: it is still at the box)",
    ),
    Point(
        "How big a box is",
        '"The large grey circles are the boxes" (Figure 7.6, 1583); no size',
        "radius 0.6 sqrt(k) for a box needing k agents (1.3, 3.0, 6.7); vision (10) and grab "
        "range (5, line 1570) are measured to its edge",
        "text silent",
        "rules `radius=2sqrt` (4.5, 10.0, 22.4), `radius=linear`: k / 2 pi (0.8, 4.0, 19.9: a "
        "unit of rim per holder)",
    ),
    Point(
        "How a box with its holders moves",
        '"require different numbers of agents (5, 25, 125) to pull them" (1556); nothing on how',
        "by the mean of all its holders' intended steps (a turning holder slows it)",
        "text silent",
        "rules `pull=walkers`: by the mean of the stepping holders' steps",
    ),
    Point(
        "What a level-1 controller commands once one of its agents holds a box",
        '"the controller directs the subsidiary agents to *Goto(closest-attached-agent)*; once '
        'agents where close to the attached agent, they would grab the box" (1587)',
        "`goto(closest-attached-agent)`; an agent that holds another box too big for it cannot "
        "walk, and its group waits for it",
        "as the text",
        "`gather=join`: `join(X)` first lets go of a box held away from X",
    ),
    Point(
        "The level-1 controller's features",
        '"using **Goto(closest-attached-agent)**, **ReleaseBox**, **ReturnWithBox**, **Forage**, '
        '*SomeoneIsAttachedToABox*, and *SomeoneIsFinished*" (1587)',
        "also `everyone-is-done` (the gathering is over: every agent's goto raised `done`) and "
        "`someone-failed` (the box was lost); with the two features of the text a controller "
        "in Goto has nothing that tells it the agents have arrived",
        "added",
        "design `until=enough`: the gathering also ends once the agents at the box (mine "
        "arrived, and its holders of any group) are as many as it needs; `until=T`: once an "
        "agent has held a box lacking holders for T steps (a timeout)",
    ),
    Point(
        "When a level N >= 2 controller needs help",
        '"*SomeoneNeedsHelp* which is true when a subsidiary agent knows of a box which '
        'requires more agents to push it than are available to the controller agent" and "The '
        "controller would learn of such boxes [...] from subsidiary controllers unable to manage "
        'the box themselves" (1593)',
        "an agent under me holds a box that needs more agents than one of my subordinates commands",
        "text unclear",
        "`help=lacking`: and fewer agents than it needs hold it now",
    ),
    Point(
        "Which agents a level N >= 2 controller sends, and where",
        '"the Level N>=2 behavior directs agents to Goto(biggest-attached-agent) when a lower '
        'level controller requires help" (1595); "When acting under a Level-2 controller, the '
        "current behavior of the Level-1 controllers would be determined by their Level-2 "
        'controllers" (1589)',
        "all its agents, to `biggest-attached-agent` (the same gather behavior as level 1): a "
        "controller's state is one behavior, which every subordinate performs, so sending only "
        "enough of them is not something a controller of the text can do",
        "as the text",
        "`gather=join`",
    ),
    Point(
        "Agents of several groups on one box",
        '"the box in the bottom is being pulled by agents from different subgroups" (Figure '
        "7.6, 1583)",
        "any agent may hold any box; a box moves once it has its need of holders, whatever "
        "their groups; each controller sees only its own agents",
        "as the text",
    ),
    Point(
        "The first experiment's boxes",
        "not given (1599-1615)",
        "ten boxes that each need five agents (the second experiment's count, all small)",
        "text silent",
        "field `exp1-mixed`: the second experiment's eight for five and two for 25",
    ),
    Point(
        "The third experiment's field",
        '"the environment expanded to 255×225 with 25 size-5 boxes, five size-25 boxes, and one '
        'size-125 box" (1631)',
        "255 x 225",
        "as the text",
        "field `exp3-square`: 225 x 225, used before",
    ),
)
"""Every point of the design and of the world where the code chooses."""


def design_section() -> list[str]:
    """The report's table of :data:`POINTS` (markdown lines)."""
    lines = [
        "## How the design is read",
        "",
        "Where the dissertation's words leave a choice, the default follows the text where it is "
        "clear; the other reading is an option (`--design`, `--field`), and the ablation "
        "([foraging-ablation.md](foraging-ablation.md), when run) measures what each choice does "
        "to each verdict. Line numbers are those of the dissertation text.",
        "",
        "| point | the dissertation | this reproduction (default) | | other reading |",
        "| --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {p.topic} | {p.text} | {p.ours} | {p.status} | {p.option or '—'} |" for p in POINTS
    ]
    return [*lines, ""]


__all__ = ["POINTS", "Point", "design_section"]
