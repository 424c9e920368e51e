#!/usr/bin/env python3
"""Builds finals2000A.csv, the Earth orientation series compiled into satrack,
from an IERS `finals2000A.all` file.

The source is the IERS Rapid Service/Prediction Center's (U.S. Naval
Observatory) `finals2000A.all`: daily polar motion, UT1 - UTC, length of day
and celestial pole offsets from 2 January 1973, measured (IERS Bulletin A,
flag I) and then predicted a year ahead (flag P). IERS products are free to
use with a citation of the IERS. The copy used is the one the PyPI package
`astropy-iers-data` ships (BSD-3-Clause packaging of the IERS files), so
that the series is reproducible offline:

    python3 -m pip install astropy-iers-data==0.2026.12.14.0.39.43
    python3 data/eop/build.py            # or: build.py path/to/finals2000A.all

The output keeps the columns satrack uses, as the file writes them (no
value is rounded or converted), one row per day that has a UT1 - UTC value:
MJD; the source (B: the Bulletin B final values of columns 135-165, where
the file has them, as Orekit reads it; else I: Bulletin A measured, P:
Bulletin A predicted); x_p and y_p (arcsec); UT1 - UTC (s); LOD (ms, from
Bulletin A, empty where the file leaves it empty); dX, dY (mas, with respect
to IAU 2000A). `satrack --eop-file` reads the IERS file itself, the same way.
"""
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent


def source_path():
    if len(sys.argv) > 1:
        return pathlib.Path(sys.argv[1]), "the file given"
    import astropy_iers_data
    from importlib.metadata import version

    path = pathlib.Path(astropy_iers_data.__file__).parent / "data" / "finals2000A.all"
    return path, f"astropy-iers-data {version('astropy-iers-data')}"


def field(line, first, last):
    """Columns first..last, 1-based and inclusive, stripped."""
    return line[first - 1 : last].strip()


def main():
    path, origin = source_path()
    rows = []
    for line in path.read_text().splitlines():
        ut1 = field(line, 59, 68)
        if not ut1:
            continue
        final = field(line, 155, 165)
        if final:
            source, x, y, ut1 = "B", field(line, 135, 144), field(line, 145, 154), final
            dx, dy = field(line, 166, 175), field(line, 176, 185)
        else:
            # Predicted when the pole's flag (column 17) or UT1's (58) is P.
            predicted = "P" in (field(line, 17, 17), field(line, 58, 58))
            source, x, y = "P" if predicted else "I", field(line, 19, 27), field(line, 38, 46)
            dx, dy = field(line, 98, 106), field(line, 117, 125)
        rows.append(",".join([field(line, 8, 15).split(".")[0], source, x, y, ut1, field(line, 80, 86), dx, dy]))
    measured = [row for row in rows if row.split(",")[1] != "P"]
    header = [
        "# IERS finals2000A.all (IERS Rapid Service/Prediction Center, USNO): Bulletin B, else A;",
        f"# copy from {origin}; built by data/eop/build.py.",
        f"# {len(rows)} days, MJD {rows[0].split(',')[0]} to {rows[-1].split(',')[0]}, "
        f"measured to MJD {measured[-1].split(',')[0]}.",
        "mjd,flag,x_arcsec,y_arcsec,ut1_utc_s,lod_ms,dx_mas,dy_mas",
    ]
    (HERE / "finals2000A.csv").write_text("\n".join(header + rows) + "\n")
    print(f"{len(rows)} days written to {HERE / 'finals2000A.csv'}")


if __name__ == "__main__":
    main()
