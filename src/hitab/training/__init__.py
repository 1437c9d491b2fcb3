"""Training: sessions a demonstrator (or a scripted teacher) drives, and the SQLite library.

:class:`TrainingSession` records examples as design section 4 says and learns from them;
:mod:`~hitab.training.teacher` drives sessions with scripted demonstrators; a
:class:`Curriculum` of :class:`Lesson` says how a world's behaviors are taught by them
(:mod:`~hitab.training.curriculum`), with rounds of behavior bootstrapping
(:class:`Bootstrap`); :class:`Library` keeps trained automata, versioned, in a
:class:`Database`.
"""

from hitab.training.bootstrap import Bootstrap
from hitab.training.curriculum import Curriculum, Episode, EpisodeLog, Lesson, Round, Taught
from hitab.training.library import Library, LibraryEntry, SampleCounts
from hitab.training.session import Mode, Recorded, Saved, TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import (
    FunctionTeacher,
    ScriptTeacher,
    Teacher,
    TeacherRun,
    View,
    coach,
    run_teacher,
)
from hitab.training.trim import TrimResult, trim

__all__ = [
    "Bootstrap",
    "Curriculum",
    "Database",
    "Episode",
    "EpisodeLog",
    "FunctionTeacher",
    "Lesson",
    "Library",
    "LibraryEntry",
    "Mode",
    "Recorded",
    "Round",
    "SampleCounts",
    "Saved",
    "ScriptTeacher",
    "Taught",
    "Teacher",
    "TeacherRun",
    "TrainingSession",
    "TrimResult",
    "View",
    "coach",
    "run_teacher",
    "trim",
]
