"""``enginelab presets``: the bundled engines, and the parameters of one."""

from __future__ import annotations

import sys

from .common import FormatOption, OutputFormat, app, console, csv_text, print_json, rich_table, run_guarded


@app.command("presets")
def list_presets(format: FormatOption = OutputFormat.table):
    """The bundled engine presets with their source, licence and whether the numbers are illustrative."""
    from .. import presets

    def act():
        rows = []
        for name in presets.names():
            metadata = presets.describe(name)
            rows.append([name, "yes" if metadata.get("illustrative") else "no", metadata.get("source", ""),
                         metadata.get("licence", "")])
        header = ["preset", "illustrative", "source", "licence"]
        if format is OutputFormat.json:
            print_json([dict(zip(header, row)) for row in rows])
        elif format is OutputFormat.csv:
            sys.stdout.write(csv_text(header, rows))
        else:
            console.print(rich_table("engine presets", header, rows))
    run_guarded(act)
