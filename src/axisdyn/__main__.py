"""``python -m axisdyn`` runs the command line."""

from axisdyn.cli import main

main()
