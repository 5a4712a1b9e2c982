"""Subcommands of the ``muexact`` command line, one module each (see ``muexact.cli``)."""
