"""The exceptions of the rubsim package: one base, :class:`Error`, and one class per
kind of failure, each also an instance of the built-in exception it refines (so
``except ValueError`` still catches a refused config)."""

from __future__ import annotations

from typing import Optional

__all__ = ["Error", "ConfigError", "IntegrationError", "OutputExistsError"]


class Error(Exception):
    """Base class of every exception rubsim raises (``KeyboardInterrupt`` apart)."""


class ConfigError(Error, ValueError):
    """A config (file, text or dict) or an argument was refused.

    Parameters
    ----------
    message : str
        The CLI's message: key path, value and rule (and the TOML line when known).
    key_path : str or None
        The key the error is about (``rotor.disks[1].mass_kg``, ``contacts[0].radius``),
        or None when it is about no single key (a TOML syntax error, an argument such
        as ``threads=0``, a missing file).
    """

    key_path: Optional[str]

    def __init__(self, message: str, key_path: Optional[str] = None) -> None:
        super().__init__(message)
        self.key_path = key_path


class IntegrationError(Error, RuntimeError):
    """A run failed after its config was accepted: a time integration that did not
    finish (step size underflow, too many steps), a steady solve that failed, or a file
    that could not be written. The message is the CLI's."""


class OutputExistsError(Error, FileExistsError):
    """The output file (or one of its figures) exists and ``force=True`` was not
    given; the message names the file and says ``force=True``."""
