"""A synthetic survey for measuring campaign throughput: the scene of the Python tests
(conftest.py: 3 bands, matte paint), its baked table, N flight lines of grey bodies flown
north with gentle roll and pitch, and a campaign manifest.

    PYTHONPATH=build/tools/python /usr/bin/python3 tests/python/make_survey.py DIR \
        [--lines 8] [--cube-lines 400] [--pixels 128]
    build/tools/brdf campaign DIR/survey.toml --no-validate     # then: the measured run

Prints the manifest's path and the survey's size (lines, pixel-band samples).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import brdf_lwir as brdf  # noqa: E402
from conftest import (BAKE_CHECK, FOV_DEG, MATERIALS, SCENE, make_line,  # noqa: E402
                      sun_time_for_zenith)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dir", help="output directory (created)")
    p.add_argument("--lines", type=int, default=8, help="flight lines (default 8)")
    p.add_argument("--cube-lines", type=int, default=400, help="cube lines per flight line")
    p.add_argument("--pixels", type=int, default=128, help="pixels across track")
    a = p.parse_args(argv)
    if a.lines < 1 or a.cube_lines < 1 or a.pixels < 1:
        p.error("--lines, --cube-lines and --pixels must be positive")
    os.makedirs(a.dir, exist_ok=True)
    scene = os.path.join(a.dir, "scene.toml")
    with open(scene, "w") as f:
        f.write(SCENE.format(materials=MATERIALS))
    lut = os.path.join(a.dir, "scene.lut")
    result = brdf.bake(scene, lut, seed=1, **BAKE_CHECK)
    if not result["meets_budget"]:
        sys.exit("the scene's tables do not meet their budget:\n" + result["report"])
    table = brdf.load_table(lut)
    t0 = sun_time_for_zenith(40.0)  # sun zenith 40 deg: inside the baked 35-45 deg
    names = [f"L{k:03d}" for k in range(a.lines)]
    for k, name in enumerate(names):
        # One line every 30 s: the sun moves well under a degree over the survey.
        make_line(a.dir, name, a.cube_lines, a.pixels, seed=1000 + k, t0_utc_s=t0 + 30.0 * k,
                  wavelength_um=table.center_um, fwhm_um=table.fwhm_um)
    manifest = os.path.join(a.dir, "survey.toml")
    with open(manifest, "w") as f:
        f.write('[campaign]\nname = "synthetic-survey"\nretries = 2\nvalidate = true\n\n'
                f'[defaults]\nlut = "scene.lut"\nscene = "scene.toml"\nfov_deg = {FOV_DEG}\n'
                'material = "matte-paint"\n\n')
        for name in names:
            f.write(f'[[line]]\nname = "{name}"\ncube = "{name}.hdr"\nnav = "{name}_nav.txt"\n\n')
    samples = a.lines * a.cube_lines * a.pixels * table.bands
    print(f"{manifest}: {a.lines} flight lines of {a.cube_lines} x {a.pixels} pixels x "
          f"{table.bands} bands, {samples} pixel-band samples")


if __name__ == "__main__":
    main()
