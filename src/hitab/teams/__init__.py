"""Teams: agents under controller agents (dissertation chapter 7), trained level by level.

:class:`Hierarchy` arranges a world's agents under levels of controllers whose basic behaviors
command their subordinates; :class:`TeamSession` trains a team's top level with the ordinary
training session; :mod:`~hitab.teams.statistics` holds the controllers' features over the
agents under them. Behavior bootstrapping (chapter 6), which needs a session only, is
:mod:`hitab.training.bootstrap`.
"""

from hitab.teams.hierarchy import (
    ControllerLayer,
    ControllerSpec,
    Hierarchy,
    controller_vocabulary,
    parse_structure,
)
from hitab.teams.session import TeamSession, team_library, top_world

__all__ = [
    "ControllerLayer",
    "ControllerSpec",
    "Hierarchy",
    "TeamSession",
    "controller_vocabulary",
    "parse_structure",
    "team_library",
    "top_world",
]
