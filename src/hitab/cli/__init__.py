"""The ``hitab`` command line (Typer).

Every user error (a malformed file, an unknown name) is printed as one ``error:`` line on stderr
with exit code 1, never as a traceback.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console

from hitab.domains import get_world
from hitab.errors import HitabError

if TYPE_CHECKING:
    from hitab.model.automaton import Automaton, Catalog
    from hitab.training.curriculum import Lesson
    from hitab.training.storage import Database

app = typer.Typer(
    name="hitab",
    help="Train agent behaviors by demonstration (HiTAB).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
err = Console(stderr=True, highlight=False)
out = Console(highlight=False, soft_wrap=True)


@app.callback()
def _options(
    backend: Annotated[
        str | None,
        typer.Option(
            envvar="HITAB_BACKEND",
            help="runtime backend: numba (compiled, the default where Numba imports) or numpy",
        ),
    ] = None,
) -> None:
    """Options of every command."""
    if backend is not None:
        from hitab.runtime.backend import ENV, resolve_backend

        # The environment carries the choice to every runtime, worker processes included.
        os.environ[ENV] = resolve_backend(backend)


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a broken or half-removed installation
        return False


def _needs(extra: str, *modules: str) -> None:
    """Refuse a command whose optional dependencies are missing, naming the extra to install."""
    missing = [m for m in modules if not _installed(m)]
    if missing:
        raise HitabError(
            f"this command needs hitab's {extra!r} extra ({', '.join(missing)} not installed): "
            f"pip install 'hitab[{extra}]'"
        )


def _read_document(path: Path) -> bytes:
    """The bytes of a document file, reading no more than the size limit (``/dev/zero``, a
    pipe or a huge file would otherwise be read until memory runs out)."""
    from hitab.model.document import MAX_DOCUMENT_BYTES

    try:
        with path.open("rb") as fh:
            data = fh.read(MAX_DOCUMENT_BYTES + 1)
    except OSError as e:
        raise HitabError(f"cannot read {path}: {e.strerror or e}") from None
    if len(data) > MAX_DOCUMENT_BYTES:
        raise HitabError(
            f"{path} holds more than {MAX_DOCUMENT_BYTES} bytes, the limit of a document"
        )
    return data


def _load(path: Path) -> tuple[Automaton, Catalog, str]:
    from hitab.learn import check_spec
    from hitab.model.document import loads, parse, world_of

    doc = loads(_read_document(path))
    world_name = world_of(doc)
    world = get_world(world_name)
    main, catalog = parse(doc, world.VOCABULARY, check_spec=check_spec)
    return main, catalog, world_name


@app.command()
def show(file: Annotated[Path, typer.Argument(help="an automaton JSON file")]) -> None:
    """Print an automaton as states, a text state graph and readable transition rules."""
    from hitab.learn.render import describe

    main, catalog, world = _load(file)
    out.print(f"world: {world}", markup=False)
    for dep in catalog.dependencies(main):
        out.print(describe(dep, catalog), markup=False)
        out.print("", markup=False)
    out.print(describe(main, catalog), markup=False)


@app.command()
def check(file: Annotated[Path, typer.Argument(help="an automaton JSON file")]) -> None:
    """Validate an automaton file: structure, references, bindings, recursion, learnability."""
    from hitab.learn import fit_transitions

    main, catalog, world = _load(file)
    automata = [*catalog.dependencies(main), main]
    for a in automata:
        fit_transitions(catalog, a)
    n_ex = sum(len(a.examples) for a in automata)
    out.print(
        f"ok: {main.name} for world {world} ({len(automata)} automata, {n_ex} examples)",
        markup=False,
    )


@app.command()
def demo(
    agents: Annotated[int, typer.Option(help="agents in the team")] = 500,
    steps: Annotated[int, typer.Option(help="timesteps to run the team")] = 300,
    seed: Annotated[int, typer.Option(help="world seed")] = 0,
    save: Annotated[Path | None, typer.Option(help="write the learned automaton here")] = None,
) -> None:
    """Headless demo: demonstrate a behavior with a scripted teacher, learn it, run a team."""
    from hitab.domains.testbed.demo import run_demo

    run_demo(agents=agents, steps=steps, seed=seed, save=save, console=out)


def _token(token: str | None, token_file: Path | None) -> tuple[str | None, str]:
    """The access token of ``hitab serve`` and where it came from (for the banner)."""
    import os

    from hitab.app.access import check_token, read_token_file

    from_env = token is not None and os.environ.get("HITAB_TOKEN") == token
    if token is not None and token_file is not None and not from_env:
        raise HitabError("give the access token once: --token or --token-file")
    if token_file is not None:  # it wins over HITAB_TOKEN, as a command line option would
        return read_token_file(token_file), f"the token in {token_file}"
    if token is None:
        return None, ""
    return check_token(token), f"the token from {'HITAB_TOKEN' if from_env else '--token'}"


@app.command()
def serve(
    host: Annotated[str, typer.Option(help="address to listen on")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="port to listen on")] = 8765,
    token: Annotated[
        str | None,
        typer.Option(
            envvar="HITAB_TOKEN",
            show_envvar=True,
            help="access token, required to listen beyond this machine (HITAB_TOKEN or "
            "--token-file keep it out of the process list)",
        ),
    ] = None,
    token_file: Annotated[
        Path | None, typer.Option(help="read the access token from the first line of this file")
    ] = None,
    allow_origin: Annotated[
        list[str] | None,
        typer.Option(
            help="also let pages from this origin use the trainer, e.g. "
            "https://trainer.example.org (repeatable; the trainer's own names need none)"
        ),
    ] = None,
    db: Annotated[
        Path, typer.Option(envvar="HITAB_DB", help="SQLite database of sessions and library")
    ] = Path("hitab.sqlite"),
    world: Annotated[str, typer.Option(help="world of the first session")] = "testbed",
) -> None:
    """Run the web trainer at http://HOST:PORT (train, test, correct and save behaviors)."""
    _needs("app", "fastapi", "uvicorn", "websockets")
    from hitab.app.access import Access
    from hitab.app.server import check_bind
    from hitab.app.server import serve as run_server

    secret, where = _token(token, token_file)
    origins = tuple(allow_origin or ())
    check_bind(host, secret)
    Access(host, port, secret, origins)  # a bad --allow-origin fails before anything starts
    url = f"http://{'[' + host + ']' if ':' in host else host}:{port}/"
    banner = [f"hitab trainer on {url}  (database: {db})"]
    if secret:
        # The token itself is never printed: terminals and logs keep what they show.
        banner.append(f"access token required: open {url}?token=... with {where}")
    # The trainer runs the numpy backend unless --backend (or HITAB_BACKEND) says otherwise:
    # its teams run fast enough on numpy (docs/trainer.md#speed), while compiling kernels in the
    # server's process (a minute or more on a fresh install) would starve its frames and
    # replies of the interpreter meanwhile.
    from hitab.runtime.backend import ENV

    os.environ.setdefault(ENV, "numpy")
    run_server(
        db=db, host=host, port=port, token=secret, world=world, allow_origins=origins, banner=banner
    )


DbOption = Annotated[
    Path,
    typer.Option(envvar="HITAB_DB", help="SQLite database of sessions and library (env HITAB_DB)"),
]
OutOption = Annotated[
    Path, typer.Option("--out", help="folder of the report (the repository's: docs/results)")
]
"""An experiment's report folder (each command gives its own default)."""
WorkersOption = Annotated[int, typer.Option(help="worker processes (0: one per core)", min=0)]
experiment_app = typer.Typer(help="Reproduce the dissertation's experiments and write reports.")
app.add_typer(experiment_app, name="experiment")


def _domain_options(args: list[str]) -> dict[str, list[str]]:
    """A curriculum's own options from the words ``hitab train`` does not know itself
    (``--design X``, ``--design=X``), each option's values in order."""
    given: dict[str, list[str]] = {}
    words = iter(args)
    for word in words:
        if not word.startswith("--") or len(word) < 3:
            raise HitabError(f"unexpected argument {word!r} (options are written --name value)")
        name, eq, value = word[2:].partition("=")
        if not eq:
            following = next(words, None)
            if following is None or following.startswith("--"):
                raise HitabError(f"option --{name} needs a value")
            value = following
        given.setdefault(name.replace("-", "_"), []).append(value)
    return given


@app.command(context_settings={"allow_extra_args": True, "ignore_unknown_options": True})
def train(
    ctx: typer.Context,
    domain: Annotated[str, typer.Argument(help="the domain whose curriculum to teach")],
    db: DbOption = Path("hitab.sqlite"),
    seed: Annotated[int, typer.Option(help="the curriculum's seed", min=0)] = 0,
    lesson: Annotated[
        list[str] | None,
        typer.Option(help="teach only this lesson (repeatable; the others' are the library's)"),
    ] = None,
    show: Annotated[
        bool, typer.Option("--list", help="list the lessons and the domain's options; teach none")
    ] = False,
    out_file: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="also write the trained behaviors as the JSON file the "
            "domain's experiments read (foraging: behaviors.json)",
        ),
    ] = None,
) -> None:
    """Teach a domain's curriculum with its scripted demonstrators into the library.

    A domain's own options follow the others (--list shows them), e.g. foraging's --design D
    and --effort F, keepaway's --decomposition A|B (repeatable).
    """
    import json

    from rich.progress import Progress

    from hitab.domains import get_domain
    from hitab.training.library import Library
    from hitab.training.storage import Database

    spec = get_domain(domain)
    if spec.curriculum is None:
        raise HitabError(f"domain {domain!r} declares no curriculum to train")
    curriculum = spec.curriculum
    options = curriculum.parse(_domain_options(ctx.args))
    plan = spec.lessons(options)
    if show:
        out.print(f"{domain}: {curriculum.summary}", markup=False)
        for les in plan:
            o = les.outline()
            rounds = f", {o['rounds']} rounds" if o["rounds"] else ""
            out.print(
                f"  {o['name']}: {o['summary']} (states {', '.join(o['states'])}; "
                f"features {', '.join(o['features']) or 'none'}; "
                f"episodes: at most {o['episodes']}{rounds})",
                markup=False,
            )
        for opt in curriculum.options:
            out.print(f"  --{opt.name.replace('_', '-')}: {opt.help}", markup=False)
        return
    if out_file is not None and curriculum.export is None:
        raise HitabError(f"domain {domain!r} writes no behaviors file: they are in the library")
    chosen = curriculum.select(lesson, **options)  # a bad name fails before the database opens
    done: list[str] = []
    doc: dict[str, Any] | None = None
    with Database(db) as database, Progress(console=err, transient=True) as bar:
        task = bar.add_task("training", total=len(chosen))

        def step(les: Lesson) -> None:
            bar.update(task, description=f"training {les.name}", completed=len(done))
            done.append(les.name)

        taught = spec.train(database, seed=seed, options=options, lessons=lesson, progress=step)
        if out_file is not None and curriculum.export is not None:
            library = Library(database, spec.world)
            doc = curriculum.export(library, taught, curriculum.values(**options))
    out.print(f"trained into {db} (world {domain}):", markup=False)
    for t in taught.values():
        out.print(f"  {t.describe()}", markup=False)
    if out_file is not None and doc is not None:
        try:
            out_file.parent.mkdir(parents=True, exist_ok=True)
            out_file.write_text(json.dumps(doc) + "\n")
        except OSError as e:
            raise HitabError(f"cannot write {out_file}: {e.strerror or e}") from None
        out.print(f"wrote {out_file}", markup=False)


@experiment_app.command("servo")
def experiment_servo(
    db: DbOption = Path("hitab.sqlite"),
    seed: Annotated[int, typer.Option(help="training seed", min=0)] = 0,
    trials: Annotated[int, typer.Option(help="test trials per starting position", min=1)] = 10,
    sweep: Annotated[int, typer.Option(help="extra training seeds to report", min=0)] = 9,
    report: Annotated[
        Path,
        typer.Option(
            "--out", "--report", help="folder of the report (the repository's: docs/results)"
        ),
    ] = Path("hitab-results/servo"),
) -> None:
    """Train the servo behaviors into the library, test them, and write the report."""
    import json

    from rich.progress import Progress

    from hitab.experiments.servo import TASKS, run, write_report
    from hitab.training.library import Library
    from hitab.training.storage import Database

    with Database(db) as database, Progress(console=err, transient=True) as bar:
        total = 2 * len(TASKS) + sweep
        task = bar.add_task("servo experiment", total=total)

        def step(label: str) -> None:
            bar.update(task, description=label, advance=1)

        result = run(
            Library(database, get_world("servo")),
            seed=seed,
            trials=trials,
            sweep=sweep,
            progress=step,
        )
    for path in write_report(result, report):
        out.print(f"wrote {path}", markup=False)
    out.print(json.dumps(result.summary()), markup=False)


def _at_least(option: str, value: int, low: int) -> None:
    """Reject a count below ``low`` with a message naming the option."""
    if value < low:
        raise HitabError(f"{option} must be at least {low}, got {value}")


def _names(option: str, text: str, known: tuple[str, ...]) -> tuple[str, ...]:
    """A comma-separated choice of names, each one of ``known``."""
    chosen = tuple(n.strip() for n in text.split(",") if n.strip())
    bad = [n for n in chosen if n not in known]
    if bad or not chosen:
        raise HitabError(
            f"{option} got {', '.join(bad) or 'nothing'}, expected some of: {', '.join(known)}"
        )
    return chosen


def _choice(option: str, value: str, known: tuple[str, ...]) -> str:
    """One of ``known``, with a message naming the option otherwise."""
    if value not in known:
        raise HitabError(f"{option} got {value!r}, expected one of: {', '.join(known)}")
    return value


@experiment_app.command("unlearning")
def experiment_unlearning(
    reps: Annotated[int, typer.Option(help="repetitions")] = 1000,
    workers: Annotated[
        int | None, typer.Option(help="worker processes (default: one per CPU)")
    ] = None,
    seed: Annotated[int, typer.Option(help="base seed")] = 0,
    protocol: Annotated[
        str, typer.Option(help="ue-std (naive = U+E, noise std) or literal (U+C+E, variance)")
    ] = "ue-std",
    naive: Annotated[
        str | None, typer.Option(help="override the protocol's naive training set: u+e or u+c+e")
    ] = None,
    noise: Annotated[
        str | None, typer.Option(help="override the protocol's noise reading: std or variance")
    ] = None,
    clip: Annotated[
        bool | None,
        typer.Option("--clip/--no-clip", help="override: clip noisy values to their bounds"),
    ] = None,
    refit: Annotated[
        str, typer.Option(help="rebuild after deletions only (on-removal) or after each example")
    ] = "on-removal",
    ties: Annotated[
        str, typer.Option(help="K-NN vote ties: to the nearest tied neighbour or the lower label")
    ] = "nearest",
    class_order: Annotated[
        str, typer.Option(help="number the classes as loaded (natural) or reversed")
    ] = "natural",
    datasets: Annotated[str, typer.Option(help="comma-separated: iris,glass,wine")] = (
        "iris,glass,wine"
    ),
    classifiers: Annotated[
        str, typer.Option(help="comma-separated: 1-NN,3-NN,C4.5,C4.5+PEP,SVM")
    ] = "1-NN,3-NN,C4.5,C4.5+PEP,SVM",
    compare: Annotated[
        list[str] | None,
        typer.Option(help="LABEL=CSV of another run to report beside this one (repeatable)"),
    ] = None,
    out_dir: Annotated[Path, typer.Option("--out", help="output folder")] = Path(
        "hitab-results/unlearning"
    ),
    name: Annotated[str, typer.Option(help="file name stem of the report, CSV and JSON")] = (
        "unlearning"
    ),
    quiet: Annotated[bool, typer.Option(help="log no progress")] = False,
    report_only: Annotated[
        bool, typer.Option(help="do not run: rewrite NAME.md from NAME.csv.gz and NAME.json")
    ] = False,
    update: Annotated[
        bool,
        typer.Option(help="run only these classifiers and data sets; replace their trials in NAME"),
    ] = False,
) -> None:
    """Unlearning (Tables 5.1-5.3): run the repetitions, write NAME.md, NAME.csv.gz, NAME.json."""
    import os

    from hitab.experiments.unlearning import command
    from hitab.experiments.unlearning.design import (
        CLASS_ORDERS,
        CLASSIFIERS,
        DATASETS,
        NAIVES,
        NOISES,
        PROTOCOLS,
        TIES,
        Settings,
    )
    from hitab.learn.unlearning import REFITS

    n_workers = (os.cpu_count() or 1) if workers is None else workers
    _at_least("--reps", reps, 1)
    _at_least("--workers", n_workers, 1)
    _at_least("--seed", seed, 0)
    chosen = PROTOCOLS[_choice("--protocol", protocol, tuple(PROTOCOLS))]
    settings = Settings(
        reps=reps,
        seed=seed,
        datasets=_names("--datasets", datasets, DATASETS),
        classifiers=_names("--classifiers", classifiers, tuple(CLASSIFIERS)),
        refit=_choice("--refit", refit, REFITS),
        naive=chosen.naive if naive is None else _choice("--naive", naive, tuple(NAIVES)),
        noise=chosen.noise if noise is None else _choice("--noise", noise, NOISES),
        clip=chosen.clip if clip is None else clip,
        ties=_choice("--ties", ties, TIES),
        class_order=_choice("--class-order", class_order, CLASS_ORDERS),
    )
    if update and report_only:
        raise HitabError("--update runs trials, --report-only does not: give one of them")
    others = [command.parse_other(c) for c in compare or []]
    # The command line as it would reproduce this, in one canonical spelling.
    head = [f"--reps {reps}", f"--workers {n_workers}", f"--seed {seed}", f"--protocol {protocol}"]
    head += [f"--naive {naive}"] if naive is not None else []
    head += [f"--noise {noise}"] if noise is not None else []
    head += [] if clip is None else ["--clip" if clip else "--no-clip"]
    head += [f"--refit {refit}"] if refit != "on-removal" else []
    head += [f"--ties {ties}"] if ties != TIES[0] else []
    head += [f"--class-order {class_order}"] if class_order != CLASS_ORDERS[0] else []
    head += [f"--datasets {','.join(settings.datasets)}"] if settings.datasets != DATASETS else []
    if settings.classifiers != tuple(CLASSIFIERS):
        head.append(f"--classifiers {','.join(settings.classifiers)}")
    head += ["--update"] if update else []
    tail = [f"--compare '{c}'" for c in compare or []] + [f"--out {out_dir}"]
    tail += [f"--name {name}"] if name != "unlearning" else []
    if report_only:
        text = " ".join(["hitab experiment unlearning --report-only", *tail])
        written = command.rewrite_report(command=text, out=out_dir, name=name, compare=others)
    else:
        written = command.run(
            settings,
            command=" ".join(["hitab experiment unlearning", *head, *tail]),
            workers=n_workers,
            out=out_dir,
            name=name,
            compare=others,
            quiet=quiet,
            update=update,
        )
    for path in written:
        out.print(f"wrote {path}", markup=False)


@experiment_app.command("classifier-cv")
def experiment_classifier_cv(
    seed: Annotated[int, typer.Option(help="fold shuffling seed")] = 0,
    folds: Annotated[int, typer.Option(help="number of folds")] = 10,
    datasets: Annotated[str, typer.Option(help="comma-separated: iris,wine,glass")] = (
        "iris,wine,glass"
    ),
    out_dir: Annotated[Path, typer.Option("--out", help="output folder")] = Path(
        "hitab-results/classifier-cv"
    ),
) -> None:
    """Cross-validated accuracy of C4.5, K-NN and the SVM on Iris, Wine and Glass (and CART)."""
    from hitab.experiments.classifier_cv import DATASETS, cross_validate, write_report

    _at_least("--folds", folds, 2)
    _at_least("--seed", seed, 0)
    chosen = _names("--datasets", datasets, DATASETS)
    results = cross_validate(seed=seed, folds=folds, datasets=chosen)
    line = f"hitab experiment classifier-cv --seed {seed} --folds {folds}"
    if chosen != DATASETS:
        line += f" --datasets {','.join(chosen)}"
    for path in write_report(results, out_dir, command=f"{line} --out {out_dir}"):
        out.print(f"wrote {path}", markup=False)


def _existing(db: Path) -> Database:
    """Open a database that must exist already (listing or exporting creates nothing)."""
    from hitab.training.storage import Database

    if str(db) != ":memory:" and not db.exists():
        raise HitabError(f"no database at {db} (train or import something first, or pass --db)")
    return Database(db)


def _world_of_name(database: Database, name: str, world: str | None) -> str:
    rows = [r for r in database.latest(world) if r.name == name]
    if not rows:
        have = sorted({r.name for r in database.latest(world)})
        where = f" of world {world!r}" if world else ""
        raise HitabError(
            f"no automaton {name!r} in the library{where} of {database.path} "
            f"(automata: {', '.join(have) or 'none'})"
        )
    worlds = sorted({r.world for r in rows})
    if len(worlds) > 1:
        raise HitabError(f"{name!r} exists in worlds {', '.join(worlds)}: choose one with --world")
    return worlds[0]


def _level_rows(
    database: Database, key: str
) -> list[tuple[str, int, int, int, int, int, tuple[str, ...]]]:
    """The listing of a controller level's library (``"<world>:L<level>"``), read from the
    stored documents: parsing them needs the level's vocabulary, which only a team has."""
    from hitab.model.document import loads

    out = []
    for row in database.latest(key):
        doc = loads(row.document)
        automata = {a["name"]: a for a in doc["automata"]}
        main = automata[row.name]
        runs = {str(s.get("run", "")).split("(")[0] for s in main["states"]}
        uses = tuple(sorted(runs & (set(automata) - {row.name})))
        versions = database.count_versions(key, row.name)
        out.append(
            (row.name, row.version, versions, row.n_examples, row.n_provided,
             len(main["states"]), uses)
        )  # fmt: skip
    return out


@app.command("library")
def library_list(
    db: DbOption = Path("hitab.sqlite"),
    world: Annotated[str | None, typer.Option(help="only this world's automata")] = None,
) -> None:
    """List the library's automata (latest versions) with their sample counts."""
    from rich.table import Table

    from hitab.training.library import Library

    with _existing(db) as database:
        worlds = sorted({r.world for r in database.latest(world)})
        table = Table("world", "automaton", "version", "samples", "provided", "states", "uses")
        n = 0
        for w in worlds:
            if ":L" in w:  # a controller level's library: its vocabulary is its team's
                rows = _level_rows(database, w)
            else:
                rows = [
                    (e.name, e.version, e.versions, e.counts.total, e.counts.provided, e.states,
                     e.uses)
                    for e in Library(database, get_world(w)).entries()
                ]  # fmt: skip
            for name, version, versions, total, provided, states, uses in rows:
                n += 1
                table.add_row(
                    w,
                    name,
                    f"{version} of {versions}",
                    str(total),
                    str(provided),
                    str(states),
                    ", ".join(uses) or "-",
                )
    if not n:
        out.print(f"the library in {db} is empty", markup=False)
        return
    out.print(table)


@app.command("export")
def export(
    name: Annotated[str, typer.Argument(help="library automaton to export")],
    db: DbOption = Path("hitab.sqlite"),
    world: Annotated[str | None, typer.Option(help="its world, if the name is ambiguous")] = None,
    version: Annotated[int | None, typer.Option(help="a version (default: latest)")] = None,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="write here instead of stdout")
    ] = None,
) -> None:
    """Export a library automaton, with everything it runs, as a hitab.automaton/1 document."""
    from hitab.training.library import Library

    with _existing(db) as database:
        w = _world_of_name(database, name, world)
        text = Library(database, get_world(w)).export_text(name, version)
    if output is None:
        sys.stdout.write(text)
        return
    try:
        output.write_text(text, encoding="utf-8")
    except OSError as e:
        raise HitabError(f"cannot write {output}: {e.strerror or e}") from None
    out.print(f"wrote {name} to {output}", markup=False)


@app.command("import")
def import_(
    file: Annotated[Path, typer.Argument(help="a hitab.automaton/1 JSON document")],
    db: DbOption = Path("hitab.sqlite"),
) -> None:
    """Validate a document and add its automata to the library as new versions."""
    from hitab.model.document import loads, world_of
    from hitab.training.library import Library
    from hitab.training.storage import Database

    doc = loads(_read_document(file))
    with Database(db) as database:
        done = Library(database, get_world(world_of(doc))).import_document(doc)
    for item in done:
        what = "imported as" if item.stored else "unchanged,"
        out.print(f"{item.name}: {what} version {item.version}", markup=False)


def main() -> None:
    """Entry point: run the app, turning user errors into one-line messages."""
    try:
        app()
    except HitabError as e:
        err.print(f"error: {e}", markup=False, soft_wrap=True)  # one line, however long
        sys.exit(1)
    except OSError as e:  # an unreadable input or unwritable output folder, a full disk ...
        err.print(f"error: {e}", markup=False, soft_wrap=True)
        sys.exit(1)


# The foraging, keepaway and prior (chapter 3) experiments live in their own modules (registered
# on the experiment app above when imported).
from hitab.cli import foraging as _foraging  # noqa: E402, F401
from hitab.cli import keepaway as _keepaway  # noqa: E402, F401
from hitab.cli import prior as _prior  # noqa: E402, F401
