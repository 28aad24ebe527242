"""Bad input ends a tool with one line on stderr and exit status 2."""

import argparse
import functools
import os
import sys

EXIT_BAD_INPUT = 2


class BadInput(Exception):
    """A problem with what the user gave: reported in one line, exit 2."""


PROG = "covtools"  # the running command (set by cli), for warnings


_SEEN = set()


def warn(msg, once=None):
    """A warning line on stderr naming the running command; with once (a
    key), said only the first time in the command."""
    if once is not None:
        if once in _SEEN:
            return
        _SEEN.add(once)
    print(f"{PROG}: warning: {msg}", file=sys.stderr)


def cli(prog):
    """Decorates a main(argv) so that BadInput, a broken pipe and Ctrl-C end
    the program with one line and no traceback."""

    def wrap(fn):
        @functools.wraps(fn)
        def main(argv=None, **kw):
            global PROG
            PROG = prog  # warnings name the command that prints them
            _SEEN.clear()
            try:
                rc = fn(argv, **kw)
            except BadInput as e:
                msg = " ".join(str(e).split())  # one line, whatever it holds
                print(f"{prog}: {msg}", file=sys.stderr)
                return EXIT_BAD_INPUT
            except KeyboardInterrupt:
                print(file=sys.stderr)
                return 130
            except BrokenPipeError:
                # e.g. covreport DIR | head: not an error of ours
                try:
                    devnull = os.open(os.devnull, os.O_WRONLY)
                    os.dup2(devnull, sys.stdout.fileno())
                except OSError:
                    pass
                return 1
            return 0 if rc is None else rc

        return main

    return wrap


class ArgParser(argparse.ArgumentParser):
    """argparse whose usage errors are BadInput too: one line, exit 2."""

    def error(self, message):
        raise BadInput(f"{message} (see {self.prog} --help)")
