"""The entry point :func:`main`: parse the command line, run its command, and turn what
went wrong into one line on stderr and an exit status (:mod:`auvfleet.cli.status`)."""

from __future__ import annotations

import sys

from auvfleet.cli.export import cmd_export, cmd_view
from auvfleet.cli.help import algorithm_in
from auvfleet.cli.interrupt import CtrlC
from auvfleet.cli.output import DEFAULT_FOLDERS, OutputFolder
from auvfleet.cli.pareto import cmd_pareto
from auvfleet.cli.parser import build_parser
from auvfleet.cli.plan import cmd_env, cmd_init_quality, cmd_plan
from auvfleet.cli.reproduce import cmd_reproduce
from auvfleet.cli.run import cmd_run
from auvfleet.cli.scenario import cmd_scenario
from auvfleet.cli.status import (
    EXIT_BAD_INPUT,
    EXIT_INTERRUPTED,
    EXIT_NOT_SUCCESS,
    EXIT_OK,
    UsageError,
)
from auvfleet.scenario.load import ScenarioError

__all__ = ["main", "os_error_line"]


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``auvfleet`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser(algorithm_in(argv)).parse_args(argv)
    args.argv = argv
    handlers = {
        "scenario": cmd_scenario,
        "env": cmd_env,
        "plan": cmd_plan,
        "init-quality": cmd_init_quality,
        "run": cmd_run,
        "reproduce": cmd_reproduce,
        "export": cmd_export,
        "view": cmd_view,
        "pareto": cmd_pareto,
    }
    if args.command in DEFAULT_FOLDERS:
        args.outputs = OutputFolder(
            args.command,
            argv,
            {
                "scenario": args.scenario,
                "seed": getattr(args, "seed", None),
                "algorithm": getattr(args, "algorithm", None),
            },
        )
    status, code = "failed", EXIT_BAD_INPUT
    ctrl_c = CtrlC()
    try:
        try:
            with ctrl_c:
                code = handlers[args.command](args)
        except Exception:
            if ctrl_c.received:  # an error the interruption caused (cli.interrupt)
                raise KeyboardInterrupt from None
            raise
        status = {EXIT_OK: "ok", EXIT_NOT_SUCCESS: "not-success"}.get(code, "failed")
        return code
    except ScenarioError as exc:
        for line in exc.problems:
            print(line, file=sys.stderr)
        return EXIT_BAD_INPUT
    except UsageError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        # Ctrl-C: one line, no traceback; files are written atomically, so none is half
        # written, and a folder this run made is removed (auvfleet.cli.output).
        status, code = "interrupted", EXIT_INTERRUPTED
        print("\ninterrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        status = "ok"
        return EXIT_OK
    except MemoryError:
        # The last line of defence: the scenario's sizes are capped when it is loaded, but
        # a population or sample count can still ask for more than the machine has.
        print(
            "memory: the input asks for more memory than this machine has (lower the "
            "particles, samples, grids or the domain)",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except OSError as exc:  # a full disk, an unwritable folder: atomic writes left no part
        print(os_error_line(exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        if getattr(args, "outputs", None) is not None:
            args.outputs.close(status, code)


def os_error_line(exc: OSError) -> str:
    """One line naming the file an I/O error is about and what happened."""
    what = exc.strerror or str(exc) or type(exc).__name__
    return f"cannot write {exc.filename}: {what}" if exc.filename else f"I/O error: {what}"
