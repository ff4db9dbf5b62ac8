"""Sub-commands of the CLI; each module has ``register(subparsers)`` setting ``handler``."""

from __future__ import annotations

from types import ModuleType

from . import (
    inference_cmds,
    interop_cmds,
    plot_cmd,
    reproduce_cmd,
    run_cmd,
    suite_cmd,
    sweep_cmd,
    train_cmd,
    validate_cmd,
)

COMMANDS: tuple[ModuleType, ...] = (validate_cmd, inference_cmds, interop_cmds, plot_cmd, run_cmd,
                                    suite_cmd, train_cmd, reproduce_cmd, sweep_cmd)
