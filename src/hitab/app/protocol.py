"""The trainer's WebSocket protocol: every client message, validated with pydantic.

A client message is a JSON object with a ``type`` and that type's fields; anything else (unknown
type, missing or extra field, wrong type, out-of-range number, oversized text) is answered with an
``error`` message naming the problem, and the session is left as it was. The text is read as
strictly as an automaton file (:func:`hitab.model.document.parse_json`): a duplicate key, NaN, an
absurdly long integer or deep nesting is refused before the fields are looked at.

The models are strict (pydantic's ``strict`` mode): a value of the wrong JSON type is refused,
never converted (``"n": "5"`` is not 5, ``"index": true`` is not 1, ``"on": 1`` is not true).
The one widening kept is JSON's own: a whole number where a number is asked (``"x": 3``).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from hitab.errors import HitabError
from hitab.model.document import MAX_DEPTH, parse_json

MAX_MESSAGE_BYTES = 256 * 1024
"""Largest client message accepted (an imported automaton document is the biggest)."""

Name = Annotated[str, Field(min_length=1, max_length=100, pattern=r"^[A-Za-z][A-Za-z0-9_\-]*$")]
RefText = Annotated[str, Field(min_length=1, max_length=200)]


class _Msg(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class Pause(_Msg):
    """Stop stepping the world."""

    type: Literal["pause"]


class Resume(_Msg):
    """Step the world continuously at the current speed."""

    type: Literal["resume"]


class StepN(_Msg):
    """Advance ``n`` steps (paused or not)."""

    type: Literal["step"]
    n: int = Field(1, ge=1, le=10_000)


class Speed(_Msg):
    """Steps per second while running."""

    type: Literal["speed"]
    steps_per_second: float = Field(ge=0.5, le=5_000)


class Reset(_Msg):
    """Rebuild the world with a seed (the examples stay)."""

    type: Literal["reset"]
    seed: int = Field(0, ge=0, le=2**31 - 1)


class SelectAgent(_Msg):
    """Make agent ``index`` of ``level`` (0: agents, 1+: controllers) the trainee."""

    type: Literal["select_agent"]
    index: int = Field(ge=0)
    level: int = Field(0, ge=0, le=16)


class Drag(_Msg):
    """Move an agent or an object of the world to ``(x, y)``."""

    type: Literal["drag"]
    kind: Literal["agent", "object"]
    index: int = Field(ge=0)
    x: float = Field(allow_inf_nan=False)
    y: float = Field(allow_inf_nan=False)


class SelectState(_Msg):
    """Training mode: the demonstrator chooses the trainee's state (records examples)."""

    type: Literal["select_state"]
    state: Name


class TakeOver(_Msg):
    """Testing mode: correct the trainee now, in one key. The trainer switches to training,
    chooses ``state`` (recorded like any choice), steps once in it and switches back to testing
    (which learns again)."""

    type: Literal["take_over"]
    state: Name


class KeepDoing(_Msg):
    """Record an explicit "keep doing this" example for the current state."""

    type: Literal["keep_doing"]


class Undo(_Msg):
    """Undo the last demonstrator action (the examples it recorded)."""

    type: Literal["undo"]


class DeleteExample(_Msg):
    """Delete one example by id."""

    type: Literal["delete_example"]
    id: int = Field(ge=0)


class SetMode(_Msg):
    """Switch between training (the demonstrator drives) and testing (the automaton runs)."""

    type: Literal["set_mode"]
    mode: Literal["training", "testing"]


class StateDef(_Msg):
    """A state of a new automaton: a special ``kind`` or a behavior/automaton to ``run``."""

    name: Name
    run: RefText | None = None
    kind: Literal["flag", "increment-counter", "reset-counter"] | None = None


class NewSession(_Msg):
    """Start training a new automaton on a world."""

    type: Literal["new_session"]
    world: Name
    name: Name
    # An empty list is refused by the trainer, with a message saying what to write.
    states: list[StateDef] = Field(max_length=64)
    features: list[RefText] = Field(default_factory=list, max_length=64)
    params: list[Name] = Field(default_factory=list, max_length=8)
    agents: int = Field(1, ge=1, le=5_000)
    structure: str = Field("flat", max_length=40, pattern=r"^(flat|[0-9]+(x[0-9]+)*)$")
    level: int = Field(0, ge=0, le=16)
    classifier: Literal["c45", "knn", "svm"] = "c45"


class SetFeatures(_Msg):
    """Change which recorded features the transitions read (no new demonstration needed)."""

    type: Literal["set_features"]
    features: list[RefText] = Field(max_length=64)


class Continue(_Msg):
    """Continue training a library automaton."""

    type: Literal["continue"]
    name: Name
    agents: int = Field(1, ge=1, le=5_000)


class OpenSession(_Msg):
    """Return to a stored session (as it was: its examples, its team's size and structure)."""

    type: Literal["open_session"]
    id: int = Field(ge=1, le=2**62)


class ListSessions(_Msg):
    """Ask for the list of stored sessions."""

    type: Literal["sessions"]


class Refresh(_Msg):
    """Ask for the whole session view again (``session`` messages carry changes only)."""

    type: Literal["refresh"]


class Palette(_Msg):
    """Ask what the trainee of a new session of ``world`` at ``level`` may use (for the form)."""

    type: Literal["palette"]
    world: Name
    structure: str = Field("flat", max_length=40, pattern=r"^(flat|[0-9]+(x[0-9]+)*)$")
    level: int = Field(0, ge=0, le=16)


class Save(_Msg):
    """Learn, trim and save the automaton in the library under ``name``."""

    type: Literal["save"]
    name: Name | None = None


class ListLibrary(_Msg):
    """Ask for the library listing."""

    type: Literal["library"]


class Export(_Msg):
    """Ask for a library automaton as a ``hitab.automaton/1`` document."""

    type: Literal["export"]
    name: Name


class Import(_Msg):
    """Import a ``hitab.automaton/1`` document into the library."""

    type: Literal["import"]
    document: dict[str, Any]


class Distribute(_Msg):
    """Copy the trainee's current automaton to every agent of its level."""

    type: Literal["distribute"]


class Bootstrap(_Msg):
    """Behavior bootstrapping on or off: the others idle until *distribute* ends a round."""

    type: Literal["bootstrap"]
    on: bool


class TrainLesson(_Msg):
    """Teach one lesson of a world's curriculum into the library (as ``hitab train`` does)."""

    type: Literal["train_lesson"]
    world: Name
    lesson: Name
    seed: int = Field(0, ge=0, le=2**31 - 1)


ClientMessage = Annotated[
    Pause
    | Resume
    | StepN
    | Speed
    | Reset
    | SelectAgent
    | Drag
    | SelectState
    | TakeOver
    | KeepDoing
    | Undo
    | DeleteExample
    | SetMode
    | NewSession
    | SetFeatures
    | Continue
    | OpenSession
    | ListSessions
    | Refresh
    | Palette
    | Save
    | ListLibrary
    | Export
    | Import
    | Distribute
    | Bootstrap
    | TrainLesson,
    Field(discriminator="type"),
]

_ADAPTER: TypeAdapter[Any] = TypeAdapter(ClientMessage)


class ProtocolError(HitabError):
    """A client message was malformed."""


def parse_message(text: str | bytes) -> BaseModel:
    """Validate one client message.

    Raises:
        ProtocolError: oversized, not JSON, or not a valid message; the text says what is wrong.
    """
    size = len(text.encode() if isinstance(text, str) else text)
    if size > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"message is {size} bytes, the limit is {MAX_MESSAGE_BYTES}")
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as e:
            raise ProtocolError(f"message is not UTF-8: {e}") from None
    try:
        # One level more than a document: an import message holds one.
        data = parse_json(text, max_depth=MAX_DEPTH + 1)
    except HitabError as e:
        raise ProtocolError(f"invalid message: {e}") from None
    try:
        msg: BaseModel = _ADAPTER.validate_python(data)
    except ValidationError as e:
        first = e.errors()[0]
        where = ".".join(str(p) for p in first.get("loc", ())) or "message"
        # pydantic quotes the input (an unknown type's whole text): a reply is kept short.
        why = str(first.get("msg", "invalid"))
        if len(why) > 300:
            why = why[:300] + "..."
        raise ProtocolError(f"invalid message: {where[:100]}: {why}") from None
    return msg
