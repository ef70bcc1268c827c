"""Exceptions clshade raises for expected failures; the CLI prints them as one line."""

from __future__ import annotations


class ClshadeError(Exception):
    """Base class: an expected failure with a message fit to show a user as is.
    ``exit_code``: the command line's exit status for it."""

    exit_code = 2


class SceneError(ClshadeError):
    """A scene, mesh or option is malformed.  ``key`` names the offending field."""

    def __init__(self, message: str, key: str | None = None) -> None:
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}" if key else message)

    def within(self, prefix: str) -> SceneError:
        """The same error with ``prefix`` (a file, a table) put in front of its key."""
        key = f"{prefix}.{self.key}" if self.key else prefix
        return SceneError(self.message, key)


class OutputError(ClshadeError):
    """A result could not be written (a read-only or full disk, a missing folder): nothing
    was left behind, and nothing existing was touched."""

    exit_code = 3


class ClusterError(ClshadeError):
    """A Ray cluster could not be reached at the address given."""

    exit_code = 4


class DeviceError(ClshadeError):
    """No usable OpenCL platform or device, or a request the device cannot hold."""


class KernelBuildError(ClshadeError):
    """An OpenCL program failed to build; the message names the kernel file and line."""
