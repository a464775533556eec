"""The exit statuses of every ``dathc`` command, declared once (``dathc --help`` and each command's help).

0 done, and the answer is safe or fine; 1 done, with a finding (a rig that runs away, is at risk,
does not erect or cannot be judged; a violated constraint; no feasible design); 2 bad input (one
line naming the field and the rule); 3 the computation failed (an integrator that gave up, a run
over its time budget, runs of a study or batches of a sweep given up); 130 interrupted (Ctrl-C) and
143 terminated (SIGTERM). A command without a verdict (explain, plot, init, reproduce, sweep, serve)
never answers 1.
"""

from __future__ import annotations

OK = 0
"""Done, and the answer is safe (or the command has no verdict)."""
FINDING = 1
"""Done, with a safety finding: not safe, does not do its job, or cannot be judged."""
BAD_INPUT = 2
"""Bad input or usage: one line ``dathc: error: ...``, nothing computed."""
FAILED = 3
"""The computation failed: the integrator gave up, a run exceeded its budget, runs were given up."""
INTERRUPTED = 130
"""Stopped by Ctrl-C (SIGINT), after a clean stop."""
TERMINATED = 143
"""Stopped by SIGTERM, after a clean stop."""

STATUSES: tuple[tuple[int, str], ...] = (
    (OK, "done: safe, or nothing to find"),
    (
        FINDING,
        "done, with a safety finding (runs away, at risk, does not erect, cannot judge, not confirmed, "
        "constraint violated, no feasible design)",
    ),  # fmt: skip
    (BAD_INPUT, "bad input: one line naming the field and the rule"),
    (FAILED, "the computation failed (integrator, time budget, runs or batches given up)"),
    (INTERRUPTED, "interrupted (Ctrl-C)"),
    (TERMINATED, "terminated (SIGTERM)"),
)
"""Every status with its meaning, in order: the one table of ``dathc --help``."""


def table(width: int = 100) -> str:
    """The exit statuses as help text (``dathc --help``), each meaning wrapped to ``width``."""
    import textwrap

    rows = (textwrap.fill(m, width, initial_indent=f"  {c:>3}  ", subsequent_indent=" " * 7) for c, m in STATUSES)
    return "exit status:\n" + "\n".join(rows)


def for_command(ok: str = "done", finding: str | None = None, failed: str = "") -> str:
    """One command's exit statuses for its help: ``ok`` says what answers 0, ``finding`` what answers 1
    (None: the command has no verdict, so it never answers 1), ``failed`` what fails with 3 (in brackets)."""
    import textwrap

    one = f", 1 {finding}" if finding else ""
    return textwrap.fill(
        f"exit status: 0 {ok}{one}; 2 bad input; 3 the computation failed{f' ({failed})' if failed else ''}; "
        "130 interrupted; 143 terminated "
        "(one convention for every command: `dathc --help`)",
        100,
    )
