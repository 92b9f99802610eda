"""The user's input errors: each is reported by ``scheetah`` as one line and exit code 2.

Anything else that escapes a command is a bug in scheetah and keeps its traceback.
"""

from __future__ import annotations


class InputError(Exception):
    """Bad input from the user (a flag, a file, a folder): one line, exit 2."""


class UserError(InputError):
    """A command-line problem found by a command itself."""
