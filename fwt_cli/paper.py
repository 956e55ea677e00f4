"""``fwt paper``: the whole paper with one command (the chain of fwt_studies.paper, the report of
fwt_studies.paper_report, the regression baseline of fwt_studies.paper_baseline)."""
from __future__ import annotations

import argparse
import os
import sys


def cmd_paper(args) -> int:
    from fwt_config.schema import ConfigError
    from fwt_studies import paper_baseline, paper_report
    from fwt_studies.paper import load_paper_study, run_chain
    from fwt_config.files import check_output
    from fwt_studies.provenance import display_path
    if args.update_baseline and not args.quick:
        raise ConfigError('--update-baseline goes with --quick (the baseline is the quick chain\'s)')
    cfg = load_paper_study(args.config)
    out = args.out or os.path.join('out', 'paper-quick' if args.quick else 'paper')
    for name in ('report.md', 'report.html'):
        check_output(os.path.join(out, name), '--out' if args.out else 'the report', [cfg['_source']])
    if args.baseline and not args.quick:
        raise ConfigError('--baseline goes with --quick (the baseline is the quick chain\'s)')
    baseline = None
    if args.update_baseline:
        path = check_output(args.baseline or paper_baseline.BASELINE, '--baseline', [cfg['_source']], ('.yaml',))
        if os.path.exists(path):        # replace a baseline, never some other YAML file
            try:
                paper_baseline.read_baseline(path)
            except ConfigError as exc:
                raise ConfigError(f'--baseline: {path} exists and is not a paper baseline ({exc}); give a new '
                                  f'path or a baseline file to replace') from None
    elif args.quick:                    # checked before the chain runs, not after
        baseline = paper_baseline.read_baseline(args.baseline or paper_baseline.BASELINE)
    res = run_chain(cfg, out, quick=args.quick, workers=args.workers, progress=not args.quiet,
                    force=args.force)
    note, rc = None, 0
    if args.quick:
        numbers = paper_baseline.key_numbers(res)
        if args.update_baseline:
            path = paper_baseline.write_baseline(numbers, res, args.baseline or paper_baseline.BASELINE)
            note = (f'Regression baseline written: {display_path(path)} '
                    f'({sum(len(v) for v in numbers.values())} numbers).')
        else:
            try:
                bad = paper_baseline.compare(numbers, baseline)
            except ConfigError as exc:
                bad, note = None, f'Regression baseline: {exc}'
            if bad is not None:
                n = sum(len(v) for v in numbers.values())
                if bad:
                    rc = 1
                    note = (f'Regression baseline: {len(bad)} of {n} numbers moved beyond their tolerance:\n'
                            + '\n'.join('  ' + b for b in bad))
                else:
                    note = f'Regression baseline: all {n} numbers within their tolerances.'
    md, ht = paper_report.write_report(res, res['out'], note if note and '\n' not in note else None)
    reused = [x['stage'] for x in res['log'] if x['reused']]
    print(f'fwt paper: {len(res["log"]) - len(reused)} stages computed, {len(reused)} reused'
          + (f' ({", ".join(reused)})' if reused else '') + f'; {res["wall_time"]:.1f} s wall')
    if args.summary:
        print(paper_report.summary_table_markdown(res))
    print(f'report: {md}')
    print(f'report: {ht}')
    if note:
        print(note, file=sys.stderr if rc else sys.stdout)
    return rc


def register(sub) -> None:
    from .args import int_arg, named_arg, output_arg, output_dir_arg
    s = sub.add_parser(
        'paper', help='the whole paper in one command: the chain and a report beside every number',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description='Run the paper\'s chain and write a report beside the paper (issue 8).\n\n'
        'design space (Table 1, Fig. 1) -> linear analysis (Fig. 4, 6, 7, Table 2, stability boundary)\n'
        '-> nonlinear optimal gains (Fig. 8) -> Table 2 closed loop and the gust (Fig. 9) -> Table 3 /\n'
        'Fig. 10 with each spar\'s own optimal gains, for both added-mass variants (strip theory and the\n'
        'Table 1 set; config/studies/paper.yaml). Writes OUT/report.md and a self-contained\n'
        'OUT/report.html (figures embedded): every number the paper states beside fwt\'s with the\n'
        'difference and why, and every claim reproduced or not.\n\n'
        'Resumable: each stage stores its result with the SHA-256 of its inputs (config and platform\n'
        'files, fwt source and requirements, variant, settings); a second call reuses every stage whose\n'
        'inputs did not change and says so. --quick runs a reduced chain (1 seed, 240-s sweeps on a\n'
        '4 x 4 grid, 600-s comparison runs) and checks its key numbers against the regression baseline\n'
        'test/baselines/paper_quick.yaml (exit status 1 if one moved).',
        epilog='examples:\n  fwt paper                      # full chain -> out/paper/report.html\n'
        '  fwt paper --quick              # reduced chain and baseline check -> out/paper-quick/\n'
        '  fwt paper --quick --update-baseline   # after a change that moves the numbers (say why in the commit)')
    s.add_argument('--quick', action='store_true', help='reduced chain (fewer seeds, shorter runs, coarser grid)')
    s.add_argument('--config', default='paper', type=named_arg('studies', 'paper study'), help='paper study YAML (default: config/studies/paper.yaml)')
    s.add_argument('--out', metavar='DIR', type=output_dir_arg(), help='output folder (default out/paper, or out/paper-quick with --quick)')
    s.add_argument('--workers', type=int_arg(1, 4096), help='local worker processes of the sweeps (default: all cores)')
    s.add_argument('--force', action='store_true', help='recompute every stage, even with unchanged inputs')
    s.add_argument('--update-baseline', action='store_true',
                   help='with --quick: rewrite test/baselines/paper_quick.yaml from this run')
    s.add_argument('--baseline', metavar='FILE', type=output_arg('.yaml'), help='baseline file of --quick (default '
                   'test/baselines/paper_quick.yaml); with --update-baseline a new path or an existing baseline')
    s.add_argument('--summary', action='store_true', help='also print the summary table (paper vs fwt) as Markdown')
    s.add_argument('--quiet', action='store_true', help='no progress lines')
    s.set_defaults(func=cmd_paper)
