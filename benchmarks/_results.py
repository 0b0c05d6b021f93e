"""Benchmarks write their measured figures into docs/results/<name>.md (committed), so every figure the
docs quote comes from a file the measuring command wrote, with the command, the date and the machine."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import sys
from pathlib import Path

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results"


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = " / ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:
        load = "?"
    return f"{os.cpu_count()} cores, {cpu}; load average at the end {load}"


def write(name: str, title: str, body: str, argv=None) -> Path:
    """Write docs/results/<name>.md: a header naming the command, the date and the machine, then ``body``
    (markdown).  Returns the path."""
    argv = sys.argv if argv is None else argv
    script = Path(argv[0]).resolve()
    try:
        script = script.relative_to(RESULTS.parents[1])
    except ValueError:
        pass
    cmd = "python " + " ".join([script.as_posix(), *argv[1:]])
    date = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"{name}.md"
    path.write_text(f"# {title}\n\nWritten by `{cmd}` on {date} ({machine()}).\n\n{body.rstrip()}\n")
    print(f"wrote {path}")
    return path


class record:
    """``with record(name, title): main()`` prints as usual and writes what was printed to
    docs/results/<name>.md (in a text block, under the header of :func:`write`); nothing is written when
    the benchmark raises."""

    def __init__(self, name: str, title: str, note: str = "", argv=None):
        """``name`` with a trailing "*": the command's options are appended (one file per variant, e.g.
        native_fmu_fmi_3)."""
        if name.endswith("*"):
            args = [a.lstrip("-").replace("=", "_").replace(" ", "_") for a in (sys.argv[1:] if argv is None else argv)]
            name = "_".join([name[:-1], *args]) if args else name[:-1]
        self.name, self.title, self.note = name, title, note

    def __enter__(self):
        import io

        self._buf = io.StringIO()
        self._stdout = sys.stdout
        buf, out = self._buf, self._stdout

        class Tee:
            def write(self, s):
                buf.write(s)
                return out.write(s)

            def flush(self):
                out.flush()

        sys.stdout = Tee()
        return self

    def __exit__(self, exc_type, exc, tb):
        sys.stdout = self._stdout
        if exc_type is None or (exc_type is SystemExit and not exc.code):
            body = (self.note + "\n\n" if self.note else "") + "```\n" + self._buf.getvalue().rstrip() + "\n```"
            write(self.name, self.title, body)
        return False
