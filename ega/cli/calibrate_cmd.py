"""``ega calibrate``: stereo calibration from chessboard image pairs, written as stereo.yml."""

from __future__ import annotations

import click

from ega.cli.base import echo_json


def _board(value: str) -> tuple[int, int]:
    cols, sep, rows = value.lower().partition("x")
    if not sep or not cols.strip().isdigit() or not rows.strip().isdigit() \
            or int(cols) < 2 or int(rows) < 2:
        raise click.BadParameter(f"expected COLSxROWS inner corners such as 9x6, got {value!r}",
                                 param_hint="--board")
    return int(cols), int(rows)


def _files(pattern: str, option: str) -> list[str]:
    import glob

    files = sorted(glob.glob(pattern))
    if not files:
        raise click.BadParameter(f"no file matches {pattern!r}", param_hint=option)
    return files


@click.command()
@click.option("--left", "left_glob", required=True, metavar="GLOB",
              help="Left images (quote the pattern); paired with --right in sorted order.")
@click.option("--right", "right_glob", required=True, metavar="GLOB", help="Right images.")
@click.option("--board", required=True, metavar="COLSxROWS",
              help="Inner corners of the chessboard, e.g. 9x6 (one odd, one even count).")
@click.option("--square", required=True, type=float, help="Square size [m].")
@click.option("--out", required=True, type=click.Path(dir_okay=False),
              help="stereo.yml to write (K1 D1 K2 D2 R T, image size).")
@click.option("--json", "as_json", is_flag=True,
              help="Print {rms: {left, right, stereo}, baseline, pairs_used, pairs_rejected, "
                   "per_view, coverage, warnings}.")
def calibrate(left_glob: str, right_glob: str, board: str, square: float, out: str,
              as_json: bool) -> None:
    """Calibrate a stereo pair from chessboard images and write --out (stereo.yml)."""
    import math

    from ega.calibration.board import calibrate_stereo
    from ega.calibration.files import write_stereo_calibration

    cols, rows = _board(board)
    if not (math.isfinite(square) and 1e-4 <= square <= 1.0):
        raise click.BadParameter(f"expected a chessboard square of 0.0001 to 1 m, got {square}",
                                 param_hint="--square")
    left, right = _files(left_glob, "--left"), _files(right_glob, "--right")
    result = calibrate_stereo(left, right, (cols, rows), square)
    write_stereo_calibration(out, result.calibration)
    if as_json:
        for line in result.warnings:
            click.echo(f"warning: {line}", err=True)
        echo_json(result.to_dict())
        return
    for a, b, reason in result.pairs_rejected:
        click.echo(f"skipped {a} + {b}: {reason}")
    click.echo(f"pairs used: {len(result.pairs_used)} of {len(left)}")
    for (a, b), e in zip(result.pairs_used, result.per_view, strict=True):
        click.echo(f"  {a} + {b}: {e:.4f} px")
    click.echo(f"board coverage (cells with a corner): left {result.coverage_left:.0%}, right "
               f"{result.coverage_right:.0%}")
    click.echo(f"RMS reprojection error [px]: left {result.rms_left:.4f}, right "
               f"{result.rms_right:.4f}, stereo {result.rms_stereo:.4f}")
    click.echo(f"baseline: {result.baseline:.5f} m -> {out}")
    for line in result.warnings:
        click.echo(f"warning: {line}", err=True)
