"""The benchmarks' shared command line: no abbreviated options, counts that must be positive.

argparse is enough for a script with a handful of options; what it does not do by default is
refuse ``--seed`` when the option is ``--seeds`` (abbreviations) and name the option when a
count is zero or negative. :func:`parser` and :func:`positive` add those two.
"""

from __future__ import annotations

import argparse


def parser(doc: str | None) -> argparse.ArgumentParser:
    """An argument parser described by the first line of ``doc`` that refuses abbreviations."""
    first = (doc or "").strip().splitlines()
    return argparse.ArgumentParser(description=first[0] if first else None, allow_abbrev=False)


def _at_least(low: int, text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"must be at least {low}, got {value}")
    return value


def positive(text: str) -> int:
    """An integer of at least 1 (argparse names the option when this raises)."""
    return _at_least(1, text)


def non_negative(text: str) -> int:
    """An integer of at least 0."""
    return _at_least(0, text)
