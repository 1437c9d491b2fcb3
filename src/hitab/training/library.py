"""The library: versioned automata of one world, stored in the database, exported as JSON.

Saving an automaton stores a new *version* under its name (saving one identical to the latest
version stores nothing). Each version is kept as the self-contained ``hitab.automaton/1``
document written when it was saved, so every stored row can be validated on its own.

Names resolve to latest versions: a library automaton that runs ``servo`` runs the latest
``servo``, and :meth:`Library.catalog` holds the latest version of every automaton. Library
automata are states of new automata like basic behaviors are, with their parameters bound where
they are used (``State("to-home", StateKind.AUTOMATON, Ref("seek", ("home",)))``).

Import validates a document completely before anything is stored: the text limits of
:func:`~hitab.model.document.loads`, the structure, every reference against the world and the
library (recursion through the library included: a document's automaton may not run a library
automaton that runs it), and that every classifier can be learned from its examples.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hitab.errors import FormatError, HitabError
from hitab.learn.fitting import check_spec, fit_transitions
from hitab.model.automaton import Automaton, Catalog, State, StateKind, Vocabulary
from hitab.model.document import (
    automaton_from_dict,
    dumps,
    loads,
    parse,
    to_document,
    world_of,
)
from hitab.model.world import World
from hitab.training.storage import AutomatonRow, Database


@dataclass(frozen=True)
class SampleCounts:
    """Sample counts of a trained automaton, as Table 4.3 of the dissertation reports them.

    Attributes:
        total: every example, the automatically added default examples included.
        provided: the examples the demonstrator gave: changes of state and explicit
            "keep doing this" examples.
    """

    total: int
    provided: int

    @classmethod
    def of(cls, automaton: Automaton) -> SampleCounts:
        """The counts of ``automaton``'s examples."""
        return cls(len(automaton.examples), sum(e.provided for e in automaton.examples))

    def __add__(self, other: SampleCounts) -> SampleCounts:
        return SampleCounts(self.total + other.total, self.provided + other.provided)


@dataclass(frozen=True)
class LibraryEntry:
    """One automaton of the library as :meth:`Library.entries` lists it.

    Attributes:
        name: the automaton's name.
        version: its latest version.
        versions: how many versions are stored.
        created: when the latest version was saved (ISO 8601 UTC).
        counts: sample counts of the latest version.
        states: number of states.
        features: the selected features, as reference text.
        uses: the library automata it runs, directly.
    """

    name: str
    version: int
    versions: int
    created: str
    counts: SampleCounts
    states: int
    features: tuple[str, ...]
    uses: tuple[str, ...]


@dataclass(frozen=True)
class Imported:
    """What :meth:`Library.import_text` did with one automaton of a document.

    Attributes:
        name: the automaton's name.
        version: the library version that now holds it.
        stored: False if the library already had an identical latest version.
    """

    name: str
    version: int
    stored: bool


class Library:
    """The library of one world's automata in a :class:`~hitab.training.storage.Database`.

    Args:
        db: the database.
        world: the world class (its name keys the library); or, with ``vocabulary``, any
            string key (controller levels use ``"<world>:L<level>"``, see
            ``World.library_name``). To open a registered world's library by name, look the
            class up first (:func:`hitab.domains.get_world`).
        vocabulary: the vocabulary of a library keyed by a string.
    """

    def __init__(
        self, db: Database, world: str | type[World], *, vocabulary: Vocabulary | None = None
    ) -> None:
        self.db = db
        if isinstance(world, str):
            # A library keyed by a string (a controller level's "<world>:L<level>").
            if vocabulary is None:
                raise HitabError(
                    f"a library keyed {world!r} needs its vocabulary (or pass the world class)"
                )
            self.world = world
            self.vocabulary = vocabulary
        else:
            if vocabulary is not None:
                raise HitabError("a world class brings its own vocabulary: give one or the other")
            self.world = world.name
            self.vocabulary = world.VOCABULARY
        self._catalog: Catalog | None = None
        self._seen = -1  # the database's versions_added when the catalog was made

    def _parse_row(self, row: AutomatonRow) -> tuple[Automaton, Catalog]:
        try:
            main, catalog = parse(
                loads(row.document),
                self.vocabulary,
                world=self.world,
                check_spec=check_spec,
            )
        except HitabError as e:
            raise FormatError(
                f"library row {row.name!r} version {row.version} is not a valid document: {e}"
            ) from None
        if main.name != row.name:
            raise FormatError(
                f"library row {row.name!r} version {row.version} holds automaton {main.name!r}"
            )
        return main, catalog

    def catalog(self) -> Catalog:
        """The world's vocabulary and the latest version of every library automaton.

        The catalog is shared and cached until the next save or import (through this library or
        another on the same database object, such as a curriculum's): read from it, resolve
        names with it, run automata with it; add automata through :meth:`save`.
        """
        if self._catalog is None or self._seen != self.db.versions_added:
            self._catalog = self._readable_catalog()
            self._seen = self.db.versions_added
        return self._catalog

    def _readable_catalog(self) -> Catalog:
        """The catalog of every latest version that reads and checks. A row that does not (a
        damaged or hand-edited document), and an automaton that runs one, is left out and
        reported in the database's ``damaged`` rows: one bad row never hides the library."""
        mains: dict[str, Automaton] = {}
        for row in self.db.latest(self.world):
            try:
                mains[row.name] = self._parse_row(row)[0]
            except FormatError as e:
                self.db.report_damage(
                    f"library automaton {row.name!r} version {row.version}", str(e)
                )
        try:
            return Catalog(self.vocabulary, mains.values())
        except HitabError:
            pass
        catalog = Catalog(self.vocabulary)
        pending = dict(mains)
        while pending:  # dependencies first; what cannot be added is reported and left out
            ready = [
                a
                for a in pending.values()
                if all(s.run is None or s.run.name not in pending for s in a.states)
            ] or list(pending.values())[:1]
            for a in ready:
                del pending[a.name]
                try:
                    catalog.add(a)
                except HitabError as e:
                    self.db.report_damage(
                        f"library automaton {a.name!r}", f"left out of the library: {e}"
                    )
        return catalog

    def session_draft(self, session_id: int) -> Automaton:
        """The draft (without examples) a stored training session trains, references resolved.

        Raises:
            HitabError: no such session, or it belongs to another library.
            FormatError: the stored draft is malformed.
        """
        row = self.db.session(session_id)
        if row.world != self.world:
            raise HitabError(
                f"session {session_id} trained in world {row.world!r}, not {self.world!r}"
            )
        try:
            draft = automaton_from_dict(
                dict(row.draft), f"session {session_id} draft", check_spec=check_spec
            )
        except HitabError as e:
            raise FormatError(f"session {session_id}: stored draft is malformed: {e}") from None
        catalog = self.catalog()
        states = []
        for s in draft.states:
            if s.run is not None:
                kind = StateKind.AUTOMATON if s.run.name in catalog else StateKind.BEHAVIOR
                s = State(s.name, kind, s.run)
            states.append(s)
        return draft.replace(states=tuple(states))

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self.catalog()

    def get(self, name: str, version: int | None = None) -> Automaton:
        """A library automaton: its latest version, or the given one.

        Raises:
            HitabError: no such automaton or version.
        """
        if version is None:
            return self.catalog()[name]
        row = self.db.version(self.world, name, version)
        if row is None:
            have = [r.version for r in self.db.versions(self.world, name)]
            raise HitabError(
                f"no version {version} of automaton {name!r} in the {self.world} library "
                f"(versions: {have or 'none'})"
            )
        return self._parse_row(row)[0]

    def latest_version(self, name: str) -> int | None:
        """The latest version number of ``name``, or None if the library has no such automaton."""
        row = self.db.version(self.world, name)
        return None if row is None else row.version

    def save(self, automaton: Automaton, *, session: int | None = None) -> int:
        """Store ``automaton`` as the new latest version of its name; return the version.

        The automaton is checked against the library first (every reference, recursion through
        the library, that library automata running it still check against it) and its
        classifiers are learned once, so nothing unusable is stored. Saving an automaton
        identical to the latest version stores nothing and returns that version.

        Raises:
            DefinitionError: the automaton does not check against the library or cannot learn.
        """
        current = self.catalog()
        old = current.automata.get(automaton.name)
        if old == automaton:
            version = self.latest_version(automaton.name)
            if version is not None:
                return version
        trial = Catalog(self.vocabulary)
        trial.add_all([*(a for n, a in current.automata.items() if n != automaton.name), automaton])
        fit_transitions(trial, automaton)
        return self._store(automaton, trial, session)

    def _store(self, automaton: Automaton, catalog: Catalog, session: int | None) -> int:
        counts = SampleCounts.of(automaton)
        text = dumps(to_document(automaton, catalog, self.world))
        version = self.db.add_version(
            self.world,
            automaton.name,
            text,
            n_examples=counts.total,
            n_provided=counts.provided,
            session=session,
        )
        self._catalog, self._seen = catalog, self.db.versions_added
        return version

    def entries(self) -> list[LibraryEntry]:
        """Every automaton's latest version with its sample counts, ordered by name."""
        out = []
        catalog = self.catalog()
        for row in self.db.latest(self.world):
            if row.name not in catalog:
                continue  # a row that does not read (reported by catalog())
            a = catalog[row.name]
            uses = tuple(
                sorted(
                    {s.run.name for s in a.states if s.run is not None and s.run.name in catalog}
                )
            )
            out.append(
                LibraryEntry(
                    name=row.name,
                    version=row.version,
                    versions=self.db.count_versions(self.world, row.name),
                    created=row.created,
                    counts=SampleCounts(row.n_examples, row.n_provided),
                    states=len(a.states),
                    features=tuple(str(f) for f in a.features),
                    uses=uses,
                )
            )
        return out

    def export(self, name: str, version: int | None = None) -> dict[str, Any]:
        """A ``hitab.automaton/1`` document holding ``name`` and every automaton it runs.

        The automata it runs are taken at their latest versions, as the library resolves them.
        """
        main = self.get(name, version)
        catalog = self.catalog()
        if version is not None:
            catalog.check(main)
        return to_document(main, catalog, self.world)

    def export_text(self, name: str, version: int | None = None) -> str:
        """:meth:`export` as JSON text."""
        return dumps(self.export(name, version))

    def import_text(self, text: str | bytes) -> list[Imported]:
        """Validate a document and store its automata as new versions.

        Returns:
            one entry per automaton of the document, dependencies first.

        Raises:
            FormatError: malformed text or structure, wrong format version, another world.
            DefinitionError: a reference that does not resolve, recursion (through the library
                too), bad bindings, examples a classifier cannot learn from.
        """
        return self.import_document(loads(text))

    def import_document(self, doc: Any) -> list[Imported]:
        """:meth:`import_text` for a parsed document."""
        world = world_of(doc)
        if world != self.world:
            raise FormatError(f"document is for world {world!r}, expected {self.world!r}")
        current = self.catalog()
        main, catalog = parse(
            doc,
            self.vocabulary,
            current,
            self.world,
            replace=True,
            check_spec=check_spec,
        )
        names = {a["name"] for a in doc["automata"]}
        order = [a for a in catalog.dependencies(main) if a.name in names]
        order.append(main)
        order += [
            catalog[n] for n in sorted(names) if n != main.name and n not in {a.name for a in order}
        ]
        for a in order:
            fit_transitions(catalog, a)
        out = []
        for a in order:
            if current.automata.get(a.name) == a:
                version = self.latest_version(a.name)
                if version is not None:
                    out.append(Imported(a.name, version, False))
                    continue
            out.append(Imported(a.name, self._store(a, catalog, None), True))
        self._catalog, self._seen = catalog, self.db.versions_added
        return out
