"""``python -m muexact`` runs the command line."""

from muexact.cli import main

raise SystemExit(main())
