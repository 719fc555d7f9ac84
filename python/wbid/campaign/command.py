"""``wbid campaign SPEC.toml [--out DIR] [--workers N] [--scheduler tcp://HOST:PORT] [--serial]``.

Exit codes as the other commands: 0 done (and every goal of the spec met), 1 a goal failed or
a case could not run, 2 a bad spec or option (one ``wbid: error:`` line naming the key,
before anything is simulated).
"""

from __future__ import annotations

import pathlib

__all__ = ["campaign_command"]


def _check_options(args, usage_error) -> None:
    if args.serial and (args.scheduler or args.workers):
        raise usage_error("--serial runs in this process: it takes neither --workers nor --scheduler")
    if args.scheduler and args.workers:
        raise usage_error("--workers is for the local process pool; a Dask cluster has its own workers")
    if args.scheduler is not None and "://" not in args.scheduler:
        raise usage_error(f"--scheduler {args.scheduler}: an address like tcp://HOST:PORT")
    if args.scheduler is not None:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise usage_error("--scheduler needs Dask: pip install 'wbid[campaign]'") from None


def campaign_command(args, usage_error) -> int:
    """Runs the campaign of parsed ``args``; ``usage_error``: the CLI's exit-2 exception."""
    from .run import run_campaign
    from .spec import SpecError, load_spec

    _check_options(args, usage_error)
    try:
        spec = load_spec(args.spec)
    except SpecError as e:
        raise usage_error(str(e)) from e
    out = pathlib.Path(args.out or f"campaign_{spec.name}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise usage_error(f"--out {out}: cannot create the folder ({e.strerror or e})") from e
    n = sum(len(s.seeds) * (len(s.magnitudes) if s.magnitudes else 1) for s in spec.scenarios)
    print(f"campaign {spec.name}: {len(spec.scenarios)} scenarios, {n} units -> {out}")
    result = run_campaign(spec, out, workers=args.workers, scheduler=args.scheduler, serial=args.serial,
                          progress=True)
    print(result.paths["markdown"].read_text())
    print(f"{result.n_cases} cases; reports: {', '.join(str(p) for p in result.paths.values())}")
    for o in result.errors:
        print(f"wbid: error: case {o.case.scenario} seed {o.case.seed} magnitude {o.case.magnitude:g}: {o.error}")
    for line in result.failed_goals:
        print(f"goal FAILED: {line}")
    return 1 if result.failed_goals or result.errors else 0
