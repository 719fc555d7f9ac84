"""``python -m wbid ARGS`` for test_cli_errors.py, each run in its own process forked from this
one once wbid's CLI is imported, which spares each case the ≈ 0.5 s of interpreter start and
imports.

    python cli_fork_server.py

imports ``wbid.cli`` and the modules its argument checks import, then writes one JSON line
``{"stdout": ..., "stderr": ...}``: what those imports printed (a fresh ``python -m wbid``
prints it too; the client requires it empty). Then, for every JSON line ``{"args": [...],
"timeout": s}`` on stdin, it forks a child that runs the package's ``__main__`` module as
``python -m wbid`` does (``runpy.run_module(alter_sys=True)``; stdin /dev/null, stdout and
stderr to files) and leaves through the interpreter's own exit: an uncaught exception prints its
traceback and exits 1, ``SystemExit`` gives the exit code, atexit handlers and the interpreter's
finalization run. It answers one JSON line ``{"returncode", "stdout", "stderr"}`` as
``subprocess.run`` gives them (a signal: minus its number; the timeout: SIGALRM).
"""

import json
import os
import sys
import tempfile

sys.path[0] = os.getcwd()  # as for ``python -m``: the working folder first, not this file's


def _captured(fn):
    """(fn's result, what it wrote to stdout, to stderr), at the file-descriptor level."""
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(out.fileno(), 1)
        os.dup2(err.fileno(), 2)
        try:
            result = fn()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        texts = []
        for f in (out, err):
            f.seek(0)
            texts.append(f.read().decode(errors="replace"))
    return result, texts[0], texts[1]


def _import_cli():
    """wbid's CLI and the modules its argument checks import (lazily, in the CLI)."""
    import importlib

    for name in ("wbid.cli", "wbid.gait", "wbid.robots", "wbid.soft.options", "wbid.stand", "wbid.walk"):
        importlib.import_module(name)


def _child(args, out, err, timeout):
    """The forked case: never returns (the interpreter's exit ends it)."""
    import runpy
    import signal

    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.close(devnull)
    os.dup2(out.fileno(), 1)
    os.dup2(err.fileno(), 2)
    signal.alarm(timeout)  # a hung case dies of SIGALRM
    sys.argv = ["-m", *args]  # run_module sets argv[0] to the module's file, as python -m does
    runpy.run_module("wbid", run_name="__main__", alter_sys=True)
    raise SystemExit(0)  # the module returned: a clean exit, through the interpreter's shutdown


def _serve(request: dict) -> dict:
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            _child(request["args"], out, err, int(request.get("timeout", 600)))
        _, status = os.waitpid(pid, 0)
        texts = []
        for f in (out, err):
            f.seek(0)
            texts.append(f.read().decode(errors="replace"))
    return {"returncode": os.waitstatus_to_exitcode(status), "stdout": texts[0], "stderr": texts[1]}


def main():
    _, out, err = _captured(_import_cli)
    print(json.dumps({"stdout": out, "stderr": err}), flush=True)
    for line in sys.stdin:
        print(json.dumps(_serve(json.loads(line))), flush=True)


if __name__ == "__main__":
    main()
