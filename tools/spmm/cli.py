"""Command line of the offline tool: `spmm COMMAND …` (`spmm COMMAND --help` for each).

Exit status (docs/limits.md): 0 done, 1 bad input or a refused or failed write, 2 bad usage
(argparse), 128 + N when signal N stopped it (130 SIGINT, 143 SIGTERM, 129 SIGHUP).
"""

import argparse
import signal
import sys

from spmm import __version__
from spmm.commands import (
    demo,
    environment,
    eval_probes,
    fit,
    fit_catalogue,
    info,
    pack,
    report,
    synth,
)
from spmm.errors import Interrupted, SPMMError
from spmm.interrupts import received, signals_as_exceptions

COMMANDS = (synth, info, fit, fit_catalogue, report, pack, eval_probes, demo, environment)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="spmm",
        description="Read or synthesise BTFs, fit Sparse Parametric Mixture Models, and pack "
        "them for the web viewer.",
    )
    parser.add_argument("--version", action="version", version=f"spmm-tools {__version__}")
    parser.add_argument(
        "--memory-budget",
        type=_size,
        metavar="SIZE",
        help="most memory one input or working set may take, e.g. 8G or 512M (default: 75 %% "
        "of the machine's memory; docs/limits.md)",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def _size(text):
    from spmm.io.memory_budget import parse_size

    try:
        return parse_size(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def main(argv=None):
    """Run one command; returns the exit status (0 ok, 1 bad input, 2 bad usage, 128 + N after
    signal N). SIGINT, SIGTERM and SIGHUP unwind through the atomic writers, which remove their
    temporaries; a command run from inside another (`spmm demo`) leaves them to the outer one."""
    args = build_parser().parse_args(argv)
    if args.memory_budget is not None:  # a command run by `spmm demo` keeps the outer budget
        from spmm.io.memory_budget import set_budget

        set_budget(args.memory_budget)
    with signals_as_exceptions() as outermost:
        try:
            status = _run(args)
        except Interrupted as e:
            if not outermost:
                raise
            return _interrupted(args, e.signum)
        if outermost and status and received() is not None:
            return _interrupted(args, received())  # the signal ended it through a cleanup
        return status


def _run(args):
    try:
        args.run(args)
    except SPMMError as e:
        _error(args, e)
        return 1
    except BrokenPipeError:  # output piped into `head` and closed: not an error of ours
        sys.stderr.close()
        return 0
    except OSError as e:  # a read or write the command did not expect to fail
        name = f"{e.filename}: " if e.filename is not None else ""
        _error(args, f"{name}{e.strerror or e}")
        return 1
    except MemoryError:
        # float16 storage halves a BTF array: worth saying only where float32 was asked for.
        hint = " (try --storage float16)" if getattr(args, "storage", None) == "float32" else ""
        _error(args, f"out of memory{hint}")
        return 1
    except KeyboardInterrupt:  # SIGINT where the handlers could not be installed
        print(f"spmm {args.command}: interrupted (SIGINT)", file=sys.stderr)
        return 128 + signal.SIGINT
    return 0


def _error(args, message):
    print(f"spmm {args.command}: error: {message}", file=sys.stderr)


def _interrupted(args, signum):
    name = signal.Signals(signum).name
    print(
        f"spmm {args.command}: interrupted ({name}); nothing half-written is left", file=sys.stderr
    )
    return 128 + signum
