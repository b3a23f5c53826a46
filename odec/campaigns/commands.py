"""``odec campaign run / status / report``."""

import sys

from ..shear.states import DONE


def _load(args):
    from .plan import plan_campaign, select_runs
    from .spec import load_campaign

    campaign = load_campaign(args.file, output=args.output)
    runs = plan_campaign(campaign)
    return campaign, select_runs(runs, getattr(args, "only", None))


def _recorded(args, runs):
    """The recorded results (``--recorded``) that stand for runs of ``runs``, by key."""
    from .recorded import read_recorded

    paths = getattr(args, "recorded", None) or []
    recorded = read_recorded(paths, runs)
    if paths:
        print(f"recorded results: {len(recorded)} run(s) of the campaign found in {', '.join(map(str, paths))}",
              file=sys.stderr)
    return recorded


def _stop_on_sigterm():
    """SIGTERM (kill, a batch system's stop) stops a campaign like Ctrl-C: running LIGGGHTS processes are stopped
    and their runs marked interrupted, finished runs are kept."""
    import signal

    def stop(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)


def cmd_run(args):
    import functools

    from ..liggghts.profile import LiggghtsProfile
    from ..validation import positive_integer
    from .runner import run_campaign
    from .slurm import run_on_slurm

    campaign, runs = _load(args)
    executor = args.executor or campaign.executor
    positive_integer("ranks (MPI processes per run)", args.ranks)  # on SLURM too, where no profile checks it
    profile = LiggghtsProfile(ranks=args.ranks) if executor == "local" else None
    # on SLURM each task runs its test on --ranks MPI processes, by default on its cpus_per_task
    remote = functools.partial(run_on_slurm, ranks=args.ranks if args.ranks > 1 else None)
    _stop_on_sigterm()
    try:
        states = run_campaign(campaign, runs, workers=args.workers, executor=args.executor, remote=remote,
                              recorded=_recorded(args, runs), profile=profile, order=args.order)
    except KeyboardInterrupt:
        return 130
    return _summary(campaign, states)


def _summary(campaign, states):
    counts = {}
    for state in states:
        counts[state.status] = counts.get(state.status, 0) + 1
    text = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
    print(f"campaign {campaign.name}: {text}; results in {campaign.output / 'results.csv'}")
    for state in states:
        if state.status != DONE:
            print(f"  {state.run.label} ({state.run.key}): {state.status}" + (f": {state.reason}" if state.reason
                                                                               else ""))
    return 0 if all(s.status == DONE for s in states) else 1


def cmd_status(args):
    from ..shear.executor import earlier_attempts
    from .runner import runs_dir, survey, write_results
    from .workspace import write_workspace

    from .recorded import with_recorded

    campaign, runs = _load(args)
    states = with_recorded(survey(campaign, runs), _recorded(args, runs))
    if (campaign.output / "runs").exists():
        write_results(campaign, states)
        write_workspace(campaign, runs)
    for state in states:
        extra = ""
        if state.status == DONE:
            extra = f"tau_peak {state.result.summary.tau_peak_kpa:.1f} kPa"
        elif state.reason:
            extra = state.reason
        earlier = earlier_attempts(runs_dir(campaign) / state.run.key)
        if earlier:
            extra += (f" (after {len(earlier)} failed or interrupted attempt{'s' if len(earlier) > 1 else ''}, "
                      f"the last: {earlier[-1].get('reason')})")
        print(f"{state.run.label:<40} {state.run.key}  {state.status:<11} {extra}")
    return _summary(campaign, states)


def cmd_clean(args):
    from .runner import remove_run_folders, stale_run_folders

    campaign, runs = _load(args)
    stale = stale_run_folders(campaign, runs)
    if not stale:
        print(f"campaign {campaign.name}: no run folder outside the campaign in {campaign.output / 'runs'}")
        return 0
    for folder in stale:
        label = ""
        try:
            import json

            label = json.loads((folder / "run.json").read_text()).get("campaign_label") or ""
        except (OSError, ValueError):
            pass
        print(f"  {folder}" + (f"  (was {label})" if label else ""))
    if not args.yes:
        print(f"campaign {campaign.name}: {len(stale)} run folder(s) above belong to no run of the campaign; "
              f"'odec campaign clean {args.file} --yes' removes them")
        return 0
    removed, busy = remove_run_folders(campaign, stale)
    print(f"campaign {campaign.name}: removed {len(removed)} run folder(s)"
          + (f"; kept {len(busy)} in use by another process" if busy else ""))
    return 0 if not busy else 1


def cmd_report(args):
    from .report import write_report
    from .runner import survey

    from .recorded import with_recorded

    campaign, runs = _load(args)
    states = with_recorded(survey(campaign, runs), _recorded(args, runs))
    paths = write_report(campaign, states)
    for path in paths:
        print(f"wrote {path}")
    missing = sum(s.status != DONE for s in states)
    if missing:
        print(f"note: {missing} of {len(states)} runs are not done; the report covers the finished ones",
              file=sys.stderr)
    return 0


def add_parser(sub):
    p = sub.add_parser("campaign", help="shear-test campaigns declared in a TOML file: run, status, report")
    actions = p.add_subparsers(dest="campaign_command", metavar="ACTION")
    for name, func, text in (("run", cmd_run, "run every run not yet done (in parallel; resumable)"),
                             ("status", cmd_status, "state of every run; exit 0 only when all are done"),
                             ("report", cmd_report, "Markdown and HTML report with plots, beside tables 7.1-7.3"),
                             ("clean", cmd_clean, "list run folders no longer in the campaign; --yes removes them")):
        q = actions.add_parser(name, help=text)
        q.add_argument("file", help="campaign file (TOML), e.g. workflows/quick.toml")
        q.add_argument("--output", help="campaign folder (default: the file's [campaign].output)")
        if name == "clean":
            q.add_argument("--yes", action="store_true", help="remove the folders listed")
        if name == "run":
            q.add_argument("--workers", type=int,
                           help="tests at once (default: the file's, else one per core, or per RANKS cores)")
            q.add_argument("--ranks", type=int, default=1,
                           help="MPI processes per test (mpirun -np RANKS; default 1, on SLURM the file's "
                                "cpus_per_task), for the last long tests of a campaign. A parallel test is another "
                                "realisation of the same test: results.csv records its ranks (mpi_ranks)")
            q.add_argument("--executor", choices=["local", "slurm"], help="override the file's executor")
            q.add_argument("--order", choices=["cost", "assembly"], default="cost",
                           help="the order tests start in: cost (default), the costliest first so that the last "
                                "does not run alone; assembly, assembly by assembly, so that a campaign stopped "
                                "early holds whole envelopes of its first assemblies")
        if name == "clean":
            q.set_defaults(func=func)
            continue
        q.add_argument("--recorded", nargs="+", metavar="RESULTS_CSV",
                       help="results.csv files of earlier runs of this campaign (a committed validation table, "
                            "another machine's folder): runs found there by key are not run again and enter the "
                            "results and the report from their rows, without curves")
        q.add_argument("--only", nargs="+", metavar="LABEL",
                       help="just these runs, by label (e.g. daytona-3d-200kPa-a1), key or label pattern "
                            "('*-3200g-*', quoted); results.csv and the report then cover them alone (use --output "
                            "to keep them apart)")
        q.set_defaults(func=func)
    return p
