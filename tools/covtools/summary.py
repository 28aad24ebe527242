"""Reader of a run's summary.txt (covtrain and covrun write it): one
"key: value" line per figure, as programs/covtrain.c's summary() prints them
(experiment, seed, reward, method, episodes, env_steps, wall_s, lp_solves,
lp_failures, convergence_3, ..., greedy_success_E, greedy_ratio_E, log,
checkpoint).

It is parsed with the standard library's configparser (":" the only
delimiter, no interpolation, no comments, keys as written), under a section
header of its own, so that a value may hold ": " (a path, "resumed_at_episode:
5 (this process: ...)") and a malformed or repeated line is an error naming
the file and the line, not a silently wrong figure.
"""

import ast
import configparser

from .errors import BadInput

SECTION = "summary"


def parse(text, where="summary.txt"):
    """{key: value} of a summary's text; BadInput naming where and the line."""
    cp = configparser.ConfigParser(delimiters=(":",), interpolation=None, comment_prefixes=(),
                                   inline_comment_prefixes=(), strict=True,
                                   empty_lines_in_values=False, default_section="\0none")
    cp.optionxform = str
    try:
        cp.read_string(f"[{SECTION}]\n{text}", source=str(where))
    except configparser.DuplicateOptionError as e:
        raise BadInput(f"{where}: line {e.lineno - 1}: '{e.option}' given twice") from None
    except configparser.ParsingError as e:
        line, raw = e.errors[0]
        try:  # configparser gives the line's repr
            raw = ast.literal_eval(raw)
        except (ValueError, SyntaxError):
            pass
        raise BadInput(f"{where}: line {line - 1}: not 'key: value': {raw.strip()!r}") from None
    except configparser.Error as e:
        raise BadInput(f"{where}: not a summary ({e.message.splitlines()[0]})") from None
    out = dict(cp.items(SECTION))
    bad = [k for k in out if not k or " " in k]
    if bad:
        raise BadInput(f"{where}: '{bad[0]}' is not a key")
    return out


def read(path, missing_ok=False):
    """The summary of a file (a run folder's summary.txt); {} for a missing
    file when missing_ok."""
    try:
        text = open(path, encoding="utf-8", errors="strict").read()
    except FileNotFoundError:
        if missing_ok:
            return {}
        raise BadInput(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput(f"{path}: cannot read: {e}") from None
    return parse(text, path)
