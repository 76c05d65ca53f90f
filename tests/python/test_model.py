"""Model evaluation on numpy arrays against `brdf eval` / `brdf dhr` on the same inputs, the
physics identities it must keep, exceptions with the command line's messages, and the GIL
released during evaluation."""
import math
import os
import threading
import time

import numpy as np
import pytest

import brdf_lwir as brdf
from conftest import MATERIALS, run_tool

EXAMPLE_MODELS = ["polished_aluminium.toml", "rough_nickel.toml", "matte_paint.toml",
                  "lambertian_paint.toml"]


def geometry_rows(seed, n):
    """Random geometries (fixed seed) over 8-12 um and the whole upper hemisphere, plus the exact
    specular direction and normal incidence/view; one grazing row (theta_s = 90)."""
    rng = np.random.default_rng(seed)
    rows = np.column_stack([8.0 + 4.0 * rng.random(n), 89.0 * rng.random(n), np.zeros(n),
                            89.0 * rng.random(n), 360.0 * rng.random(n) - 180.0])
    special = np.array([[10.0, 35.0, 0.0, 35.0, 180.0],   # exact specular
                        [10.0, 0.0, 0.0, 0.0, 0.0],       # both along the normal
                        [9.0, 60.0, 0.0, 60.0, 0.0],      # exact backscatter
                        [10.0, 30.0, 0.0, 90.0, 180.0]])  # grazing: no value
    return np.vstack([rows, special])


def write_geometry(path, rows):
    with open(path, "w") as f:
        f.write("wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")


def cli_column(stdout, column):
    lines = stdout.strip().splitlines()
    k = lines[0].split(",").index(column)
    return np.array([float(x.split(",")[k]) if x.split(",")[k] else np.nan for x in lines[1:]])


@pytest.mark.parametrize("name", EXAMPLE_MODELS)
def test_eval_is_bit_identical_to_cli(tmp_path, name):
    # Reference: `brdf eval` on the same geometry (17 significant digits: exact round trip).
    # Tolerance: 0 ULP (identical doubles), NaN exactly where the CLI leaves the row empty.
    path = os.path.join(MATERIALS, name)
    rows = geometry_rows(seed=7, n=150)
    write_geometry(tmp_path / "g.csv", rows)
    status, out, err = run_tool("eval", "--model", path, "--geometry", tmp_path / "g.csv")
    assert status == 0, err
    expected = cli_column(out, "brdf_per_sr")
    got = brdf.Model.load(path).eval(*rows.T)
    assert got.dtype == np.float64 and got.shape == (len(rows),)
    np.testing.assert_array_equal(got, expected)
    assert np.isnan(got[-1])


def test_dhr_and_hdr_are_bit_identical_to_cli(tmp_path):
    # Reference: `brdf dhr` (eq 28), same rows; 0 ULP. HDR equals DHR for a reciprocal model
    # (Helmholtz reciprocity, eqs 28-29) to the integrator's 1e-9 relative accuracy.
    path = os.path.join(MATERIALS, "rough_nickel.toml")
    rows = np.array([[8.5, 0.0, 0.0], [10.0, 35.0, 0.0], [11.5, 70.0, 0.0], [10.0, 90.0, 0.0]])
    with open(tmp_path / "g.csv", "w") as f:
        f.write("wavelength_um,theta_i_deg,phi_i_deg\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
    status, out, err = run_tool("dhr", "--model", path, "--geometry", tmp_path / "g.csv")
    assert status == 0, err
    model = brdf.Model.load(path)
    got = model.dhr(rows[:, 0], rows[:, 1], rows[:, 2])
    np.testing.assert_array_equal(got, cli_column(out, "dhr"))
    hdr = model.hdr(rows[:3, 0], rows[:3, 1])
    np.testing.assert_allclose(hdr, got[:3], rtol=1e-8)
    full = model.dhr(10.0, 35.0, full=True)
    assert full["converged"] and full["error_estimate"] <= 1e-9 * full["value"]
    assert full["evaluations"] > 0


def test_lambertian_identities():
    # eq 31: f = rho_d / pi exactly (the value is a constant), and DHR = rho_d to 1e-12
    # (projected-solid-angle quadrature of a constant, reflectance.h).
    model = brdf.Model("lambertian", rho_d=0.08)
    theta = np.linspace(0.0, 85.0, 18)
    f = model.eval(10.0, theta[:, None], 0.0, theta[None, :], 180.0)
    assert f.shape == (18, 18)
    np.testing.assert_array_equal(f, 0.08 / math.pi)
    np.testing.assert_allclose(model.dhr(10.0, theta), 0.08, rtol=1e-12)


def test_reciprocity_and_broadcasting():
    # Helmholtz reciprocity f(w_i, w_s) = f(w_s, w_i) for a model that promises it: swapping the
    # directions (with the azimuths) gives the same value to 1e-12 relative.
    model = brdf.Model.load(os.path.join(MATERIALS, "rough_nickel.toml"))
    assert model.info["reciprocal"]
    rng = np.random.default_rng(3)
    ti, ts = 80 * rng.random(200), 80 * rng.random(200)
    pi_, ps = 360 * rng.random(200), 360 * rng.random(200)
    a = model.eval(10.6, ti, pi_, ts, ps)
    b = model.eval(10.6, ts, ps, ti, pi_)
    np.testing.assert_allclose(a, b, rtol=1e-12)
    grid = model.eval(np.array([8.0, 10.0, 12.0])[:, None, None], 35.0, 0.0,
                      np.linspace(0, 80, 5)[None, :, None], np.array([0.0, 180.0])[None, None, :])
    assert grid.shape == (3, 5, 2)


def test_three_ways_of_making_a_model_agree():
    # The same parameters given as arguments, as TOML text and as a file: identical values.
    path = os.path.join(MATERIALS, "rough_nickel.toml")
    nk = os.path.normpath(os.path.join(MATERIALS, "../../data/nk/Ni-Ordal.yml"))
    a = brdf.Model.load(path)
    b = brdf.Model("cook-torrance", rho_s=0.25, m=0.3, rho_d=0.0, nk_file=nk)
    with open(path) as f:
        c = brdf.Model.from_toml(f.read(), base_dir=MATERIALS)
    rows = geometry_rows(seed=11, n=40)[:-1].T
    np.testing.assert_array_equal(a.eval(*rows), b.eval(*rows))
    np.testing.assert_array_equal(a.eval(*rows), c.eval(*rows))
    assert a.name == "cook-torrance" and "cook-torrance" in brdf.model_names()
    entry = next(e for e in brdf.catalogue() if e["name"] == "cook-torrance")
    assert {p["name"] for p in entry["params"]} >= {"rho_s", "m", "rho_d"}


def test_bad_model_file_message_is_the_cli_message(tmp_path):
    # The message of the exception is the one `brdf eval` prints after "brdf eval: ".
    bad = tmp_path / "bad.toml"
    bad.write_text('model = "cook-torrance"\nrho_s = 0.4\nm = -0.1\nn = 4.0\nkappa = 10.0\n')
    write_geometry(tmp_path / "g.csv", [[10.0, 30.0, 0.0, 30.0, 180.0]])
    status, _, err = run_tool("eval", "--model", bad, "--geometry", tmp_path / "g.csv")
    assert status == 2
    with pytest.raises(brdf.InputError) as e:
        brdf.Model.load(str(bad))
    assert err.strip() == f"brdf eval: {e.value}"
    assert "parameter 'm'" in str(e.value) and isinstance(e.value, ValueError)
    with pytest.raises(brdf.InputError, match="unknown model|no model|'no-such-model'"):
        brdf.Model("no-such-model")
    with pytest.raises(brdf.InputError) as e2:
        brdf.Model("cook-torrance", m=-0.1, n=4.0, kappa=10.0)
    assert str(e2.value) in str(e.value)  # the same registry message, without the file prefix


def test_bad_geometry_messages_follow_the_cli(tmp_path):
    # Same words as `brdf eval`'s row checks, with "element K" where the CLI says "FILE:LINE".
    model = brdf.Model("lambertian", rho_d=0.1)
    (tmp_path / "g.csv").write_text("wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n"
                                    "10,-5,0,30,180\n")
    status, _, err = run_tool("eval", "--model", os.path.join(MATERIALS, "lambertian_paint.toml"),
                              "--geometry", tmp_path / "g.csv")
    assert status == 2
    cli_tail = err.split(": ", 2)[2].strip()  # after "brdf eval: FILE:LINE: "
    with pytest.raises(brdf.InputError) as e:
        model.eval(10.0, [30.0, -5.0], 0.0, 30.0, 180.0)
    assert str(e.value) == "element 1: " + cli_tail
    with pytest.raises(brdf.InputError, match="element 0: field 'wavelength_um' = -1"):
        model.eval(-1.0, 30.0, 0.0, 30.0, 180.0)
    with pytest.raises(brdf.InputError, match="field 'phi_s_deg' is NaN"):
        model.eval(10.0, 30.0, 0.0, 30.0, np.nan)
    # A spectral law without extrapolation (model_toml.h: outside = "error"): a wavelength
    # beyond its nodes is an error naming the element.
    law = brdf.Model.from_toml('model = "lambertian"\n[spectral.rho_d]\nlaw = "table"\n'
                               'wavelength_um = [8.0, 12.0]\nvalue = [0.1, 0.2]\n')
    assert law.eval(10.0, 30.0, 0.0, 30.0, 180.0) == pytest.approx(0.15 / math.pi, rel=1e-15)
    with pytest.raises(brdf.InputError, match="element 1: .*13"):
        law.eval([10.0, 13.0], 30.0, 0.0, 30.0, 180.0)


def test_eval_releases_the_gil():
    # While one thread evaluates a large array, another thread keeps running Python: it records
    # timestamps strictly inside the evaluation's interval (impossible if the GIL were held).
    model = brdf.Model.load(os.path.join(MATERIALS, "rough_nickel.toml"))
    theta_s = np.linspace(0.0, 80.0, 400_000)
    span = {}

    def work():
        span["start"] = time.perf_counter()
        model.eval(10.0, 35.0, 0.0, theta_s, 180.0)
        span["end"] = time.perf_counter()

    t = threading.Thread(target=work)
    stamps = []
    t.start()
    while t.is_alive():
        stamps.append(time.perf_counter())
        time.sleep(0.0005)
    t.join()
    duration = span["end"] - span["start"]
    inside = [s for s in stamps
              if span["start"] + 0.1 * duration < s < span["end"] - 0.1 * duration]
    assert duration > 0.02, "evaluation too short to tell"
    assert len(inside) >= 3, (duration, len(stamps))
