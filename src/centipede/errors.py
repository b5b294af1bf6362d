"""The errors a user can cause; the CLI prints each as one line and exits with status 2.

Kept in a module of their own so that every layer (config, the CLIs, the sweep) can raise
them without importing the others.
"""

from __future__ import annotations


class ConfigError(ValueError):
    """A configuration value is out of range or malformed; ``field`` names it (dotted)."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        super().__init__(f"{field_name}: {message}")


class UsageError(Exception):
    """A problem with the command line that is not a config field."""
