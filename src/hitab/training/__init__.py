"""Training: sessions a demonstrator (or a scripted teacher) drives, and the SQLite library.

:class:`TrainingSession` records examples as design section 4 says and learns from them;
:mod:`~hitab.training.teacher` drives sessions with scripted demonstrators; :class:`Library`
keeps trained automata, versioned, in a :class:`Database`.
"""

from hitab.training.library import Library, LibraryEntry, SampleCounts
from hitab.training.session import Mode, Recorded, Saved, TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import (
    EpisodeLog,
    FunctionTeacher,
    ScriptTeacher,
    Teacher,
    TeacherRun,
    View,
    coach,
    run_teacher,
    teach,
)
from hitab.training.trim import TrimResult, trim

__all__ = [
    "Database",
    "EpisodeLog",
    "FunctionTeacher",
    "Library",
    "LibraryEntry",
    "Mode",
    "Recorded",
    "SampleCounts",
    "Saved",
    "ScriptTeacher",
    "Teacher",
    "TeacherRun",
    "TrainingSession",
    "TrimResult",
    "View",
    "coach",
    "run_teacher",
    "teach",
    "trim",
]
