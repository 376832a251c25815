"""Check granchain result files against the CF conventions with the CF Checker.

granchain's files use no standard names, area types or region names, so the checker is
given minimal local tables for them (it would otherwise download the full ones): every
other rule of the declared CF version is checked. Needs `cfchecker` (pip) and UDUNITS-2
(`apt-get install libudunits2-0`). Exit status 1 on any error or warning.

    python scripts/check_cf.py paper/data/main.nc [more.nc ...]
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

TABLES = {
    "standard_names.xml": "<standard_name_table><version_number>84</version_number>"
                          "<last_modified>2024-01-19T15:55:10Z</last_modified>"
                          "<entry id='time'><canonical_units>s</canonical_units></entry>"
                          "</standard_name_table>",
    "area_types.xml": "<standard_area_type_table><version_number>10</version_number>"
                      "<date>2020-01-01</date><entry id='land'></entry>"
                      "</standard_area_type_table>",
    "region_names.xml": "<standard_region_table><version_number>4</version_number>"
                        "<date>2020-01-01</date><entry id='africa'></entry>"
                        "</standard_region_table>",
}


def main() -> None:
    files = sys.argv[1:]
    if not files:
        raise SystemExit(__doc__)
    checker = shutil.which("cfchecks")
    if checker is None:
        raise SystemExit("check_cf: cfchecks not found (pip install cfchecker)")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in TABLES.items():
            (Path(tmp) / name).write_text(f'<?xml version="1.0"?>{text}')
        for path in files:
            out = subprocess.run(
                [checker, "-v", "auto", "-s", f"{tmp}/standard_names.xml",
                 "-a", f"{tmp}/area_types.xml", "-r", f"{tmp}/region_names.xml", path],
                capture_output=True, text=True).stdout
            counts = dict(re.findall(r"(ERRORS detected|WARNINGS given): (\d+)", out))
            errors, warnings = int(counts.get("ERRORS detected", -1)), int(
                counts.get("WARNINGS given", -1))
            print(f"{path}: {errors} errors, {warnings} warnings")
            for line in out.splitlines():
                if line.startswith(("ERROR:", "WARN:")):
                    print(f"  {line}")
            failed |= errors != 0 or warnings != 0
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
