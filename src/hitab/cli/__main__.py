"""``python -m hitab.cli``: the command line."""

from hitab.cli import main

main()
