"""fit, bake and table loading against `brdf fit` and `brdf bake` on the same inputs."""
import os

import numpy as np
import pytest

import brdf_lwir as brdf
from conftest import BAKE_CHECK, BAKE_CHECK_ARGS, run_tool

TRUTH = dict(rho_s=0.3, m=0.15, rho_d=0.02)
SPEC = 'model = "cook-torrance"\nn = 4.06\nkappa = 12.5\n'


@pytest.fixture(scope="module")
def scan(tmp_path_factory):
    """Noise-free in-plane scans of a known Cook-Torrance model (eq 72) at two wavelengths and
    three incident angles, written as a measurement CSV."""
    d = tmp_path_factory.mktemp("fit")
    truth = brdf.Model("cook-torrance", n=4.06, kappa=12.5, **TRUTH)
    # Signed in-plane scattering angle: forward side (phi_s = 180) positive.
    wl, ti, signed = np.meshgrid([8.0, 11.0], [20.0, 40.0, 60.0], np.arange(-85.0, 86.0, 5.0),
                                 indexing="ij")
    cols = {"wavelength_um": wl.ravel(), "theta_i_deg": ti.ravel(),
            "phi_i_deg": np.zeros(wl.size), "theta_s_deg": np.abs(signed).ravel(),
            "phi_s_deg": np.where(signed >= 0, 180.0, 0.0).ravel()}
    cols["brdf_per_sr"] = truth.eval(*(cols[k] for k in list(cols)[:5]))
    data = d / "scan.csv"
    with open(data, "w") as f:
        f.write(",".join(cols) + "\n")
        for row in zip(*cols.values()):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    spec = d / "spec.toml"
    spec.write_text(SPEC)
    return d, data, spec, cols


def test_fit_matches_cli_and_recovers_the_truth(scan):
    # Reference: `brdf fit` with the same data, spec and options writes the same TOML byte for
    # byte. Physics: noise-free data give back the generating parameters (1e-6 relative).
    d, data, spec, cols = scan
    status, _, err = run_tool("fit", "--data", data, "--model", spec, "--out", d / "cli.toml",
                              "--starts", "2", "--seed", "3")
    assert status == 0, err
    result = brdf.fit(str(data), str(spec), starts=2, seed=3)
    result.write(str(d / "py.toml"))
    assert (d / "py.toml").read_text() == (d / "cli.toml").read_text()
    fitted = {c["parameter"]: c["value"] for c in result.coefficients}
    for name, value in TRUTH.items():
        assert fitted[name] == pytest.approx(value, rel=1e-6), name
    assert result.converged and result.total["max_abs_relative"] < 1e-6
    # The fitted model evaluates like the truth at the data (same relative bound).
    np.testing.assert_allclose(result.fitted_brdf, cols["brdf_per_sr"], rtol=1e-6)
    # Columns instead of a file: the same rows, so the same fit.
    from_arrays = brdf.fit(cols, str(spec), starts=2, seed=3)
    assert from_arrays.cost == result.cost
    assert [c["value"] for c in from_arrays.coefficients] == \
        [c["value"] for c in result.coefficients]


def test_fit_bad_rows_are_refused_with_their_lines(scan):
    _, _, spec, cols = scan
    bad = {k: np.array(v, dtype=float) for k, v in cols.items()}
    bad["theta_s_deg"][4] = 95.0
    with pytest.raises(brdf.InputError, match=r"<arrays>:6: field 'theta_s_deg' = 95"):
        brdf.fit(bad, str(spec), starts=1)
    kept = brdf.fit(bad, str(spec), starts=1, drop_bad=True)
    assert kept.n_points == len(cols["brdf_per_sr"]) - 1
    with pytest.raises(brdf.InputError, match="missing column 'brdf_per_sr'"):
        brdf.fit({k: v for k, v in cols.items() if k != "brdf_per_sr"}, str(spec))


def test_bake_matches_cli(tmp_path, scene_path, lut_path):
    # Reference: `brdf bake` of the same scene with the same options. The tables (every
    # section but the provenance, which records paths and times) are identical bytes.
    status, _, err = run_tool("bake", "--scene", scene_path, "--out", tmp_path / "cli.lut",
                              "--quiet", "--seed", "1", *BAKE_CHECK_ARGS)
    assert status == 0, err
    a = sections(lut_path)
    b = sections(tmp_path / "cli.lut")
    assert a.keys() == b.keys()
    for tag in a:
        if tag not in ("PROV", "SCENE", "REPORT"):
            assert a[tag] == b[tag], tag
    t = brdf.load_table(lut_path)
    assert t.bands == 3 and t.materials == ["matte-paint"]
    np.testing.assert_allclose(t.center_um, [8.5, 10.0, 11.5], rtol=0, atol=1e-12)
    lo, hi = t.theta_i_range_deg
    assert lo == pytest.approx(35.0) and hi == pytest.approx(45.0)


def test_bake_and_load_errors(tmp_path, lut_path):
    with pytest.raises(brdf.InputError, match="no-such-scene.toml"):
        brdf.bake(str(tmp_path / "no-such-scene.toml"), str(tmp_path / "x.lut"), **BAKE_CHECK)
    data = bytearray(open(lut_path, "rb").read())
    data[200] ^= 0xFF  # inside the directory or a section: a checksum catches it
    corrupt = tmp_path / "corrupt.lut"
    corrupt.write_bytes(bytes(data))
    with pytest.raises(brdf.FormatError, match="corrupt.lut"):
        brdf.load_table(corrupt)
    with pytest.raises(brdf.FormatError, match="truncated|short|size"):
        (tmp_path / "short.lut").write_bytes(bytes(data[:100]))
        brdf.load_table(tmp_path / "short.lut")


def sections(path):
    """{tag: bytes} of a table file (layout in lut/format/lut_file.h)."""
    import struct
    raw = open(path, "rb").read()
    count = struct.unpack_from("<I", raw, 24)[0]
    out = {}
    for k in range(count):
        entry = raw[64 + 48 * k: 64 + 48 * (k + 1)]
        tag = entry[:16].rstrip(b"\0").decode()
        offset, size = struct.unpack_from("<QQ", entry, 24)
        out[tag] = raw[offset: offset + size]
    return out
