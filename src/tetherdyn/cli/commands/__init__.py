"""CLI subcommands beyond the core ones, one module each.

A module here registers its command with ``tetherdyn.cli.command``; the parser imports
every module of this package when it is built, so adding a command never edits cli.py.
"""
