"""A real rectified stereo pair with true disparity, written as files ``ega perceive`` reads.

Middlebury 2014 "Motorcycle" (Scharstein et al., GCPR 2014) at a quarter of its size, as
scikit-image ships it inside its wheel (``skimage.data.stereo_motorcycle``; nothing is
downloaded): ``left.png``, ``right.png``, ``disp.npy`` (the true disparity, NaN where unknown)
and ``calib.txt`` in Middlebury's own layout, its numbers from scikit-image's docstring (the
full-size calibration divided by 4; ndisp 270 / 4 rounded up).

    python benchmarks/real_pair.py --out moto
    ega perceive --left moto/left.png --right moto/right.png --calib moto/calib.txt \\
        --truth-disparity moto/disp.npy --out p.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

CALIB = """cam0=[994.978 0 311.193; 0 994.978 254.877; 0 0 1]
cam1=[994.978 0 342.279; 0 994.978 254.877; 0 0 1]
doffs=31.086
baseline=193.001
width=741
height=500
ndisp=68
isint=0
"""


def write_pair(out: Path) -> Path:
    """Write the pair's four files into ``out`` (created) and return it."""
    import cv2
    import numpy as np
    from skimage.data import stereo_motorcycle

    out.mkdir(parents=True, exist_ok=True)
    left, right, disparity = stereo_motorcycle()
    cv2.imwrite(str(out / "left.png"), cv2.cvtColor(left, cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(out / "right.png"), cv2.cvtColor(right, cv2.COLOR_RGB2BGR))
    np.save(out / "disp.npy", disparity.astype(np.float32))
    (out / "calib.txt").write_text(CALIB)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="folder to write the pair into")
    args = ap.parse_args(argv)
    try:
        import skimage  # noqa: F401
    except ImportError:
        print("real_pair: needs scikit-image (pip install -e \".[dev]\")", file=sys.stderr)
        return 2
    print(f"wrote {write_pair(args.out)}/{{left.png, right.png, calib.txt, disp.npy}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
