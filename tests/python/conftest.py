"""Shared fixtures of the Python tests: the built `brdf` command, a small baked table and
synthetic flight lines (ENVI cube + navigation records) in a session scratch directory.

Environment (set by the ctest entry, tests/CMakeLists.txt): PYTHONPATH = <build>/tools/python,
BRDF_TOOL = the `brdf` executable, BRDF_SOURCE_DIR = the checkout.
"""
import math
import os
import subprocess

import numpy as np
import pytest

import brdf_lwir as brdf

SOURCE_DIR = os.environ.get(
    "BRDF_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
EXAMPLES = os.path.join(SOURCE_DIR, "examples")
MATERIALS = os.path.join(EXAMPLES, "materials")

# A small scene: 3 bands, one material (the Sandford-Robertson matte paint, emissivity about
# 0.92, so that grey-body radiances invert to temperatures inside the tables), sun zenith
# 35-45 deg, flat ground, a 20 deg field of view.
SCENE = """name = "python-tests"
[sensor]
band_first_um = 8.5
band_last_um = 11.5
band_count = 3
fwhm_um = 0.2
saturation_K = 400
[sun]
zenith_deg = [35, 45]
[view]
fov_deg = 20
roll_max_deg = 2
pitch_max_deg = 2
[terrain]
tilt_max_deg = 0
[temperature]
object_K = [280, 320]
table_K = [220, 380]
[budget]
bt_K = 0.05
[[material]]
name = "matte-paint"
model = "{materials}/matte_paint.toml"
"""
# The end-to-end check of the bake, made small (its size does not change the tables).
BAKE_CHECK = dict(check_theta_s=2, check_geometries=2, check_temperatures=1)
BAKE_CHECK_ARGS = ["--check-theta-s", "2", "--check-geometries", "2", "--check-temperatures", "1"]

FOV_DEG = 20.0
LAT_DEG, LON_DEG, HEIGHT_M = 35.0, 0.0, 1500.0
DAY_START_UTC_S = 1718928000.0  # 2024-06-21T00:00:00Z


def tool():
    path = os.environ.get("BRDF_TOOL")
    if not path:
        pytest.fail("BRDF_TOOL is not set (run the tests through ctest, see README)")
    return path


def run_tool(*args, cwd=None):
    """Runs `brdf ARGS`; returns (exit status, stdout, stderr)."""
    p = subprocess.run([tool(), *map(str, args)], cwd=cwd, capture_output=True, text=True,
                       stdin=subprocess.DEVNULL, timeout=120)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="session")
def session_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("brdf_python")


@pytest.fixture(scope="session")
def scene_path(session_dir):
    path = session_dir / "scene.toml"
    path.write_text(SCENE.format(materials=MATERIALS))
    return path


@pytest.fixture(scope="session")
def lut_path(session_dir, scene_path):
    out = session_dir / "scene.lut"
    result = brdf.bake(str(scene_path), str(out), seed=1, **BAKE_CHECK)
    assert result["meets_budget"], result["report"]
    return out


def planck_radiance(wavelength_um, temperature_K):
    """Planck's law, W m^-2 sr^-1 um^-1 (SI-2019 exact h, c, k)."""
    h, c, k = 6.62607015e-34, 299792458.0, 1.380649e-23
    lam = wavelength_um * 1e-6
    return 2 * h * c**2 / lam**5 / np.expm1(h * c / (lam * k * temperature_K)) * 1e-6


def write_envi_cube(path_stem, radiance_lps, wavelength_um, fwhm_um, interleave="bil"):
    """An ENVI float32 cube (little-endian) from a (lines, pixels, bands) array; returns the
    header path."""
    lines, pixels, bands = radiance_lps.shape
    order = {"bil": (0, 2, 1), "bip": (0, 1, 2), "bsq": (2, 0, 1)}[interleave]
    data = np.ascontiguousarray(np.transpose(radiance_lps, order), dtype="<f4")
    data.tofile(f"{path_stem}.{interleave}")
    with open(f"{path_stem}.hdr", "w") as f:
        f.write("ENVI\n")
        f.write(f"samples = {pixels}\nlines = {lines}\nbands = {bands}\n")
        f.write(f"header offset = 0\ndata type = 4\ninterleave = {interleave}\n")
        f.write("byte order = 0\nwavelength units = Micrometers\n")
        f.write("wavelength = {" + ", ".join(f"{w:.10g}" for w in wavelength_um) + "}\n")
        f.write("fwhm = {" + ", ".join(f"{w:.10g}" for w in fwhm_um) + "}\n")
    return f"{path_stem}.hdr"


def sun_time_for_zenith(zenith_deg):
    """A morning UTC time of 2024-06-21 at the test site where the sun is at `zenith_deg`,
    found with the replay's own ephemeris (through nav_geometry on a flat facet)."""
    def zenith(t):
        nav = {"t_utc_s": [t], "lat_deg": [LAT_DEG], "lon_deg": [LON_DEG],
               "height_m": [HEIGHT_M], "roll_deg": [0.0], "pitch_deg": [0.0], "yaw_deg": [0.0]}
        wi, _ = brdf.nav_geometry(nav, 1, fov_deg=FOV_DEG)
        return math.degrees(math.acos(wi[0, 0, 2]))
    lo, hi = DAY_START_UTC_S + 5 * 3600, DAY_START_UTC_S + 12 * 3600  # zenith falls
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if zenith(mid) > zenith_deg else (lo, mid)
    return 0.5 * (lo + hi)


def make_line(directory, name, lines, pixels, seed, t0_utc_s, wavelength_um, fwhm_um):
    """A synthetic flight line: radiance of grey bodies at 285-315 K with a little noise, flown
    north with gentle roll and pitch; navigation as one record per cube line. Returns
    (cube header path, nav path, radiance (lines, pixels, bands))."""
    rng = np.random.default_rng(seed)
    wl = np.asarray(wavelength_um)
    temperature = 285.0 + 30.0 * rng.random((lines, pixels, 1))
    radiance = 0.95 * planck_radiance(wl[None, None, :], temperature)
    radiance *= 1.0 + 0.002 * rng.standard_normal(radiance.shape)
    cube = write_envi_cube(os.path.join(directory, name), radiance.astype(np.float32), wl,
                           fwhm_um)
    nav = os.path.join(directory, f"{name}_nav.txt")
    with open(nav, "w") as f:
        f.write("# t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg\n")
        for k in range(lines):
            t = t0_utc_s + 0.01 * k
            lat = LAT_DEG + 1e-6 * k
            f.write(f"{t:.3f},{lat:.9f},{LON_DEG:.9f},{HEIGHT_M:.3f},"
                    f"{1.5 * math.sin(0.05 * k):.6f},{0.8 * math.cos(0.03 * k):.6f},0.0\n")
    return cube, nav, radiance.astype(np.float32)


@pytest.fixture(scope="session")
def table(lut_path):
    return brdf.load_table(lut_path)


@pytest.fixture(scope="session")
def sun_t0(table):
    return sun_time_for_zenith(40.0)
