"""The correction kernel on numpy cube blocks against the host replay of the same flight line
(the code `brdf replay` runs): bit-identical products, every layout, errors."""
import os

import numpy as np
import pytest

import brdf_lwir as brdf
from conftest import FOV_DEG, make_line, run_tool

LINES, PIXELS = 40, 24
SPECTRAL = {"emission": "emission", "temperature": "temperature_K", "glint": "glint",
            "lambertian_delta": "lambertian_delta_K"}


def read_envi(path_stem, ext, dtype):
    """A product written by the replay (ENVI, little-endian) as (lines, pixels, bands)."""
    header = open(path_stem + ".hdr").read().lower()
    fields = {k.strip(): v for k, v in
              (line.split("=", 1) for line in header.splitlines() if "=" in line)}
    ns, nl, nb = (int(fields[k].strip()) for k in ("samples", "lines", "bands"))
    interleave = fields["interleave"].strip()
    raw = np.fromfile(path_stem + ext, dtype=dtype)
    if interleave == "bil":
        return raw.reshape(nl, nb, ns).transpose(0, 2, 1)
    if interleave == "bip":
        return raw.reshape(nl, ns, nb)
    return raw.reshape(nb, nl, ns).transpose(1, 2, 0)


@pytest.fixture(scope="module")
def line(tmp_path_factory, table, sun_t0):
    d = tmp_path_factory.mktemp("kernel")
    cube, nav, radiance = make_line(str(d), "line", LINES, PIXELS, seed=5, t0_utc_s=sun_t0,
                                    wavelength_um=table.center_um, fwhm_um=table.fwhm_um)
    return d, cube, nav, radiance


def same_bits(a, b):
    """float32 arrays equal bit for bit (NaNs included)."""
    return a.shape == b.shape and np.array_equal(np.ascontiguousarray(a).view(np.uint32),
                                                 np.ascontiguousarray(b).view(np.uint32))


def test_block_kernel_is_bit_identical_to_replay(line, table, lut_path):
    # Reference: `brdf replay` of the same cube, navigation and table, and host::replay run
    # through the module; products read back from their ENVI files. Tolerance: 0 (identical
    # float32 bits; flags: the kernel's bits 0-8 of the uint32 flags product).
    d, cube, nav, radiance = line
    stats = brdf.replay(cube, lut_path, nav=nav, fov_deg=FOV_DEG, out_dir=str(d / "replay"),
                        prefix="r", pictures=False)
    assert stats["lines"] == LINES and stats["samples"] == PIXELS and stats["bands"] == 3
    assert stats["outside_domain_pixels"] == 0 and stats["invalid_input_pixels"] == 0

    cube_data = brdf.read_cube(cube)
    assert same_bits(cube_data["radiance"], radiance)
    navs = brdf.read_nav(nav, cube)
    wi, ws = brdf.nav_geometry(navs, PIXELS, fov_deg=FOV_DEG)
    theta_i = np.degrees(np.arccos(wi[..., 2]))
    assert 35.0 < theta_i.min() and theta_i.max() < 45.0  # inside the baked sun range
    out = table.correct(cube_data["radiance"], wi=wi, ws=ws, material="matte-paint")

    status, _, err = run_tool("replay", "--cube", cube, "--lut", lut_path, "--nav", nav,
                              "--fov", FOV_DEG, "--out", d / "cli", "--prefix", "c",
                              "--no-pictures", "--no-progress", "--threads", "2")
    assert status == 0, err
    for stem in (str(d / "replay" / "r_"), str(d / "cli" / "c_")):
        for product, key in SPECTRAL.items():
            expected = read_envi(stem + product, ".bil", "<f4")
            assert same_bits(out[key], expected), (stem, product)
        flags = read_envi(stem + "flags", ".bil", "<u4")[..., 0]
        np.testing.assert_array_equal(out["flags"] & 0x1FF, flags & 0x1FF)
    # Physics sanity: grey bodies at 285-315 K (emissivity 0.95 against the paint's ~0.92):
    # every temperature is defined and within a few kelvin of the synthetic range.
    t = out["temperature_K"]
    assert np.isfinite(t).all() and 280.0 < t.min() and t.max() < 325.0


def test_layouts_and_xarray_give_the_same_products(line, table):
    d, cube, nav, radiance = line
    wi, ws = brdf.nav_geometry(brdf.read_nav(nav, cube), PIXELS, fov_deg=FOV_DEG)
    bip = table.correct(radiance, wi=wi, ws=ws)
    bil = table.correct(radiance.transpose(0, 2, 1), wi=wi, ws=ws, interleave="bil")
    bsq = table.correct(radiance.transpose(2, 0, 1), wi=wi, ws=ws, interleave="bsq")
    for key in SPECTRAL.values():
        assert same_bits(bil[key].transpose(0, 2, 1), bip[key]), key
        assert same_bits(bsq[key].transpose(1, 2, 0), bip[key]), key
    np.testing.assert_array_equal(bil["flags"], bip["flags"])
    import xarray as xr  # python3-xarray (setup.sh installs it): a missing module fails here
    cube_x = xr.DataArray(radiance.transpose(2, 0, 1), dims=("band", "line", "sample"),
                          coords={"band": table.center_um})
    ds = table.correct(cube_x, wi=wi, ws=ws)
    assert ds["temperature_K"].dims == ("band", "line", "sample")
    assert same_bits(ds["temperature_K"].values.transpose(1, 2, 0), bip["temperature_K"])
    assert ds["flags"].dims == ("line", "sample")


def test_kernel_and_replay_errors(line, table, lut_path, tmp_path):
    d, cube, nav, radiance = line
    wi, ws = brdf.nav_geometry(brdf.read_nav(nav, cube), PIXELS, fov_deg=FOV_DEG)
    with pytest.raises(brdf.InputError, match="the table has 3 bands, the radiance block has 2"):
        table.correct(radiance[..., :2], wi=wi, ws=ws)
    with pytest.raises(brdf.InputError, match=r"wi must have shape \(lines, pixels, 3\)"):
        table.correct(radiance, wi=wi[:-1], ws=ws)
    with pytest.raises(brdf.InputError, match="no material 'chrome'"):
        table.correct(radiance, wi=wi, ws=ws, material="chrome")
    # An unknown material index is the kernel's "invalid input": NaN products, flag bit 2.
    out = table.correct(radiance[:2], wi=wi[:2], ws=ws[:2], material=7)
    assert np.isnan(out["temperature_K"]).all() and (out["flags"] & 4).all()
    missing = str(tmp_path / "no-such-cube.hdr")
    with pytest.raises(brdf.InputError, match="no-such-cube") as e:
        brdf.replay(missing, lut_path, nav=nav, out_dir=str(tmp_path))
    status, _, err = run_tool("replay", "--cube", missing, "--lut", lut_path, "--nav", nav,
                              "--out", tmp_path, "--no-progress")
    assert status == 2 and err.strip() == f"brdf replay: {e.value}"
    short = tmp_path / "short_nav.txt"
    short.write_text("".join(open(nav).readlines()[:10]))
    with pytest.raises(brdf.InputError, match="navigation records for the 40 lines"):
        brdf.replay(cube, lut_path, nav=str(short), out_dir=str(tmp_path))
