"""terminal-entry: the terminal entry of detachable ropeway vehicles.

The distribution installs one import package, ``terminal_entry``, whose
subpackages live in the repository's top-level folders:

* ``terminal_entry.envs``: the simulator (``terminal_entry.envs.physics``, no
  Gymnasium in it) and the Gymnasium environment ``TerminalEntry-v0``;
* ``terminal_entry.agents``: controllers with one ``predict()`` interface;
* ``terminal_entry.training``: the ``terminal-entry`` command and its jobs;
* ``terminal_entry.configs``: parameter sets and hyperparameters.

Importing this package registers ``TerminalEntry-v0``::

    import terminal_entry, gymnasium as gym
    env = gym.make("TerminalEntry-v0")
    env = gym.make("terminal_entry:TerminalEntry-v0")   # no import needed
"""
from importlib.metadata import PackageNotFoundError, version as _version

from .envs import ENV_ID  # noqa: F401  (registers TerminalEntry-v0)

try:
    __version__ = _version("terminal-entry")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["ENV_ID", "__version__"]
