"""Errors that the command line turns into one line and an exit code."""


class VLAError(Exception):
    """A usage, configuration or input error: the CLI prints ``error: <message>`` and exits 2.

    The message must name the problem and how to fix it, on one line.
    """

    exit_code = 2


class ConfigError(VLAError):
    """A bad config key, value, task, robot or override."""


class DataError(VLAError):
    """A missing, corrupt or mismatched input file (episode, dataset, checkpoint)."""
