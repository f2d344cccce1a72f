"""``python -m modcad`` runs the command line."""

from modcad.cli import main

main()
