"""The report of ``fwt paper`` rendered: ``report.md`` (figures as relative links) and a self-contained
``report.html`` (figures embedded as base64 PNG), so that a reviewer opens one file.

Both come from one body, templates/report_body.j2, with the block macros of templates/blocks.md.j2 or
blocks.html.j2 (Jinja2).  What the report says (every number, every verdict) is decided in
fwt_studies.report_numbers; this module and the templates only format it, and are left out of the stages'
code hash (fwt_studies.provenance).
"""
from __future__ import annotations

import base64
import html
import os
import re

from .report_numbers import LABEL, report_context, summary_table

_TEMPLATES = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'templates')


def _html_inline(t: str) -> str:
    """HTML of one line of the report's Markdown subset: **bold**, `code`, _italic_."""
    t = html.escape(t)
    t = re.sub(r'\*\*(.+?)\*\*', r'<b>\1</b>', t)
    t = re.sub(r'`(.+?)`', r'<code>\1</code>', t)
    t = re.sub(r'(?<![\w*])_(.+?)_(?![\w*])', r'<i>\1</i>', t)
    return t


def _base64_png(path: str, base_dir: str) -> str:
    with open(os.path.join(base_dir, path), 'rb') as fh:
        return base64.b64encode(fh.read()).decode()


def _environment(base_dir: str | None):
    """The Jinja2 environment; base_dir: the report folder (figure links and embedding are relative to it)."""
    import jinja2
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(_TEMPLATES), extensions=['jinja2.ext.do'],
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
                             autoescape=False)
    env.filters.update({
        'f': format,                                                     # x|f('.3g') is f'{x:.3g}'
        'scaled': lambda x, k, spec: format(x * k, spec),
        'unit': lambda x, u: f'{x} {u}',
        'omega_zeta': lambda m, s1, s2: f"{m['omega']:{s1}} / {m['zeta']:{s2}}",
        'lab': lambda v: LABEL.get(v, v),
        # a paragraph is one line: the template's line breaks become spaces
        'oneline': lambda t: re.sub(r'\s*\n\s*', ' ', str(t)).strip(),
        'md_cell': lambda c: str(c).replace('|', '\\|'),
        'md_link': lambda p: os.path.relpath(p, base_dir) if base_dir and os.path.isabs(p) else p,
        'inline': _html_inline,
        'attr_escape': html.escape,
        'verdict_class': lambda c: {'reproduced': ' class="ok"', 'NOT reproduced': ' class="no"'}.get(str(c), ''),
        'base64': lambda p: _base64_png(p, base_dir),
    })
    return env


def render(ctx: dict, out_dir: str) -> tuple[str, str]:
    """(Markdown, HTML) text of the report of context ``ctx`` (report_context) whose files are under ``out_dir``."""
    env = _environment(out_dir)
    md = env.get_template('report.md.j2').render(ctx).rstrip('\n') + '\n'
    return md, env.get_template('report.html.j2').render(ctx)


def _copy_in(path: str, out_dir: str) -> str:
    """A figure from outside the output folder (docs/figures) copied into <out_dir>/figures/ (atomically): every
    path the report names is inside the folder and relative to it, so the folder can be moved or shared as it is."""
    from .provenance import write_atomic
    root = os.path.abspath(out_dir)
    if not os.path.isabs(path) or os.path.commonpath([root, os.path.abspath(path)]) == root:
        return path
    dst = os.path.join(root, 'figures', os.path.basename(path))
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    with open(path, 'rb') as fh:
        write_atomic(dst, fh.read())
    return dst


def write_report(chain: dict, out_dir: str, baseline_note: str | None = None) -> tuple[str, str]:
    """Write report.md and report.html into ``out_dir`` (atomically); returns their paths."""
    from .provenance import write_atomic
    ctx = report_context(chain, baseline_note)
    if ctx['damping']['figure']:
        ctx['damping']['figure'] = _copy_in(ctx['damping']['figure'], out_dir)
    md, ht = render(ctx, out_dir)
    return (write_atomic(os.path.join(out_dir, 'report.md'), md),
            write_atomic(os.path.join(out_dir, 'report.html'), ht))


def summary_table_markdown(chain: dict) -> str:
    """Only the summary table (paper vs fwt), as Markdown: for the closing note."""
    return _environment(None).get_template('summary.md.j2').render(summary=summary_table(chain)).rstrip('\n') + '\n'
