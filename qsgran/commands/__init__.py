"""Subcommands of the ``qsgran`` command line, one module each (see :mod:`qsgran.cli`)."""
